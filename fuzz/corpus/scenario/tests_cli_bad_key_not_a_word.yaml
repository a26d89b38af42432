# expect: 8:1 the scenario: keys must be plain words
# A key that is a list.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
[a, b]: 1
