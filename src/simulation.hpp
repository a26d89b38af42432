#pragma once
// Runs a scenario: every listed controller flies every UAV from the same initial state under
// the same wind. Runs are independent and may go on several threads; the result does not
// depend on the thread count.

#include <limits>
#include <string>
#include <vector>

#include "scenario.hpp"

namespace formation::sim {

/// One output sample of one UAV under one controller (a row of the CSV files).
struct Sample {
  double t = 0;
  V3 error = V3::Zero();        ///< e = xi - xi_d [m]
  V3 disturbance = V3::Zero();  ///< d [N]
  V3 estimate = V3::Zero();     ///< m D_hat [N]
  QuadrotorState<double> state;
  V3 reference = V3::Zero();    ///< xi_d [m]
  double yaw_reference = 0;     ///< psi_d [rad]
  double thrust = 0;            ///< applied ft [N]
  V3 torque = V3::Zero();       ///< applied tau [N m]
};

struct Metrics {
  double rmse = 0;              ///< sqrt(mean |e|^2) over all samples [m]
  double rmse_settled = 0;      ///< over t >= settle_time [m]
  double max_settled = 0;       ///< max |e| over t >= settle_time [m]
  double dhat_rmse_settled = std::numeric_limits<double>::quiet_NaN();  ///< [N]; NaN: no estimator
  double diverged_at = std::numeric_limits<double>::quiet_NaN();        ///< [s]; NaN: did not diverge
  long samples = 0, settled_samples = 0;
  long converter_singular_steps = 0;  ///< steps where uz + g = 0
  long thrust_limited_steps = 0;      ///< steps where the thrust was clamped
  long solver_warning_steps = 0;      ///< steps where an iterative solver did not report "solved"
  long tilt_limited_steps = 0;        ///< steps where the converter's tilt limit changed the demand
  long rotor_saturated_steps = 0;     ///< steps where a rotor saturated (plant.rotors)
};

struct UavRun {
  std::string controller;
  int uav = 0;                  ///< from 1
  std::vector<Sample> samples;  ///< empty when traces are not kept
  Metrics metrics;
  bool diverged() const { return metrics.diverged_at == metrics.diverged_at; }
};

struct RunOptions {
  bool keep_traces = true;
  unsigned threads = 0;  ///< 0: all cores
};

/// Runs every controller of `s.controllers` on every UAV; results ordered by controller, then UAV.
std::vector<UavRun> runScenario(const Scenario& s, const RunOptions& options = {});

/// Runs one controller on one UAV (0-based index).
UavRun runUav(const Scenario& s, const std::string& controller, std::size_t uav, bool keep_traces);

}  // namespace formation::sim
