# The inner loop's bandwidth w_att (gains.attitude.bandwidth, rad/s) x its rate (attitude
# substeps of the 10 ms step), one map per sensor delay (0, 10, 20 ms; the rotors' 12.5 ms lag
# stays), on the realistic plant (config/realistic/scenario1.yaml), for the robust RBF-BSMC, the
# observer baseline and plain BSMC. The rule (robust_attitude.hpp) picks
# w_att = min(30, 0.1/h, 0.35/(lag + h/2)): this campaign measures where it sits against the
# edge. 3 x 7 x 8 = 168 runs.
#   formation_sim batch config/batch/realistic_stability_inner_loop.yaml
name: realistic_stability_inner_loop
scenario: ../realistic/scenario1.yaml
seed: 1
scenario_seed: 1
controllers: [rbf_bsmc_robust, bsmc_dob, bsmc]
grid:
  sensors.delay: [0.0, 0.01, 0.02]
  attitude_substeps: [1, 2, 3, 4, 5, 10, 20]
  gains.attitude.bandwidth: [5, 7.5, 10, 15, 20, 30, 40, 60]
