# expect: 6:18 sensors.delay: expected a whole multiple of the substep
# A delay that is not a whole number of substeps (dt / attitude_substeps = 0.01 s).
name: bad
duration: 3.0
dt: 0.01
sensors: {delay: 0.015}
leader: {type: hover, position: [0, 0, 1]}
formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 0.5]]}
