# expect: 6:13 integrator: unknown value 'rk5' (did you mean 'rk4'?)
# Unknown enumeration value.
name: bad
duration: 3.0
dt: 0.01
integrator: rk5
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
