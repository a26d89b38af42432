# expect: 7:15: monte_carlo.wind_scale: run 0 draws 7.4147363729435e+306, which gives wind[0].scale: expected a scale whose scaled samples
# A wind scale that makes a series wind's 100 N samples infinite: refused as on a constant wind
# (every run diverged at t = 0, exit 0).
scenario: ../series_wind_scenario.yaml
monte_carlo:
  runs: 10
  wind_scale: {uniform: [1e306, 1e307]}
