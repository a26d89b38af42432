# config/realistic/figure8_4ms.yaml, value for value, with the virtual leader's state reaching
# each UAV over a radio link (docs/network.md): 50 Hz, 100 ms late, each message lost with
# probability 0.1 (independently), the last message extrapolated at constant acceleration
# between messages. The base of the latency x loss campaign config/batch/network_latency_loss.yaml.
name: realistic_figure8_4ms_network
description: >-
  As figure8_4ms.yaml, the leader's state over a radio link (50 Hz, 100 ms late, 10 % of the
  messages lost, extrapolated between messages).
  A 2 m/s figure-8 (x = 4 sin(0.4 t), y = 2 sin(0.8 t) at 2 m, fixed heading; speed 1.6 to
  2.3 m/s) flown by three UAVs in a line abreast, in a mean wind of 4 m/s along x with
  moderate Dryden turbulence (MIL-F-8785C low-altitude model at 2 m, clipped at 10 ft:
  sigma_u = sigma_v = 3.0 m/s, sigma_w = 1.5 m/s; airspeed = the mean wind), the conditions of
  public wind-tunnel flight data of this speed and wind (Neural-Fly, O'Connell et al., Science
  Robotics 2022: figure-8 tests at 4.2 and 8.5 m/s). Wind as air velocity through the drag below.
  Vehicle: three Hummingbirds of the paper's Table 1 (0.68 kg, I = [0.007, 0.007, 0.012] kg m^2,
  arm 0.17 m) as the controllers' nominal model. Plant: rigid-body attitude; rotors from RotorS's
  hummingbird.xacro (ethz-asl/rotors_simulator: plus layout, motor_constant 8.54858e-6
  N/(rad/s)^2, moment_constant 0.016 m so k_m = 1.3677728e-7 N m/(rad/s)^2, max_rot_velocity
  838 rad/s = 6.0 N per rotor, time_constant_up 0.0125 s as the single lag); drag kx = ky =
  0.142 N s/m = 4 rotors x RotorS rotor_drag_coefficient 8.06428e-5 x the 442 rad/s hover
  speed, kz = half of it (this project's assumption: RotorS models no vertical drag); true
  vehicle 15 % heavier (0.78 kg) and 10 % more inertia than the nominal model (an unmodelled
  payload); tilt limit 45 deg (PX4's MPC_TILTMAX_AIR default). Sensors (this project's choice,
  of the order of a motion-capture or GNSS/INS estimate): 1 cm position, 2 cm/s velocity,
  5 mrad angles, 0.02 rad/s rates (one standard deviation), all 10 ms old. Attitude loop and
  plant at 500 Hz (5 substeps of the 100 Hz position loop). Inner loop: the
  saturation-aware design (gains.attitude.design: robust; bandwidth min(30, 0.1/h, 0.35/(lag + h/2))
  = 14.9 rad/s at h = 2 ms with the 22.5 ms of motor lag and sensor delay, torque authority from plant.rotors, tilt limit from vehicle.max_tilt), shared by
  every controller, so the comparison is one of position loops. Controllers: the
  paper's four, then rbf_bsmc_robust and bsmc_dob. Gains: the project's defaults (paper Table 2,
  the authors' RBF values; gains.rbf_robust and gains.dob at their derived defaults); the MPC
  keeps its default box. Nothing is tuned for this file.
duration: 30.0
dt: 0.01
attitude_substeps: 5
output_dt: 0.05
seed: 1
settle_time: 2.0
controllers: [rbf_bsmc, bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob]
gains:
  attitude: {design: robust}
vehicle:
  mass: 0.68
  gravity: 9.81
  inertia: [0.007, 0.007, 0.012]
  arm_length: 0.17
  max_tilt: 0.7853981633974483
plant:
  attitude_coupling: actual
  rotational: rigid_body
  rotors:
    configuration: plus
    thrust_coefficient: 8.54858e-06
    torque_coefficient: 1.3677728e-07
    max_speed: 838.0
    time_constant: 0.0125
  drag: [0.142, 0.142, 0.071]
  mass: 0.78
  inertia: [0.0077, 0.0077, 0.0132]
sensors:
  position_noise: 0.01
  velocity_noise: 0.02
  euler_noise: 0.005
  rate_noise: 0.02
  delay: 0.01
leader:
  type: harmonic
  offset: [0, 0, 2]
  x:
    - {amplitude: 4, angular_frequency: 0.4, phase: 0.0}
  y:
    - {amplitude: 2, angular_frequency: 0.8, phase: 0.0}
  yaw: 0.0
formation:
  offsets: [[0, 1.5, 0], [0, -1.5, 0], [-1.5, 0, 0]]
  initial_positions: [[0.2, 1.3, 1.8], [-0.2, -1.7, 2.2], [-1.3, 0.2, 2.0]]
wind:
  - {type: constant, kind: velocity, amplitude: [4, 0, 0]}
  - {type: dryden, intensity: moderate, altitude: 2.0, airspeed: 4}
network:
  leader: {rate: 50, latency: 0.1, loss: 0.1}
  prediction: extrapolate
