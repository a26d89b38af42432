# expect: 8:21 controllers[1]: 'bsmc' is listed twice
# A controller listed twice.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
controllers: [bsmc, bsmc]
