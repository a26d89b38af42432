# Six UAVs swap to the antipodal slots of a circle through its centre (a formation change whose
# straight references all meet at the centre at the same instant), in a gusty wind, with the
# safety filter (safety.filter, docs/safety.md) between every controller's position law and its
# converter. docs/missions.md "Six UAVs swap through the centre" gives the results and the
# commands that compare them with the filter off (--set safety.filter.type=none) and without
# the tie-break (--set safety.filter.tie_break_angle=0).
#
# The leader hovers at [0, 0, 3]; the six slots are on a circle of radius 4 m (60 degrees
# apart, 8 m between antipodes). From t = 4 s each offset moves to its antipode over 8 s along
# the formation schedule's smoothstep (peak reference speed 35/16 x 8 m / 8 s = 2.19 m/s, a
# closing speed of 4.4 m/s between antipodes: within the filter's 5.76 m/s at its 3 m horizon).
# The plant is eq. 2 with the attitude loop closed at 1 kHz (actual coupling, 10 substeps) and
# a thrust limit of twice the weight, as config/gusts.yaml; the wind a breeze and three
# 1-cosine gusts around the crossing.
name: swap_six
description: "Six UAVs on a 4 m circle swap to the antipodal slots through the centre in a gusty wind, with the safety filter (CBF, tie-break 0.05 rad) between each controller's position law and its converter."
duration: 24.0
dt: 0.01
attitude_substeps: 10
output_dt: 0.05
seed: 1
settle_time: 3.0
vehicle: {mass: 0.68, gravity: 9.81, inertia: [0.007, 0.007, 0.012], arm_length: 0.17}
plant:
  attitude_coupling: actual
  thrust_limits: [0.0, 13.34]
leader:
  type: hover
  position: [0, 0, 3]
formation:
  name: ring
  offsets: [[4, 0, 0], [2, 3.4641016151377544, 0], [-2, 3.4641016151377544, 0],
            [-4, 0, 0], [-2, -3.4641016151377544, 0], [2, -3.4641016151377544, 0]]
  initial_positions: [[4, 0, 3], [2, 3.4641016151377544, 3], [-2, 3.4641016151377544, 3],
                      [-4, 0, 3], [-2, -3.4641016151377544, 3], [2, -3.4641016151377544, 3]]
  schedule:
    - name: swapped
      start: 4.0
      transition: 8.0
      offsets: [[-4, 0, 0], [-2, -3.4641016151377544, 0], [2, -3.4641016151377544, 0],
                [4, 0, 0], [2, 3.4641016151377544, 0], [-2, 3.4641016151377544, 0]]
safety:
  min_separation: 0.54
  filter:
    type: cbf
    min_separation: 0.6
    obstacle_margin: 0.2
    alpha: [4.0, 4.0]
    max_acceleration: 8.0
    horizon: 3.0
    tie_break_angle: 0.05
wind:
  - {type: constant, amplitude: [0.3, 0.2, 0.0]}
  - {type: one_minus_cosine, start: 6.0, duration: 2.0, amplitude: [1.0, -0.8, 0.3], wavelength: full}
  - {type: one_minus_cosine, start: 8.0, duration: 3.0, amplitude: [-0.8, 1.0, -0.3], wavelength: half}
  - {type: one_minus_cosine, start: 10.5, duration: 2.0, amplitude: [0.6, 0.6, 0.2], wavelength: full}
controllers: [rbf_bsmc, bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob]
