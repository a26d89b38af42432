# expect: 11:41 leader.x[0].angular_frequency: expected a term whose path derivatives (amplitude x angular_frequency^k up to the jerk, and the heading yaw's rate and acceleration of them) are finite, got 1e308
# A finite frequency whose reference acceleration A w^2 overflows: refused at the key, not a
# non-finite state at t = 0 (exit 3).
name: bad
duration: 3.0
dt: 0.01
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
leader:
  type: harmonic
  offset: [0, 0, 5]
  x: [{amplitude: 4, angular_frequency: 1e308, phase: 0.0}]
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0, 0, 5]]
controllers: [bsmc]
