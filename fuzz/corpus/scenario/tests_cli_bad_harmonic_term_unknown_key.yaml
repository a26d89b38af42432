# expect: 9:8 unknown key 'leader.x[0].amplitud' (did you mean 'amplitude'?)
# Unknown key inside a list item.
name: bad
duration: 3.0
dt: 0.01
leader:
  type: harmonic
  offset: [0, 0, 1]
  x: [{amplitud: 1, angular_frequency: 0.5}]
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
