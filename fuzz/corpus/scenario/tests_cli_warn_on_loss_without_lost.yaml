# expect: 13:12 warning: formation.on_loss: close_ranks with no UAV lost (no fault of type lost): nothing to close
# status: 0
# close_ranks with no UAV lost: nothing to close.
name: warn_on_loss_without_lost
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
  on_loss: close_ranks
