# expect: 9:41 gains.attitude.bandwidth: expected a number > 0 or 'auto', got -5
# A negative inner-loop bandwidth.
name: bad
duration: 3.0
dt: 0.01
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
gains:
  attitude: {design: robust, bandwidth: -5}
