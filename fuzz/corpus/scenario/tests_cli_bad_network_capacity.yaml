# expect: 13:11 network.leader.rate: expected a rate whose messages in flight, rate x (latency + jitter + 2 steps) + 2, are at most 65536, got 100
# Every message in flight is held: at 100 Hz and 1000 s of delay, more than 65536.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  leader:
    rate: 100
    latency: 1000
