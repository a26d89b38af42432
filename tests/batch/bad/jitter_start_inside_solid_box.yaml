# expect: 7:28: monte_carlo.initial_position_jitter: run 7 gives a start where UAV 3 starts touching the box pillar
# Jittered starts beside a solid pillar: some land inside it. Each is refused, as the loader
# refuses such a start, instead of being flown and counted as a divergence at t = 0.
scenario: ../solid_scenario.yaml
monte_carlo:
  runs: 50
  initial_position_jitter: {normal: 3}
