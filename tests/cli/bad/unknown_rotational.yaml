# expect: 7:15 plant.rotational: unknown value 'rigid'
# A misspelt rotational model.
name: bad
duration: 3.0
dt: 0.01
plant:
  rotational: rigid
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
