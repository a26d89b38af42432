# expect: 12:21 formation.close_ranks_cost: unknown value 'travel'
# What closing ranks minimises: the distances or their squares.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
  on_loss: close_ranks
  close_ranks_cost: travel
faults:
  - {uav: 2, at: 1.0, type: lost}
