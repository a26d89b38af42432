# expect: 9:18 safety.filter.type: unknown value 'qp'; expected one of: cbf, none
# The filter is a control barrier function's (cbf), or none.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0], [2, 0, 0]], initial_positions: [[0, 0, 1], [2, 0, 1]]}
safety:
  filter: {type: qp}
