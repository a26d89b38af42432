#include "budget.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "output.hpp"
#include "separation.hpp"
#include "simulation.hpp"

namespace formation::sim {

bool parseTraceFormat(const std::string& text, TraceFormat& format) {
  if (text == "csv")
    format = TraceFormat::csv;
  else if (text == "npy")
    format = TraceFormat::npy;
  else
    return false;
  return true;
}

const char* traceFormatName(TraceFormat format) {
  return format == TraceFormat::npy ? "npy" : "csv";
}

namespace {

std::size_t numberChars(double x) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return static_cast<std::size_t>(r.ptr - buf);
}
std::size_t digits(long v) { return std::to_string(v).size(); }

// Average characters of a number in the columns that follow the simulated state, measured on
// the outputs of config/ (scenario1, realistic/scenario1, physical/scenario1,
// missions/bridge_inspection): errors 19.3, states' position/velocity/angles 18.2, thrust 17.5,
// torques 20.0, the disturbance felt with drag 17.8, an estimate 18.0, a distance 17.5.
constexpr double kErrorChars = 19.3, kStateChars = 18.2, kThrustChars = 17.5, kTorqueChars = 20.0,
                 kDragDisturbanceChars = 17.8, kEstimateChars = 18.0, kDistanceChars = 17.5;

}  // namespace

namespace {

// The columns of the trace rows that follow the flight, in the order errors (ex, ey, ez, norm),
// disturbance (dx, dy, dz, dhat_x, dhat_y, dhat_z), states (x .. psi, ft, tau_*), and their
// average widths in characters measured on config/ (scenario1, realistic/scenario1,
// physical/scenario1, missions/bridge_inspection): the estimate of a column that is not zero.
constexpr int kFlightColumns = 23;
constexpr double kColumnChars[kFlightColumns] = {
    kErrorChars,           kErrorChars,           kErrorChars,           kErrorChars,
    kDragDisturbanceChars, kDragDisturbanceChars, kDragDisturbanceChars, kEstimateChars,
    kEstimateChars,        kEstimateChars,        kStateChars,           kStateChars,
    kStateChars,           kStateChars,           kStateChars,           kStateChars,
    kStateChars,           kStateChars,           kStateChars,           kThrustChars,
    kTorqueChars,          kTorqueChars,          kTorqueChars};

/// What a short flight of one UAV shows of its columns: which stay exactly 0 (a yaw that never
/// moves, the estimate of a controller without one, a symmetric axis), their average widths,
/// and the positions (for the distances of separation.csv).
class PilotSink : public SampleSink {
 public:
  std::array<double, kFlightColumns> chars{};
  std::array<bool, kFlightColumns> nonzero{};
  long samples = 0;
  void sample(const Sample& s) override {
    const double v[kFlightColumns] = {
        s.error.x(),          s.error.y(),          s.error.z(),          s.error.norm(),
        s.disturbance.x(),    s.disturbance.y(),    s.disturbance.z(),    s.estimate.x(),
        s.estimate.y(),       s.estimate.z(),       s.state.position.x(), s.state.position.y(),
        s.state.position.z(), s.state.velocity.x(), s.state.velocity.y(), s.state.velocity.z(),
        s.state.euler.x(),    s.state.euler.y(),    s.state.euler.z(),    s.thrust,
        s.torque.x(),         s.torque.y(),         s.torque.z()};
    for (int k = 0; k < kFlightColumns; ++k) {
      chars[static_cast<std::size_t>(k)] += static_cast<double>(numberChars(v[k]));
      if (v[k] != 0) nonzero[static_cast<std::size_t>(k)] = true;
    }
    ++samples;
  }
};

}  // namespace

namespace {

// The widths of what does not depend on the flight: the time column, the references and a
// force-only wind, formatted exactly at up to 256 sample times (and up to 16 UAVs for the
// references), per sample (the references per sample and UAV).
struct FixedWidths {
  double t = 0, ref = 0, wind = 0;
  bool physical = false;  ///< the disturbance is not the force wind alone
};

FixedWidths fixedWidths(const Scenario& s, long n, long stride, long uavs) {
  const long K = std::min<long>(n, 256), U = std::min<long>(uavs, 16);
  const LeaderTrajectory<double> leader = s.leader.build();
  const FormationSchedule<double> schedule = s.formationSchedule();
  const Wind<double> wind{s.wind};
  const bool physical = s.plant.physical() || !wind.airPart().components.empty();
  double t_chars = 0, ref_chars = 0, wind_chars = 0;
  for (long j = 0; j < K; ++j) {
    const long k =
        K == 1
            ? 0
            : static_cast<long>(std::llround(static_cast<double>(j) * static_cast<double>(n - 1) /
                                             static_cast<double>(K - 1)));
    const double t = static_cast<double>(k * stride) * s.dt;
    t_chars += static_cast<double>(numberChars(t));
    const V3 d = wind(t);
    for (int a = 0; a < 3; ++a) wind_chars += static_cast<double>(numberChars(d[a]));
    const LeaderSample<double> l = evaluate(leader, t);
    for (long u = 0; u < U; ++u) {
      const std::size_t i = static_cast<std::size_t>(U == 1 ? 0 : u * (uavs - 1) / (U - 1));
      const FollowerReference<double> ref = followerReference(l, schedule.offset(i, t));
      for (int a = 0; a < 3; ++a)
        ref_chars += static_cast<double>(numberChars(ref.translation.position[a]));
      ref_chars += static_cast<double>(numberChars(ref.yaw));
    }
  }
  t_chars /= static_cast<double>(K);
  wind_chars /= static_cast<double>(K);
  ref_chars /= static_cast<double>(K * U);
  return FixedWidths{t_chars, ref_chars, wind_chars, physical};
}

}  // namespace

long long csvTraceBytes(const Scenario& s, bool separation, long long& separation_bytes,
                        double pilot_substeps) {
  separation_bytes = 0;
  const long steps = s.steps(), stride = std::max(1L, s.outputStride());
  const long n = (steps + stride - 1) / stride;  // samples per run
  const long uavs = static_cast<long>(s.uavCount());
  if (n <= 0 || uavs <= 0) return 0;
  const FixedWidths fixed = fixedWidths(s, n, stride, uavs);
  const double t_chars = fixed.t, ref_chars = fixed.ref, wind_chars = fixed.wind;
  const bool physical = fixed.physical;
  long uav_digits = 0;  // sum over the UAVs of the digits of its number
  for (long u = 1; u <= uavs; ++u) uav_digits += static_cast<long>(digits(u));
  // A pilot flight per controller of up to 3 UAVs and 128 samples (4e4 substeps in all for the
  // estimate, mpc steps at their worst-case cost, below): a column that stays exactly 0 there is
  // counted as "0", the others at the measured widths above; where the pilot is the whole run,
  // every column at the pilot's own widths.
  const long UP = std::min<long>(uavs, 3);
  const long double pilot_budget =
      static_cast<long double>(pilot_substeps) /
      static_cast<long double>(UP *
                               static_cast<long>(std::max<std::size_t>(1, s.controllers.size())));
  double bytes = 0;
  for (const auto& c : s.controllers) {
    const ControllerCost cost = controllerCost(s, c);
    const long double per_sample = static_cast<long double>(stride) *
                                   static_cast<long double>(s.plant.attitude_substeps) *
                                   cost.step_weight;
    // A step counted at its worst case (mpc: the QP at its iteration cap) may be far cheaper as
    // flown (the registry's pilot_budget: mpc's 64 shares of the pilot's budget).
    const long double budget = cost.pilot_budget * pilot_budget;
    const long pilot =
        std::min<long>(n, static_cast<long>(std::min<long double>(128, budget / per_sample)));
    double numbers = 0, distance_chars = kDistanceChars;  // per sample and UAV; per distance
    long distance_count = 0;
    double distance_sum = 0;
    std::vector<std::vector<V3>> positions;
    for (long u = 0; u < UP; ++u) {
      const std::size_t i = static_cast<std::size_t>(UP == 1 ? 0 : u * (uavs - 1) / (UP - 1));
      PilotSink sink;
      if (pilot >= 4) {
        Scenario p = s;
        p.controllers = {c};
        p.has_downwash =
            false;  // alone: with the downwash the pilot would fly every UAV of the formation
        p.has_safety_filter =
            false;              // likewise with the filter (its corrections are not in the pilot)
        p.has_network = false;  // and with a network, coupling or faults (each other's messages)
        p.has_coupling = false;
        p.faults.clear();
        p.duration = static_cast<double>(pilot * stride) * s.dt;
        const UavRun run = runUav(p, c, i, sink);
        positions.push_back(run.positions);
      }
      const bool measured = sink.samples > 0 && pilot == n;
      double row = 0;
      for (int k = 0; k < kFlightColumns; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        double w = kColumnChars[k];
        if (k >= 7 && k <= 9 && !cost.has_estimator) w = 1;  // no estimate
        if (sink.samples > 0)
          w = !sink.nonzero[kk] ? 1
              : measured        ? sink.chars[kk] / static_cast<double>(sink.samples)
                                : w;
        if (k >= 4 && k <= 6 && !physical) w = wind_chars / 3;  // the force wind, formatted exactly
        if (k >= 4 && k <= 6 && s.has_downwash)
          w = std::max(w, kDragDisturbanceChars);  // the wakes' force (not in the pilot)
        row += w + 1;                              // and its comma
      }
      numbers += row;
    }
    numbers /= static_cast<double>(UP);
    // Distances between the pilot's UAVs, where it is the whole run.
    if (separation && pilot == n) {
      for (std::size_t a = 0; a < positions.size(); ++a)
        for (std::size_t b = a + 1; b < positions.size(); ++b)
          for (std::size_t k = 0; k < std::min(positions[a].size(), positions[b].size()); ++k) {
            distance_sum +=
                static_cast<double>(numberChars((positions[a][k] - positions[b][k]).norm()));
            ++distance_count;
          }
      if (distance_count > 0) distance_chars = distance_sum / static_cast<double>(distance_count);
    }
    // Per sample and UAV: the prefix "controller,uav,", t, the numbers (each after a comma),
    // the references (4), the newlines (3).
    const double per_uav = 3 * t_chars + numbers + ref_chars + 4 + 3;
    const double prefix = static_cast<double>(uavs * static_cast<long>(c.size() + 2) +
                                              uav_digits);  // per sample, all UAVs
    bytes += static_cast<double>(n) * (3 * prefix + static_cast<double>(uavs) * per_uav);
    if (separation && uavs > 1) {
      // Every pair (a < b): "controller,a,b," t "," distance "\n"; each UAV is in uavs - 1 pairs.
      const double pairs = static_cast<double>(uavs) * static_cast<double>(uavs - 1) / 2;
      const double pair_prefix =
          pairs * static_cast<double>(c.size() + 3) + static_cast<double>(uav_digits * (uavs - 1));
      separation_bytes += static_cast<long long>(
          static_cast<double>(n) * (pair_prefix + pairs * (t_chars + 1 + distance_chars + 1)));
    }
  }
  bytes += 31 + 47 + 101;  // the three header lines
  if (separation) separation_bytes += 34;
  return static_cast<long long>(bytes) + separation_bytes;
}

long double mpcStepWeight(const MpcPositionController<double>::Params& p) {
  return ControllerTraits<MpcPositionController<double>>::stepWeight(p);
}

ControllerCost controllerCost(const Scenario& s, const std::string& controller) {
  ControllerCost cost;
  visitController<double>(controller.c_str(), [&](auto tag) {
    using T = ControllerTraits<typename decltype(tag)::type>;
    cost.has_estimator = T::has_estimator;
    cost.step_weight = T::stepWeight(T::params(s));
    cost.pilot_budget = T::pilot_budget;
  });
  return cost;
}

long double boxWork(const Scenario& s) {
  if (s.scene.empty()) return 0;
  return static_cast<long double>(s.controllers.size()) * static_cast<long double>(s.uavCount()) *
         static_cast<long double>(s.steps()) * static_cast<long double>(s.plant.attitude_substeps) *
         static_cast<long double>(s.scene.size()) * kBoxSubstepSteps;
}

long double pairWork(const Scenario& s) {
  if (!s.has_downwash) return 0;
  const long double n = static_cast<long double>(s.uavCount());
  return static_cast<long double>(s.controllers.size()) * static_cast<long double>(s.steps()) *
         static_cast<long double>(s.plant.attitude_substeps) * (n * (n - 1) / 2) *
         kPairSubstepSteps;
}

long double safetyWork(const Scenario& s) {
  if (!s.has_safety_filter) return 0;
  const long double n = static_cast<long double>(s.uavCount());
  const long double looked_at = n - 1 + static_cast<long double>(s.scene.size());
  return static_cast<long double>(s.controllers.size()) * static_cast<long double>(s.steps()) * n *
         (kSafetyStepSteps + looked_at * kSafetyNeighbourSteps);
}

long double networkMessages(const Scenario& s) {
  if (!s.has_network) return 0;
  const long double n = static_cast<long double>(s.uavCount());
  const long double steps = static_cast<long double>(s.steps());
  // One message a step at most: min(rate x duration, steps) per channel.
  const auto perChannel = [&](const LinkModel& m) {
    return std::min(static_cast<long double>(m.rate) * static_cast<long double>(s.duration), steps);
  };
  long double per_controller = 0;
  if (s.network.has_leader) per_controller += perChannel(s.network.leader) * n;
  if (s.network.has_neighbours) per_controller += perChannel(s.network.neighbours) * n * (n - 1);
  return static_cast<long double>(s.controllers.size()) * per_controller;
}

long double messageWork(const Scenario& s) { return networkMessages(s) * kMessageSteps; }

long double scenarioWork(const Scenario& s) {
  long double work = 0;
  const long double per_controller =
      static_cast<long double>(s.steps()) * static_cast<long double>(s.uavCount());
  for (const auto& c : s.controllers) work += per_controller * controllerCost(s, c).step_weight;
  return work + boxWork(s) + pairWork(s) + safetyWork(s) + messageWork(s);
}

std::string workParts(const Scenario& s, const ResourceEstimate& e) {
  std::string parts;
  char b[300];
  auto add = [&parts](const char* part) {
    parts += (parts.empty() ? "" : "; ") + std::string(part);
  };
  if (e.mpc_weight > 1) {
    std::snprintf(b, sizeof b,
                  "each mpc step counted as %.3Lg (gains.mpc: horizon %d, max_iterations %d, the "
                  "QP's worst case)",
                  e.mpc_weight, s.mpc.horizon, s.mpc.max_iterations);
    add(b);
  }
  if (e.box_work > 0) {
    std::snprintf(b, sizeof b,
                  "%.3Lg for scene.boxes: %zu boxes checked at every substep of every UAV "
                  "(attitude_substeps %d)",
                  e.box_work, s.scene.size(), s.plant.attitude_substeps);
    add(b);
  }
  if (e.pair_work > 0) {
    std::snprintf(
        b, sizeof b,
        "%.3Lg for plant.downwash: %.3Lg pairs of UAVs evaluated at every substep "
        "(attitude_substeps %d)",
        e.pair_work,
        static_cast<long double>(s.uavCount()) * static_cast<long double>(s.uavCount() - 1) / 2,
        s.plant.attitude_substeps);
    add(b);
  }
  if (e.safety_work > 0) {
    std::snprintf(b, sizeof b,
                  "%.3Lg for safety.filter: a QP at every step of every UAV, flown in lockstep "
                  "with the %zu others and %zu boxes",
                  e.safety_work, s.uavCount() - 1, s.scene.size());
    add(b);
  }
  if (e.message_work > 0) {
    std::snprintf(b, sizeof b, "%.3Lg for network: %.3Lg messages of its links, flown in lockstep",
                  e.message_work, e.messages);
    add(b);
  }
  return parts;
}

long long seriesRows(const Scenario& s) {
  long long rows = 0;
  if (s.leader.type == LeaderType::series && s.leader.series.spline)
    rows += static_cast<long long>(s.leader.series.spline->t.size());
  for (const auto& w : s.wind)
    if (w.type == WindType::series && w.series) rows += static_cast<long long>(w.series->t.size());
  return rows;
}

ResourceEstimate estimateResources(const Scenario& s, TraceFormat format, bool separation,
                                   double pilot_substeps) {
  ResourceEstimate e;
  e.format = format;
  e.runs = static_cast<long long>(s.controllers.size() * s.uavCount());
  const long long steps = s.steps(), stride = std::max(1L, s.outputStride());
  e.steps = e.runs * steps;
  e.work = scenarioWork(s);
  if (std::find(s.controllers.begin(), s.controllers.end(), "mpc") != s.controllers.end())
    e.mpc_weight = mpcStepWeight(s.mpc);
  e.box_work = boxWork(s);
  e.pair_work = pairWork(s);
  e.safety_work = safetyWork(s);
  e.messages = networkMessages(s);
  e.message_work = messageWork(s);
  e.samples = e.runs * ((steps + stride - 1) / stride);
  e.trace_memory = e.samples * static_cast<long long>(sizeof(Sample));
  e.separation = separation;
  // The csv estimate (a pilot flight of each controller) only where it is needed: npy traces
  // are exact, and only separation.csv needs the csv widths then.
  if (format == TraceFormat::csv || separation)
    e.output_bytes = csvTraceBytes(s, separation, e.separation_bytes, pilot_substeps);
  // npy: fixed-size records after headers whose length does not depend on the row count, so
  // the size is exact (a run that diverges writes fewer rows).
  if (format == TraceFormat::npy)
    e.output_bytes = npyTraceBytes(s.controllers, e.samples) + e.separation_bytes;
  // downwash.csv (plant.downwash): one row per run, "controller,uav," and two numbers of at most
  // 24 characters each, after its 40-character header.
  if (s.has_downwash) {
    std::size_t name = 1;
    for (const auto& c : s.controllers) name = std::max(name, c.size());
    e.output_bytes += 40 + e.runs * static_cast<long long>(name + 8 + 2 * 25);
  }
  // safety.csv (safety.filter): one row per run, "controller,uav,", two numbers of at most 24
  // characters and a count of at most 19 digits, after its 59-character header.
  if (s.has_safety_filter) {
    std::size_t name = 1;
    for (const auto& c : s.controllers) name = std::max(name, c.size());
    e.output_bytes += 59 + e.runs * static_cast<long long>(name + 8 + 2 * 25 + 20);
  }
  // network.csv and formation.csv (a network, coupling or faults): per run at most two link rows
  // of "controller,uav,neighbours," three counts of at most 19 digits and two numbers of at most
  // 24 characters, and one formation row of four numbers, after headers of 57 and 59 characters.
  if (s.hasNetworkOutputs()) {
    std::size_t name = 1;
    for (const auto& c : s.controllers) name = std::max(name, c.size());
    e.output_bytes +=
        57 + 59 +
        e.runs * static_cast<long long>(2 * (name + 8 + 11 + 3 * 20 + 2 * 25) + name + 8 + 4 * 25);
  }
  e.clearance_bytes = clearanceCsvBytes(s);  // at most; 0 without scene.boxes
  e.output_bytes += e.clearance_bytes;
  return e;
}

std::string byteText(long long bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024 && u < 5) {
    v /= 1024;
    ++u;
  }
  char b[48];
  if (u == 0)
    std::snprintf(b, sizeof b, "%lld bytes", bytes);
  else
    std::snprintf(b, sizeof b, "%.3g %s", v, units[u]);
  return b;
}

bool parseByteSize(const std::string& text, long long& bytes) {
  if (text.empty() || text.size() > 24) return false;
  std::size_t digits = 0;
  while (digits < text.size() && text[digits] >= '0' && text[digits] <= '9') ++digits;
  if (digits == 0) return false;
  long long shift = 0;
  const std::string unit = text.substr(digits);
  if (unit == "K" || unit == "k")
    shift = 10;
  else if (unit == "M")
    shift = 20;
  else if (unit == "G")
    shift = 30;
  else if (unit == "T")
    shift = 40;
  else if (!unit.empty())
    return false;
  long long v = 0;
  auto r = std::from_chars(text.data(), text.data() + digits, v);
  if (r.ec != std::errc() || v < 1 || v > (std::numeric_limits<long long>::max() >> shift))
    return false;
  bytes = v << shift;
  return true;
}

void checkBudget(const Scenario& s, const ResourceEstimate& e, const ResourceBudget& b) {
  char what[1000];
  if (e.output_bytes > b.max_output_bytes) {
    std::snprintf(
        what, sizeof what,
        "duration: the run would write %s %s of %s traces%s (%lld runs x %lld samples%s), above "
        "the budget of "
        "%s (--max-output); give a larger output_dt, or raise the budget with --max-output SIZE",
        e.format == TraceFormat::npy ? "up to" : "about", byteText(e.output_bytes).c_str(),
        traceFormatName(e.format), e.clearance_bytes > 0 ? " and clearance.csv" : "", e.runs,
        e.runs ? e.samples / e.runs : 0,
        e.separation
            ? (", and about " + byteText(e.separation_bytes) + " of separation.csv").c_str()
            : "",
        byteText(b.max_output_bytes).c_str());
    throw InputError(s.file, s.duration_line, s.duration_column, what);
  }
  if (e.steps > b.max_steps) {
    std::snprintf(
        what, sizeof what,
        "duration: the run takes %lld steps (%lld runs x %lld), above the budget of %lld steps "
        "(--max-steps); raise it with --max-steps N",
        e.steps, e.runs, e.runs ? e.steps / e.runs : 0, b.max_steps);
    throw InputError(s.file, s.duration_line, s.duration_column, what);
  }
  if (e.work >
      static_cast<long double>(b.max_steps)) {  // the mpc's worst-case steps, the boxes, the pairs
    std::string advice;
    if (e.mpc_weight > 1) advice += "lower gains.mpc.horizon or max_iterations, ";
    if (e.box_work > 0) advice += "use fewer scene.boxes or attitude_substeps, ";
    if (e.pair_work > 0) advice += "fly fewer UAVs with plant.downwash, ";
    if (e.safety_work > 0) advice += "fly fewer UAVs with safety.filter, ";
    if (e.message_work > 0) advice += "fly fewer UAVs or lower the rates of network's links, ";
    std::snprintf(what, sizeof what,
                  "duration: the run takes %lld steps (%lld runs x %lld), about %.3Lg weighted "
                  "(%s), above the budget of "
                  "%lld steps (--max-steps); %sor raise it with --max-steps N",
                  e.steps, e.runs, e.runs ? e.steps / e.runs : 0, e.work, workParts(s, e).c_str(),
                  b.max_steps, advice.c_str());
    throw InputError(s.file, s.duration_line, s.duration_column, what);
  }
}

}  // namespace formation::sim
