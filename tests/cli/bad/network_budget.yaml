# expect: 5:11 duration: the run takes 900 steps (3 runs x 300), about 927 weighted (27 for network: 2.7e+03 messages of its links, flown in lockstep), above the budget of 920 steps (--max-steps); fly fewer UAVs or lower the rates of network's links, or raise it with --max-steps N
# args: --max-steps 920
# The steps (900) fit the budget; with the links' 2700 messages (0.01 step each) the run does not.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
network:
  leader: {rate: 100}
  neighbours: {rate: 100}
