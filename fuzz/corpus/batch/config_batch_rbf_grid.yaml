# Grid over the RBF estimator's learning rate a and width b on Scenario 1 (full factorial,
# 4 x 4 = 16 runs; gains.rbf.b varies fastest). The authors' code uses a = 0.2, b = 20 sqrt(2);
# Table 2 prints a = 0.1, b = 10. BSMC (no estimator) is the reference line: it does not depend
# on a or b, so its rows are the same at every grid point.
#   formation_sim batch config/batch/rbf_grid.yaml      -> results/rbf_grid/
name: rbf_grid
scenario: tiny_scenario.yaml
seed: 1
scenario_seed: 1      # every run uses the scenario's seed 1 (the same RBF initial weights), so
                      # the grid points differ only in a and b
controllers: [rbf_bsmc, bsmc]
grid:
  gains.rbf.a: [0.05, 0.1, 0.2, 0.4]
  gains.rbf.b: [10, 20, 28.284271247461902, 40]
