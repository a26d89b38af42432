# expect: 11:12 formation.on_loss: unknown value 'reform'
# On a loss the others keep their slots or close ranks.
name: bad
duration: 3.0
dt: 0.01
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
  on_loss: reform
faults:
  - {uav: 2, at: 1.0, type: lost}
