#pragma once
// Runs a scenario: every listed controller flies every UAV from the same initial state under
// the same wind. Runs are independent and may go on several threads; the result does not
// depend on the thread count.

#include <atomic>
#include <cmath>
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

/// Tracking error over one phase of the run (phases.csv); the sums are over output samples.
struct PhaseMetrics {
  long samples = 0;
  double sum_e2 = 0, sum_e = 0, max_e = 0;  ///< of |e| [m^2, m, m]
  double rmse() const { return samples ? std::sqrt(sum_e2 / static_cast<double>(samples)) : std::nan(""); }
  double mean() const { return samples ? sum_e / static_cast<double>(samples) : std::nan(""); }
  double max() const { return samples ? max_e : std::nan(""); }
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
  std::string divergence_reason;      ///< why the run stopped early (empty: it did not)
  double min_separation = std::numeric_limits<double>::quiet_NaN();  ///< [m] to the nearest other UAV of the
                                      ///< same controller over the common samples; NaN: alone
  std::vector<PhaseMetrics> phases;   ///< one per Scenario::phases()
};

struct UavRun {
  std::string controller;
  int uav = 0;                  ///< from 1
  std::vector<Sample> samples;  ///< empty when traces are not kept
  std::vector<V3> positions;    ///< the true position at every output sample (for the separation)
  Metrics metrics;
  bool diverged() const { return metrics.diverged_at == metrics.diverged_at; }
};

struct RunOptions {
  bool keep_traces = true;
  unsigned threads = 0;  ///< 0: all cores
  /// When set and it becomes true (from another thread, e.g. on Ctrl-C in the Python module),
  /// no further (controller, UAV) run starts; the runs under way finish and the result is partial.
  const std::atomic<bool>* stop = nullptr;
};

/// Runs every controller of `s.controllers` on every UAV; results ordered by controller, then UAV.
std::vector<UavRun> runScenario(const Scenario& s, const RunOptions& options = {});

/// The closed-loop model runUav flies with controller C (vehicle, plant, gains, dt, ...): one
/// place for it, shared with the Python module's library hooks. Instantiated for the four
/// controllers (RbfBsmcd, Bsmcd, Smcd, Mpcd).
template <class C> UavModel<C> uavModelFor(const Scenario& s);

/// Runs one controller on one UAV (0-based index).
UavRun runUav(const Scenario& s, const std::string& controller, std::size_t uav, bool keep_traces);

}  // namespace formation::sim
