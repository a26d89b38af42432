# expect: 8:3 missing required key 'formation.offsets'
# Missing required nested key.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation:
  initial_positions: [[0, 0, 0.5]]
