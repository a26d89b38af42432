# expect: 8:25 controllers[1]: unknown value 'smcc' (did you mean 'smc'?)
# Unknown controller in the file.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
controllers: [rbf_bsmc, smcc]
