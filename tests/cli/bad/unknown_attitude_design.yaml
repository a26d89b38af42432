# expect: 9:22 gains.attitude.design: unknown value 'robustt'
# Unknown attitude design.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  attitude: {design: robustt}
