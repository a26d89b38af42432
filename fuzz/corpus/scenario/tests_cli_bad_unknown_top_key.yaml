# expect: 4:1 unknown key 'durration' (did you mean 'duration'?)
# Unknown top-level key, close to a known one.
name: bad
durration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
