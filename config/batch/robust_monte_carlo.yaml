# Monte Carlo robustness of every controller on the best plant this build has
# (config/robust/gusts.yaml: actual coupling at 1 kHz, thrust limited to twice the nominal
# weight, the saturation-aware inner loop): 1000 runs, each with the gusts scaled by a factor in
# U[0.5, 2] (peak horizontal gust up to 3 N on the 0.68 kg vehicle), the vehicle's mass drawn in
# U[0.6, 0.78] kg (the controllers know it: this build has no model mismatch yet) and every
# UAV's start jittered by N(0, 0.5 m) per axis. Every controller at its defaults.
#   formation_sim batch config/batch/robust_monte_carlo.yaml   -> results/robust_monte_carlo/
name: robust_monte_carlo
scenario: ../robust/gusts.yaml
seed: 10
controllers: [rbf_bsmc, bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob]
monte_carlo:
  runs: 1000
  draws:
    vehicle.mass: {uniform: [0.6, 0.78]}
  wind_scale: {uniform: [0.5, 2.0]}
  initial_position_jitter: {normal: 0.5}
