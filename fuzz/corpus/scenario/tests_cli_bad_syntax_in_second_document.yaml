# expect: 10:1 YAML syntax
# A syntax error after '---' (in a second document) is still a syntax error.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
---
leader: {type: [hover
