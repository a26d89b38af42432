# expect: 7:3 missing required key 'leader.type'
# Missing required nested key (reported at the start of the leader mapping).
name: bad
duration: 3.0
dt: 0.01
leader:
  position: [0, 0, 1]
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
