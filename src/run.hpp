#pragma once
// What one (controller, UAV) run produces: its output samples, its metrics, the sink that
// streams its samples, and the format of the trace files. Below the runner (simulation.hpp),
// the separation and the output writers, which all read runs.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "clearance.hpp"
#include "scenario.hpp"

namespace formation::sim {

/// One output sample of one UAV under one controller (a row of the CSV files).
struct Sample {
  double t = 0;
  V3 error = V3::Zero();        ///< e = xi - xi_d [m]
  V3 disturbance = V3::Zero();  ///< d [N]
  V3 estimate = V3::Zero();     ///< m D_hat [N]
  QuadrotorState<double> state;
  V3 reference = V3::Zero();  ///< xi_d [m]
  double yaw_reference = 0;   ///< psi_d [rad]
  double thrust = 0;          ///< applied ft [N]
  V3 torque = V3::Zero();     ///< applied tau [N m]
};

/// A sum of squares whose root mean square stays finite for finite terms (an estimate of 1e243
/// N squares to inf): the plain sum, which gives the result bit for bit while it is finite, and
/// beside it the same sum scaled as LAPACK's dnrm2 keeps it (scale^2 * ssq), used only when the
/// plain sum overflows.
struct SquareSum {
  double sum = 0;             ///< the plain sum of the squares
  double scale = 0, ssq = 1;  ///< the same sum as scale^2 * ssq
  /// Adds a term given as its square (as computed) and its magnitude (finite: stableNorm).
  void add(double square, double magnitude) {
    sum += square;
    if (!(magnitude > 0)) return;
    if (magnitude > scale) {
      const double r = scale / magnitude;
      ssq = 1 + ssq * r * r;
      scale = magnitude;
    } else {
      const double r = magnitude / scale;
      ssq += r * r;
    }
  }
  /// sqrt(sum / n); NaN for n = 0.
  double rms(long n) const {
    if (n <= 0) return std::nan("");
    if (std::isfinite(sum)) return std::sqrt(sum / static_cast<double>(n));
    return scale * std::sqrt(ssq / static_cast<double>(n));
  }
};

/// |v| for a vector whose squared norm `square` was computed: sqrt(square) while that is finite
/// (the same bits as v.norm()), else a scaled norm that stays finite for finite components
/// (a difference that overflows is halved first).
inline double magnitudeOf(double square, const V3& v) {
  if (std::isfinite(square)) return std::sqrt(square);
  const double m = v.cwiseAbs().maxCoeff();
  if (!std::isfinite(m)) return m;
  return m * (v / m).norm();
}

/// Tracking error over one phase of the run (phases.csv); the sums are over output samples.
struct PhaseMetrics {
  long samples = 0;
  double sum_e2 = 0, sum_e = 0, max_e = 0;  ///< of |e| [m^2, m, m]
  SquareSum e2;                             ///< sum_e2 kept finite (rmse() when sum_e2 overflows)
  double rmse() const {
    if (!samples) return std::nan("");
    return std::isfinite(sum_e2) ? std::sqrt(sum_e2 / static_cast<double>(samples))
                                 : e2.rms(samples);
  }
  double mean() const { return samples ? sum_e / static_cast<double>(samples) : std::nan(""); }
  double max() const { return samples ? max_e : std::nan(""); }
};

/// One link kind's counters as network.csv reports them for a receiving UAV (the leader link,
/// or its neighbour links summed over the senders the runner kept for it).
struct LinkMetrics {
  bool present = false;  ///< the scenario has this link (network.leader, network.neighbours)
  long sent = 0, received = 0, lost = 0;
  long uses = 0;       ///< steps the information was used, a message in hand (per sender)
  double age_sum = 0;  ///< [s] the sum of the ages at those uses
  double max_age = 0;  ///< [s]
  /// The mean age of the information used [s]; NaN before any use.
  double meanAge() const { return uses > 0 ? age_sum / static_cast<double>(uses) : std::nan(""); }
  template <class Counters> void add(const Counters& c) {
    sent += c.sent;
    received += c.received;
    lost += c.lost;
    uses += c.uses;
    age_sum += c.age_sum;
    max_age = std::max(max_age, c.max_age);
  }
};

struct Metrics {
  double rmse = 0;          ///< sqrt(mean |e|^2) over all samples [m]
  double rmse_settled = 0;  ///< over t >= settle_time [m]
  double max_settled = 0;   ///< max |e| over t >= settle_time [m]
  double dhat_rmse_settled = std::numeric_limits<double>::quiet_NaN();  ///< [N]; NaN: no estimator
  double diverged_at = std::numeric_limits<double>::quiet_NaN();  ///< [s]; NaN: did not diverge
  long samples = 0, settled_samples = 0;
  long converter_singular_steps = 0;  ///< steps where uz + g = 0
  long thrust_limited_steps = 0;      ///< steps where the thrust was clamped
  long solver_warning_steps = 0;      ///< steps where an iterative solver did not report "solved"
  std::string divergence_reason;      ///< why the run stopped early (empty: it did not)
  double min_separation =
      std::numeric_limits<double>::quiet_NaN();  ///< [m] to the nearest other UAV of the
      ///< same controller over the common samples; NaN: alone
  std::vector<PhaseMetrics> phases;  ///< one per Scenario::phases()
  long tilt_limited_steps = 0;       ///< steps where the converter's tilt limit changed the demand
  long rotor_saturated_steps = 0;    ///< steps where a rotor saturated (plant.rotors)
  double wake_time =
      0;  ///< [s] plant.downwash: time spent inside another UAV's wake (downwash.csv)
  double wake_peak_force =
      0;  ///< [N] plant.downwash: the largest force the wakes gave it (downwash.csv)
  double safety_active_time =
      0;  ///< [s] safety.filter: steps whose command it changed, times dt (safety.csv)
  double safety_max_correction =
      0;  ///< [m/s^2] safety.filter: the largest |U - U_law| (safety.csv)
  long safety_infeasible_steps =
      0;  ///< safety.filter: steps with no command satisfying every row (safety.csv)
  LinkMetrics
      leader_link;  ///< network.leader: the UAV's link from the ground station (network.csv)
  LinkMetrics
      neighbour_link;  ///< network.neighbours: what it received from the others (network.csv)
  /// [m] formation.csv: the shape error |(p_j - p_i) - (Delta_j - Delta_i)| over the partners j
  /// still flying and the output samples, RMS and largest; NaN without a partner.
  double shape_rmse = std::numeric_limits<double>::quiet_NaN();
  double shape_max = std::numeric_limits<double>::quiet_NaN();
  double lost_at = std::numeric_limits<double>::quiet_NaN();  ///< [s] faults: lost; NaN: not lost
  double reassigned_at = std::numeric_limits<
      double>::quiet_NaN();  ///< [s] close_ranks: adopted a new slot; NaN: never
  int final_slot =
      0;  ///< the slot it flew last, from 1 (its own index unless close_ranks moved it)
};

struct UavRun {
  std::string controller;
  int uav = 0;                  ///< from 1
  std::vector<Sample> samples;  ///< empty when traces are not kept
  std::vector<V3> positions;    ///< the true position at every output sample (for the separation)
  Metrics metrics;
  std::vector<BoxClearance>
      clearance;  ///< per box of Scenario::scene, over every substep (clearance.csv)
  ClearanceEvent clearance_warning;  ///< the first time closer than safety.min_clearance
  ClearanceEvent contact;            ///< the contact with a solid box that ended the run
  bool diverged() const { return metrics.diverged_at == metrics.diverged_at; }
};

/// Receives the samples of one (controller, UAV) run as they are produced, so that long runs
/// need not hold their traces in memory (the output writer streams them to files).
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  virtual void sample(const Sample& s) = 0;
  /// Called once the run is over, with its metrics (a sink may flush and close files here;
  /// it may throw, and the exception reaches the caller of runScenario).
  virtual void end(const UavRun& /*run*/) {}
};

/// The format of the trace files (formation_sim --format): csv (errors.csv, disturbance.csv,
/// states.csv) or npy (errors.npy, disturbance.npy, states.npy: NumPy structured arrays with the
/// same columns, src/npy.hpp). summary.csv, phases.csv and scenario.yaml are the same in both.
enum class TraceFormat { csv, npy };

}  // namespace formation::sim
