# expect: 10:13 gains.rbf.update: unknown value
# Unknown update schedule (per_step or per_stage).
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  rbf:
    update: per_substep
