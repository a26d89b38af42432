#pragma once
// The bookkeeping of one (controller, UAV) run, whatever flies it (the closed loop's step in
// simulation.cpp, the Python module's formation.fly): the divergence checks, the counts of the
// step reports, the metrics and the output samples.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "clearance.hpp"
#include "run.hpp"

namespace formation::sim {

// One (controller, UAV) run's recorder: beforeStep, afterStep and sample per position step, then finish().
class RunRecorder {
 public:
  RunRecorder(const Scenario& s, const char* controller, std::size_t i, bool has_estimator,
              bool keep_traces, SampleSink* sink)
      : s_(s),
        has_estimator_(has_estimator),
        keep_(keep_traces && !sink),
        sink_(sink),
        phases_(s.phases()),
        clearance_(s) {
    run_.controller = controller;
    run_.uav = static_cast<int>(i) + 1;
    const long steps = s.steps(), stride = s.outputStride();
    if (keep_) run_.samples.reserve(static_cast<std::size_t>(steps / stride + 1));
    run_.positions.reserve(static_cast<std::size_t>(steps / stride + 1));
    run_.metrics.phases.assign(phases_.size(), PhaseMetrics{});
  }

  /// Before the step at t from `state` towards `ref`: false, the run marked diverged, when the
  /// state is not finite or the tracking error is past divergence_limit.
  bool beforeStep(double t, const QuadrotorState<double>& state,
                  const FollowerReference<double>& ref) {
    before_ = state;
    error_ = state.position - ref.translation.position;
    if (state.allFinite() && error_.norm() <= s_.divergence_limit) return true;
    Metrics& m = run_.metrics;
    m.diverged_at = t;
    m.divergence_reason =
        state.allFinite() && error_.allFinite()
            ? "the tracking error exceeded divergence_limit (" + approx(s_.divergence_limit) + " m)"
            : "the state is not finite";
    return false;
  }

  /// The vehicle's true state at time t: at the start (t = 0) and after every substep (the
  /// closed loop's after_substep hook). Allocates nothing.
  void observe(const QuadrotorState<double>& state, double t) {
    clearance_.observe(state.position, state.velocity, t);
  }

  /// After the step at t: false, the run marked diverged, when it touched a solid box, gave a
  /// non-finite value or crashed into the ground; otherwise its report counted.
  bool afterStep(double t, const StepReport& rep) {
    Metrics& m = run_.metrics;
    if (const ClearanceEvent& c = clearance_.contact();
        c.happened()) {  // scene.solid: touched a box
      m.diverged_at = t;
      m.divergence_reason = "touched the box " + s_.scene[static_cast<std::size_t>(c.box)].name +
                            " at t = " + approx(c.t) + " s at " + approx(c.speed) +
                            " m/s (scene.solid; vehicle.radius " + approx(s_.vehicleRadius()) +
                            " m)";
      return false;
    }
    if (!rep.finite) {  // a non-finite control signal or state: diverged in this step
      m.diverged_at = t;
      m.divergence_reason = "a non-finite state or control signal";
      return false;
    }
    if (rep.ground_crash) {  // plant.ground: reached the ground too fast
      m.diverged_at = t;
      m.divergence_reason = "crashed into the ground at " + approx(rep.impact_speed) +
                            " m/s (plant.ground_crash_speed: " + approx(s_.ground.crash_speed) +
                            " m/s)";
      return false;
    }
    if (rep.converter == ConverterStatus::vertical_singular) ++m.converter_singular_steps;
    if (rep.thrust_limited) ++m.thrust_limited_steps;
    if (rep.control != ControlStatus::ok) ++m.solver_warning_steps;
    if (rep.tilt_limited) ++m.tilt_limited_steps;
    if (rep.rotor_saturated) ++m.rotor_saturated_steps;
    return true;
  }

  /// The output sample at t: the state before the step, the signals applied over [t, t + dt):
  /// the disturbance felt at t [N], the estimate m D_hat [N], the realised thrust and torques.
  void sample(double t, const FollowerReference<double>& ref, const V3& d, const V3& dhat,
              const QuadrotorInput<double>& input) {
    Metrics& m = run_.metrics;
    const double e2 = error_.squaredNorm();
    const double e_norm = magnitudeOf(e2, error_);
    ++m.samples;
    sum_e2_.add(e2, e_norm);
    if (t >= s_.settle_time - 1e-9 * s_.dt) {
      ++m.settled_samples;
      sum_e2_settled_.add(e2, e_norm);
      m.max_settled = std::max(m.max_settled, e_norm);
      V3 miss = dhat - d;
      if (!miss.allFinite())
        miss = 2 * (0.5 * dhat - 0.5 * d);  // a difference past the largest double
      const double miss2 = miss.squaredNorm();
      sum_dhat2_settled_.add(miss2, magnitudeOf(miss2, miss));
    }
    run_.positions.push_back(before_.position);
    while (phase_ + 1 < phases_.size() && t >= phases_[phase_].end - 1e-9 * s_.dt) ++phase_;
    if (!phases_.empty() && t >= phases_[phase_].start - 1e-9 * s_.dt) {
      PhaseMetrics& pm = m.phases[phase_];
      const double en = e_norm;
      ++pm.samples;
      pm.sum_e2 += e2;
      pm.e2.add(e2, e_norm);
      pm.sum_e += en;
      pm.max_e = std::max(pm.max_e, en);
    }
    if (keep_ || sink_) {
      Sample smp;
      smp.t = t;
      smp.error = error_;
      smp.disturbance = d;
      smp.estimate = dhat;
      smp.state = before_;
      smp.reference = ref.translation.position;
      smp.yaw_reference = ref.yaw;
      smp.thrust = input.thrust;
      smp.torque = input.torque;
      if (sink_)
        sink_->sample(smp);
      else
        run_.samples.push_back(smp);
    }
  }

  /// The run with its metrics.
  UavRun finish() {
    Metrics& m = run_.metrics;
    m.rmse = sum_e2_.rms(m.samples);
    m.rmse_settled = sum_e2_settled_.rms(m.settled_samples);
    if (!m.settled_samples) m.max_settled = std::nan("");
    if (has_estimator_) m.dhat_rmse_settled = sum_dhat2_settled_.rms(m.settled_samples);
    run_.clearance = clearance_.minima();
    run_.clearance_warning = clearance_.warning();
    run_.contact = clearance_.contact();
    return std::move(run_);
  }

 private:
  static std::string approx(double x) {  // a number for a message: 6 significant digits
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return buf;
  }

  const Scenario& s_;
  const bool has_estimator_, keep_;
  SampleSink* const sink_;
  const std::vector<PhaseSpec> phases_;
  UavRun run_;
  std::size_t phase_ = 0;
  // Sums of squares that stay finite for finite terms (their plain sums, bit for bit, while
  // those are finite): an estimate of 1e243 N is finite, its square is not.
  SquareSum sum_e2_, sum_e2_settled_, sum_dhat2_settled_;
  QuadrotorState<double> before_;
  V3 error_ = V3::Zero();
  ClearanceTracker clearance_;
};

}  // namespace formation::sim
