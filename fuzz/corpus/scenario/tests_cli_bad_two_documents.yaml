# expect: 9:1 a second YAML document
# A second document after '---' would otherwise be ignored without a word.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
---
name: other
