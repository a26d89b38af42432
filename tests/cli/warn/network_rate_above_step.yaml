# expect: 15:11 warning: network.leader.rate: 250.0 Hz is above the step rate 1 / dt = 100.0 Hz: at most one message is sent a step
# status: 0
# At dt = 0.01 s a link sends at most 100 messages a second.
name: warn_network_rate_above_step
duration: 1.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  leader:
    rate: 250
