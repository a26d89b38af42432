# expect: 3:7 name: expected letters, digits, '_' or '-' only
# The name becomes a folder name: no spaces.
name: my run
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
