# Monte Carlo campaign on Scenario 1: how robust is RBF-BSMC's advantage over BSMC when the
# wind is stronger or weaker than in the paper and the UAVs start off their nominal positions?
#   formation_sim batch config/batch/scenario1_monte_carlo.yaml      -> results/scenario1_monte_carlo/
name: scenario1_monte_carlo
description: >-
  Scenario 1 with the whole wind scaled by a factor drawn uniformly in [0.5, 1.5] and every
  UAV's initial position jittered by normal(0, 0.5 m) on each axis; 200 runs, RBF-BSMC and BSMC.
scenario: tiny_scenario.yaml
seed: 2024                    # the batch seed: run r draws from deriveSeed(2024, r)
controllers: [rbf_bsmc, bsmc]
monte_carlo:
  runs: 200
  wind_scale: {uniform: [0.5, 1.5]}
  initial_position_jitter: {normal: 0.5}   # metres, per UAV and axis
