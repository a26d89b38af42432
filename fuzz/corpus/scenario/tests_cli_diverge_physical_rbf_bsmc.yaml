# diverges: rbf_bsmc/1 rbf_bsmc/2
# The paper's controller with the simulated attitude (actual coupling) diverges on a plain
# hover (the finding of config/physical/); bsmc, the same loops without the estimator, does not.
name: diverge_physical
duration: 3.0
dt: 0.01
output_dt: 0.02
settle_time: 1.0
controllers: [rbf_bsmc, bsmc]
plant: {attitude_coupling: actual}
leader: {type: hover, position: [0, 0, 1]}
formation:
  offsets: [[1, 0, 0], [-1, 0, 0]]
  initial_positions: [[1, 0, 0.5], [-1, 0, 0.5]]
