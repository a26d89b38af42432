// Strict loader for scenario files: every key is checked (unknown keys with "did you mean",
// missing required keys, types, ranges, list lengths) and reported as
// FILE:LINE:COLUMN: error: KEY: WHAT.
#include "scenario.hpp"
#include "scenario_network.hpp"
#include "scenario_safety.hpp"
#include "series_file.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <sstream>

namespace formation::sim {

namespace {
template <class List> std::vector<std::string> controllerNames() {
  std::vector<std::string> names;
  forEachController<double, List>([&](auto tag) { names.emplace_back(decltype(tag)::type::name); });
  return names;
}
}  // namespace
std::string paramErrorMessage(const ParamError& e) {
  if (e.ok()) return "";
  char key[128];
  formatParamKey(e, key, sizeof key);
  std::string got;
  if (e.integer) {
    got = std::to_string(static_cast<long long>(e.value));
  } else if (std::isfinite(e.value)) {
    got = formatDouble(e.value);
  } else {
    got = std::isnan(e.value) ? "nan" : (e.value > 0 ? "inf" : "-inf");
  }
  return std::string(key) + ": expected " + e.expected + ", got " + got;
}

const std::vector<std::string>& knownControllers() {
  static const std::vector<std::string> names = controllerNames<PaperControllers<double>>();
  return names;
}

const std::vector<std::string>& allControllers() {
  static const std::vector<std::string> names = controllerNames<AllControllers<double>>();
  return names;
}

long Scenario::steps() const { return std::lround(duration / dt); }

FormationSchedule<double> Scenario::formationSchedule() const {
  FormationSchedule<double> f;
  f.initial = offsets;
  for (const auto& e : schedule) f.changes.push_back(e.change);
  return f;
}

std::vector<PhaseSpec> Scenario::phases() const {
  std::vector<PhaseSpec> all;
  all.push_back({ground.enabled ? "takeoff" : "approach", ground.enabled ? "takeoff" : "approach",
                 0.0, settle_time});
  double t = settle_time;
  std::string current = formation_name;
  for (const auto& e : schedule) {
    all.push_back({current, "formation", t, e.change.start});
    all.push_back({"to_" + e.name, "transition", std::max(t, e.change.start),
                   e.change.start + e.change.transition});
    t = std::max(t, e.change.start + e.change.transition);
    current = e.name;
  }
  all.push_back({current, "formation", t, duration});
  std::vector<PhaseSpec> out;
  double covered =
      0;  // each phase starts where the previous one ended (take-off may overlap a transition)
  for (auto p : all) {
    p.start = std::max(p.start, covered);
    p.end = std::min(p.end, duration);
    if (p.end > p.start) {
      out.push_back(p);
      covered = p.end;
    }
  }
  return out;
}
long Scenario::outputStride() const { return std::lround(output_dt / dt); }

LeaderTrajectory<double> LeaderSpec::build() const {
  switch (type) {
    case LeaderType::spiral:
      return spiral;
    case LeaderType::harmonic:
      return harmonic;
    case LeaderType::waypoints:
      return WaypointTrajectory<double>::make(waypoints, speed, yaw, turn_rate);
    case LeaderType::hover:
      return hover;
    case LeaderType::series:
      return series;
  }
  return hover;
}

namespace {

/// A number for a message: 6 significant digits.
std::string approx(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

using Reader = YamlReader;

const auto positive = [](double v) { return rules::isPositive(v); };
const auto nonnegative = [](double v) { return rules::isNonnegative(v); };

BsmcPositionGains<double> readPositionGains(const Reader& r, const YAML::Node& n,
                                            const std::string& path) {
  r.checkMap(n, path, fieldKeys<BsmcPositionGains<double>>());
  BsmcPositionGains<double> g;
  readFields(r, n, path, g);
  return g;
}

/// A number > 0, or `auto` (kept as `automatic`: derived later).
double autoNumber(const Reader& r, const YAML::Node& n, const std::string& path, const char* key,
                  double automatic) {
  const YAML::Node v = n[key];
  if (!v) return automatic;
  if (v.IsScalar() && v.Scalar() == "auto") return automatic;
  return r.number(n, path, key, automatic, "> 0 or 'auto'", positive);
}

AttitudeGains<double> readAttitudeGains(const Reader& r, const YAML::Node& n,
                                        const std::string& path) {
  r.checkMap(n, path, fieldKeys<AttitudeGains<double>>());
  AttitudeGains<double> g;
  readFields(r, n, path, g);
  if (n["design"])
    g.design = r.choice(n["design"], path + ".design", {"paper", "robust"}) == "robust"
                   ? AttitudeDesign::robust
                   : AttitudeDesign::paper;
  if (n["bandwidth"] && g.design != AttitudeDesign::robust)
    r.fail(n["bandwidth"],
           path + ".bandwidth: only the robust inner loop has a bandwidth (set design: robust)");
  g.bandwidth = autoNumber(r, n, path, "bandwidth", 0.0);  // 0: derived (deriveDefaults)
  return g;
}

/// A per-axis bound: `auto`, one number > 0 (every axis) or [x, y, z] (each > 0).
Vec3<double> autoBound(const Reader& r, const YAML::Node& n, const std::string& path,
                       const Vec3<double>& automatic) {
  const YAML::Node v = n["bound"];
  const std::string key = path + ".bound";
  if (!v) return automatic;
  if (v.IsScalar() && v.Scalar() == "auto") return automatic;
  Vec3<double> b;
  if (v.IsSequence()) {
    b = r.vec3(v, key);
  } else {
    const double x = r.number(v, key);
    b = Vec3<double>::Constant(x);
  }
  if (!(b.minCoeff() > 0) || !b.allFinite())
    r.fail(v, key + ": expected 'auto', a number > 0 or [x, y, z] each > 0 (m/s^2)");
  return b;
}

RobustRbfParams<double> readRbfRobust(const Reader& r, const YAML::Node& n,
                                      const std::string& path) {
  r.checkMap(n, path, fieldKeys<RobustRbfParams<double>>());
  RobustRbfParams<double> p;
  readFields(r, n, path, p);
  p.bandwidth = autoNumber(r, n, path, "bandwidth", p.bandwidth);
  if (n["leakage"] && !(n["leakage"].IsScalar() && n["leakage"].Scalar() == "auto"))
    p.leakage = r.number(n, path, "leakage", p.leakage, ">= 0 or 'auto'", nonnegative);
  p.boundary_layer = autoNumber(r, n, path, "boundary_layer", p.boundary_layer);
  p.bound = autoBound(r, n, path, p.bound);
  if (n["initial_weights"])
    p.initial_weights =
        r.choice(n["initial_weights"], path + ".initial_weights", {"uniform", "zero"}) == "zero"
            ? RbfInitialWeights::zero
            : RbfInitialWeights::uniform;
  if (n["learning"]) {
    const std::string l =
        r.choice(n["learning"], path + ".learning", {"prediction", "tracking", "composite"});
    p.learning = l == "tracking"
                     ? RbfLearning::tracking
                     : (l == "composite" ? RbfLearning::composite : RbfLearning::prediction);
  }
  return p;
}

ObserverParams<double> readDob(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkMap(n, path, fieldKeys<ObserverParams<double>>());
  ObserverParams<double> p;
  readFields(r, n, path, p);
  p.bandwidth = autoNumber(r, n, path, "bandwidth", p.bandwidth);
  p.boundary_layer = autoNumber(r, n, path, "boundary_layer", p.boundary_layer);
  p.bound = autoBound(r, n, path, p.bound);
  return p;
}

RbfParams<double> readRbf(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkMap(n, path, fieldKeys<RbfParams<double>>());
  RbfParams<double> p;
  readFields(r, n, path, p);
  if (n["initial_weights"])
    p.initial_weights =
        r.choice(n["initial_weights"], path + ".initial_weights", {"uniform", "zero"}) == "zero"
            ? RbfInitialWeights::zero
            : RbfInitialWeights::uniform;
  if (n["update"])
    p.update = r.choice(n["update"], path + ".update", {"per_step", "per_stage"}) == "per_stage"
                   ? RbfUpdate::per_stage
                   : RbfUpdate::per_step;
  return p;
}

SmcPositionController<double>::Params readSmc(const Reader& r, const YAML::Node& n,
                                              const std::string& path) {
  using P = SmcPositionController<double>::Params;
  r.checkMap(n, path, fieldKeys<P>());
  P p;
  readFields(r, n, path, p);
  return p;
}

MpcPositionController<double>::Params readMpc(const Reader& r, const YAML::Node& n,
                                              const std::string& path) {
  using P = MpcPositionController<double>::Params;
  r.checkMap(n, path, fieldKeys<P>());
  P p;
  readFields(r, n, path, p);
  if (n["u_min"]) p.u_min = r.vec3(n["u_min"], path + ".u_min");
  if (n["u_max"]) p.u_max = r.vec3(n["u_max"], path + ".u_max");
  for (int k = 0; k < 3; ++k)
    if (!(p.u_min[k] < p.u_max[k]))
      r.fail(n["u_max"] ? n["u_max"] : n["u_min"],
             path + ": u_min must be below u_max on every axis");
  return p;
}

YawMode<double> readYaw(const Reader& r, const YAML::Node& n, const std::string& key) {
  YawMode<double> y;
  if (!n) return y;
  if (n.IsScalar() && n.Scalar() == "heading") return y;
  if (!n.IsScalar()) r.fail(n, key + ": expected 'heading' or a number in rad");
  const NumberText read =
      parseNumber(n.Scalar(), y.fixed);  // the rule of every number key (text.hpp)
  if (read == NumberText::not_a_number)
    r.fail(n, key + ": expected 'heading' or a number in rad, got '" +
                  YamlReader::shortText(n.Scalar()) + "'");
  if (read == NumberText::not_finite) r.fail(n, key + ": expected a finite number");
  y.heading = false;
  return y;
}

/// A series file's path: relative to the scenario file's folder unless absolute. `shown` is
/// the path as opened and named in messages, `absolute` the one the echo writes (so that the
/// echoed scenario.yaml reloads the same file from any folder).
struct SeriesPath {
  std::string shown, absolute;
};
SeriesPath resolveSeriesPath(const Reader& r, const YAML::Node& n, const std::string& key) {
  const std::string text = r.string(n, key);
  if (text.empty()) r.fail(n, key + ": expected the path of a CSV file");
  for (const char c : text)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      r.fail(n, key + ": expected a path without control characters");
  namespace fs = std::filesystem;
  fs::path p(text);
  if (p.is_relative()) p = fs::path(r.file()).parent_path() / p;
  p = p.lexically_normal();
  std::error_code ec;
  fs::path a = fs::absolute(p, ec);
  if (ec) r.fail(n, key + ": cannot make the path absolute: " + ec.message());
  return {p.string(), a.lexically_normal().string()};
}

/// Reads the series file of `key` (its `file:` node is `file`); file-level errors at `file`.
/// The file's path and digest are added to `files` (Scenario::input_files).
SeriesTable readSeriesTable(const Reader& r, const YAML::Node& file, const std::string& key,
                            const std::vector<std::vector<std::string>>& headers, SeriesPath& where,
                            std::vector<Scenario::InputFile>& files) {
  where = resolveSeriesPath(r, file, key + ".file");
  SeriesTable tab = readSeriesFile(
      where.shown, key, headers, [&](const std::string& m) { r.fail(file, key + ".file: " + m); });
  files.push_back({where.absolute, tab.digest});
  return tab;
}

/// leader: {type: series, file: PATH[, yaw: heading | number]}: the not-a-knot cubic spline
/// through t,x,y,z[,yaw] (series.hpp); a yaw column is unwrapped (each step the short way round).
void readSeriesLeader(const Reader& r, const YAML::Node& n, LeaderSpec& spec,
                      std::vector<Scenario::InputFile>& files) {
  const std::string path = "leader";
  r.checkMap(n, path, {"type", "file", "yaw"});
  spec.type = LeaderType::series;
  const YAML::Node file = r.required(n, path, "file");
  SeriesPath where;
  SeriesTable tab = readSeriesTable(
      r, file, path, {{"t", "x", "y", "z"}, {"t", "x", "y", "z", "yaw"}}, where, files);
  const int dims = static_cast<int>(tab.width());
  spec.series_yaw = dims == 4;
  if (spec.series_yaw && n["yaw"])
    r.fail(n["yaw"],
           "leader.yaw: the file has a yaw column, which gives the yaw; leave leader.yaw out");
  if (spec.series_yaw) {
    double previous = tab.values[3];
    for (std::size_t i = 1; i < tab.rows(); ++i) {
      double& y = tab.values[i * 4 + 3];
      y = previous + wrapAngle(y - previous);
      previous = y;
    }
  }
  spec.yaw = n["yaw"] ? readYaw(r, n["yaw"], "leader.yaw") : YawMode<double>{false, 0.0};
  auto spline =
      std::make_shared<CubicSpline<double>>(CubicSpline<double>::notAKnot(tab.t, tab.values, dims));
  if (!spline->allFinite())
    r.fail(file, "leader.file: the spline through the samples of '" + where.shown +
                     "' is not finite (samples too close in time for their values?)");
  spec.series.spline = std::move(spline);
  spec.series.yaw = spec.yaw;
  spec.series_file = where.absolute;
}

/// The harmonic path's value and first three derivatives (the reference position, velocity,
/// acceleration and jerk: sums of amplitude x angular_frequency^k), and with a heading yaw the
/// products its rate and acceleration take of them, must be finite numbers: bounded on each axis
/// by the sum of |amplitude| |angular_frequency|^k, with a factor 4 of room. A finite frequency
/// such as 1e308 would otherwise give a non-finite reference at t = 0 (a "divergence", exit 3).
/// Reported at the term whose |amplitude| |angular_frequency|^3 is the largest.
void checkHarmonicDerivatives(const Reader& r, const YAML::Node& n,
                              const HarmonicTrajectory<double>& h) {
  const char* axes[3] = {"x", "y", "z"};
  double bound[4] = {0, 0, 0, 0}, horizontal[4] = {0, 0, 0, 0};
  double worst = -1;
  int worst_axis = -1;
  std::size_t worst_term = 0;
  for (int k = 0; k < 3; ++k) {
    double axis_bound[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < h.axis[k].size(); ++i) {
      const HarmonicTerm<double>& t = h.axis[k][i];
      const double a = std::abs(t.amplitude), w = std::abs(t.angular_frequency);
      const double d[4] = {a, a * w, a * w * w, a * w * w * w};
      for (int j = 0; j < 4; ++j) axis_bound[j] += d[j];
      const double size = std::isfinite(d[3]) ? d[3] : std::numeric_limits<double>::infinity();
      if (size > worst || worst_axis < 0) {
        worst = size;
        worst_axis = k;
        worst_term = i;
      }
    }
    for (int j = 0; j < 4; ++j) {
      bound[j] = std::max(bound[j], axis_bound[j]);
      if (k < 2) horizontal[j] = std::max(horizontal[j], axis_bound[j]);
    }
  }
  if (worst_axis < 0) return;
  bool finite = true;
  for (int j = 0; j < 4; ++j) finite = finite && std::isfinite(4 * bound[j]);
  if (finite &&
      h.yaw
          .heading) {  // detail::headingFromMotion: q = |v|^2, n = v x a, n' = v x j, q' = 2 v.a, psi'' = (n' q - n q') / q^2
    const double v = 2 * horizontal[1], a = 2 * horizontal[2], j = 2 * horizontal[3];
    const double q = v * v;
    finite =
        std::isfinite(q * q) && std::isfinite((v * j) * q) && std::isfinite((v * a) * (2 * v * a));
  }
  if (finite) return;
  const std::string key =
      std::string("leader.") + axes[worst_axis] + "[" + std::to_string(worst_term) + "]";
  const YAML::Node term = n[axes[worst_axis]][worst_term];
  const HarmonicTerm<double>& t = h.axis[worst_axis][worst_term];
  const bool frequency = std::abs(t.angular_frequency) > 1;
  const YAML::Node at = frequency ? term["angular_frequency"] : term["amplitude"];
  r.fail(at, key + (frequency ? ".angular_frequency" : ".amplitude") +
                 ": expected a term whose path derivatives (amplitude x angular_frequency^k up to "
                 "the jerk" +
                 (h.yaw.heading ? ", and the heading yaw's rate and acceleration of them" : "") +
                 ") are finite, got " + YamlReader::shortText(at.Scalar()));
}

LeaderSpec readLeader(const Reader& r, const YAML::Node& n,
                      std::vector<Scenario::InputFile>& files) {
  const std::string path = "leader";
  if (!n.IsMap()) r.fail(n, "leader: expected a mapping with a 'type'");
  LeaderSpec spec;
  const std::string type = r.choice(r.required(n, path, "type"), "leader.type",
                                    {"spiral", "harmonic", "waypoints", "hover", "series"});
  if (type == "series") {
    readSeriesLeader(r, n, spec, files);
  } else if (type == "spiral") {
    r.checkMap(n, path, fieldKeys<SpiralTrajectory<double>>({"type"}, true));
    spec.type = LeaderType::spiral;
    readFields(r, n, path, spec.spiral);
  } else if (type == "harmonic") {
    r.checkMap(n, path, fieldKeys<HarmonicTrajectory<double>>({"type"}, true));
    spec.type = LeaderType::harmonic;
    auto& h = spec.harmonic;
    readFields(r, n, path, h);  // offset; the axes' terms and the yaw by hand
    const char* axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      const YAML::Node terms = n[axes[k]];
      if (!terms) continue;
      const std::string key = std::string("leader.") + axes[k];
      if (!terms.IsSequence())
        r.fail(terms, key + ": expected a list of {amplitude, angular_frequency, phase}");
      for (std::size_t i = 0; i < terms.size(); ++i) {
        const std::string tk = key + "[" + std::to_string(i) + "]";
        r.checkMap(terms[i], tk, fieldKeys<HarmonicTerm<double>>());
        HarmonicTerm<double> term;
        readFields(r, terms[i], tk, term);
        h.axis[k].push_back(term);
      }
    }
    h.yaw = readYaw(r, n["yaw"], "leader.yaw");
    spec.yaw = h.yaw;
    checkHarmonicDerivatives(r, n, h);
  } else if (type == "waypoints") {
    r.checkMap(n, path, fieldKeys<LeaderSpec>({"type"}, true));
    spec.type = LeaderType::waypoints;
    const YAML::Node pts =
        r.required(n, path, "points");  // points and yaw by hand beside LeaderSpec's table
    spec.waypoints = r.vec3List(pts, "leader.points");
    if (spec.waypoints.size() < 2)
      r.fail(pts, "leader.points: expected at least 2 waypoints, got " +
                      std::to_string(spec.waypoints.size()));
    readFields(r, n, path, spec);  // speed, turn_rate
    spec.yaw = readYaw(r, n["yaw"], "leader.yaw");
  } else {
    r.checkMap(n, path, fieldKeys<HoverTrajectory<double>>({"type"}, true));
    spec.type = LeaderType::hover;
    readFields(r, n, path, spec.hover);
  }
  return spec;
}

/// `type: dryden` (dryden.hpp): intensity + altitude, or sigma + length_scale; airspeed.
WindComponent<double> readDryden(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkMap(
      n, path,
      {"type", "kind", "intensity", "altitude", "sigma", "length_scale", "airspeed", "uavs"});
  WindComponent<double> w;
  w.type = WindType::dryden;
  w.kind = WindKind::velocity;
  if (n["kind"] &&
      r.choice(n["kind"], path + ".kind", {"force", "velocity", "acceleration"}) != "velocity")
    r.fail(n["kind"],
           path + ".kind: a dryden component is always an air velocity (kind: velocity)");
  auto& d = w.dryden;
  readNamedField(r, n, path, d, "airspeed");
  if (n["intensity"]) {
    if (n["sigma"])
      r.fail(n["sigma"],
             path + ": give either intensity (with altitude) or sigma and length_scale");
    if (n["length_scale"])
      r.fail(n["length_scale"],
             path + ": give either intensity (with altitude) or sigma and length_scale");
    const std::string level =
        r.choice(n["intensity"], path + ".intensity", {"light", "moderate", "severe"});
    const double altitude = r.requiredNumber(n, path, "altitude", rules::dryden_altitude);
    drydenLowAltitude(level == "light"      ? TurbulenceIntensity::light
                      : level == "moderate" ? TurbulenceIntensity::moderate
                                            : TurbulenceIntensity::severe,
                      altitude, d.sigma, d.length_scale);
  } else {
    if (!n["sigma"])
      r.fail(n, "missing required key '" + path + ".intensity' (or '" + path + ".sigma' and '" +
                    path + ".length_scale')");
    if (n["altitude"]) r.fail(n["altitude"], path + ".altitude: only used with intensity");
    readNamedField(r, n, path, d, "sigma");
    r.required(n, path, "length_scale");
    readNamedField(r, n, path, d, "length_scale");
  }
  return w;
}

WindKind readKind(const Reader& r, const YAML::Node& n, const std::string& key) {
  const std::string k = r.choice(n, key, {"force", "velocity", "acceleration"});
  return k == "velocity"       ? WindKind::velocity
         : k == "acceleration" ? WindKind::acceleration
                               : WindKind::force;
}

/// `uavs: [i, ...]`: the UAVs (1-based in the file, 0-based in the component) a component acts on.
std::vector<std::size_t> readUavs(const Reader& r, const YAML::Node& n, const std::string& path,
                                  std::size_t uav_count) {
  const YAML::Node u = n["uavs"];
  if (!u) return {};
  const std::string key = path + ".uavs";
  const std::string range = "from 1 to " + std::to_string(uav_count);
  if (!u.IsSequence() || u.size() == 0)
    r.fail(u, key + ": expected a non-empty list of UAV numbers (" + range + ")");
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const YAML::Node item = u[i];
    const std::string k = key + "[" + std::to_string(i) + "]";
    if (!item.IsScalar()) r.fail(item, k + ": expected an integer " + range);
    const std::string& text = item.Scalar();
    long long v = 0;
    const auto res = std::from_chars(text.data(), text.data() + text.size(), v);
    if (res.ec != std::errc() || res.ptr != text.data() + text.size() || v < 1 ||
        static_cast<unsigned long long>(v) > uav_count)
      r.fail(item, k + ": expected an integer " + range + " (a UAV of formation.offsets), got " +
                       Reader::shortText(text));
    const std::size_t index = static_cast<std::size_t>(v - 1);
    if (std::find(out.begin(), out.end(), index) != out.end())
      r.fail(item, k + ": UAV " + text + " is listed twice");
    out.push_back(index);
  }
  return out;
}

/// `type: series` (series.hpp): the samples of `file` (t,x,y,z), their unit given by `kind`.
WindComponent<double> readSeriesWind(const Reader& r, const YAML::Node& n, const std::string& path,
                                     std::vector<Scenario::InputFile>& files) {
  r.checkMap(n, path,
             {"type", "file", "kind", "scale", "time_offset", "interpolation", "outside", "uavs"});
  WindComponent<double> w;
  w.type = WindType::series;
  const YAML::Node kind = n["kind"];
  if (!kind)
    r.fail(n, "missing required key '" + path +
                  ".kind' (force, acceleration or velocity: the unit of the file's x, y, z)");
  w.kind = readKind(r, kind, path + ".kind");
  w.scale = r.number(n, path, "scale", 1.0);
  w.time_offset = r.number(n, path, "time_offset", 0.0);
  if (n["interpolation"])
    w.interpolation =
        r.choice(n["interpolation"], path + ".interpolation", {"linear", "hold"}) == "hold"
            ? SeriesInterpolation::hold
            : SeriesInterpolation::linear;
  if (n["outside"]) {
    const std::string o = r.choice(n["outside"], path + ".outside", {"hold", "zero", "repeat"});
    w.outside = o == "zero"     ? SeriesOutside::zero
                : o == "repeat" ? SeriesOutside::repeat
                                : SeriesOutside::hold;
  }
  const YAML::Node file = r.required(n, path, "file");
  SeriesPath where;
  const SeriesTable tab = readSeriesTable(r, file, path, {{"t", "x", "y", "z"}}, where, files);
  auto series = std::make_shared<Series3<double>>();
  series->t = tab.t;
  series->value.resize(tab.rows());
  for (std::size_t i = 0; i < tab.rows(); ++i) {
    series->value[i] = V3(tab.values[i * 3], tab.values[i * 3 + 1], tab.values[i * 3 + 2]);
    // Linear interpolation takes the difference of neighbouring rows: it must be finite.
    if (i > 0 && !(series->value[i] - series->value[i - 1]).allFinite())
      throw InputError(where.shown, tab.lines[i], 1,
                       path + ": the change from the previous row (line " +
                           std::to_string(tab.lines[i - 1]) + ") is not a finite number");
  }
  series->source = where.absolute;
  w.series = std::move(series);
  return w;
}

WindComponent<double> readWind(const Reader& r, const YAML::Node& n, const std::string& path,
                               const Scenario& s, std::vector<Scenario::InputFile>& files) {
  if (!n.IsMap()) r.fail(n, path + ": expected a mapping with a 'type'");
  const std::string type =
      r.choice(r.required(n, path, "type"), path + ".type",
               {"constant", "step", "rectangle", "one_minus_cosine", "sine", "dryden", "series"});
  WindComponent<double> w;
  if (type == "dryden") {
    w = readDryden(r, n, path);
  } else if (type == "series") {
    w = readSeriesWind(r, n, path, files);
  } else {
    if (n["kind"]) w.kind = readKind(r, n["kind"], path + ".kind");
    if (type == "constant") {
      r.checkMap(n, path, {"type", "kind", "amplitude", "uavs"});
      w.type = WindType::constant;
    } else if (type == "step") {
      r.checkMap(n, path, {"type", "kind", "start", "amplitude", "uavs"});
      w.type = WindType::step;
      w.start = r.requiredNumber(n, path, "start");
    } else if (type == "rectangle" || type == "one_minus_cosine") {
      if (type == "rectangle") {
        r.checkMap(n, path, {"type", "kind", "start", "duration", "amplitude", "uavs"});
        w.type = WindType::rectangle;
      } else {
        r.checkMap(n, path,
                   {"type", "kind", "start", "duration", "amplitude", "wavelength", "uavs"});
        w.type = WindType::one_minus_cosine;
        if (n["wavelength"])
          w.wavelength = r.choice(n["wavelength"], path + ".wavelength", {"full", "half"}) == "half"
                             ? GustWavelength::half
                             : GustWavelength::full;
      }
      w.start = r.requiredNumber(n, path, "start");
      w.duration = r.requiredNumber(n, path, "duration", rules::positive);
    } else {
      r.checkMap(n, path, {"type", "kind", "amplitude", "angular_frequency", "phase", "uavs"});
      w.type = WindType::sine;
      w.angular_frequency = r.requiredNumber(n, path, "angular_frequency");
      w.phase = r.number(n, path, "phase", 0.0);
    }
    w.amplitude = r.vec3(r.required(n, path, "amplitude"), path + ".amplitude");
  }
  w.uavs = readUavs(r, n, path, s.uavCount());
  // An acceleration acts on the true vehicle (plant.mass when set, else vehicle.mass).
  if (w.kind == WindKind::acceleration) w.mass = s.plant.trueVehicle(s.vehicle).mass;
  if (w.type == WindType::series) {  // the scaled samples (times the mass) must stay finite
    double peak = 0;
    for (const V3& v : w.series->value) peak = std::max(peak, v.cwiseAbs().maxCoeff());
    const double gain = std::abs(w.scale) * (w.kind == WindKind::acceleration ? w.mass : 1.0);
    if (!std::isfinite(peak * gain))
      r.fail(n["scale"] ? n["scale"] : n, path + ".scale: the scaled samples (peak " +
                                              approx(peak) + " x " + approx(gain) +
                                              ") are not finite numbers");
  }
  return w;
}

/// plant.ground and plant.ground_crash_speed (GroundParams' table); the rule that ties them,
/// no crash speed without the ground, is written here.
void readGround(const Reader& r, const YAML::Node& plant, GroundParams<double>& g) {
  readNamedField(r, plant, "plant", g, "ground");
  if (plant["ground_crash_speed"]) {
    if (!g.enabled)
      r.fail(plant["ground_crash_speed"],
             "plant.ground_crash_speed: has no effect without plant.ground: true");
    readNamedField(r, plant, "plant", g, "ground_crash_speed");
  }
}

std::string readPhaseName(const Reader& r, const YAML::Node& n, const std::string& key) {
  return r.plainName(n, key);
}

const char* leaderTypeName(LeaderType t) {
  switch (t) {
    case LeaderType::spiral:
      return "spiral";
    case LeaderType::harmonic:
      return "harmonic";
    case LeaderType::waypoints:
      return "waypoints";
    case LeaderType::hover:
      return "hover";
    case LeaderType::series:
      return "series";
  }
  return "?";
}

// A schedule entry's start: `start`, or `at_waypoint: K` (the time the leader reaches
// leader.points[K], from the waypoint path the leader flies) plus `delay`. `start` beside
// `at_waypoint` (as the echo writes it) must be the time they resolve to, exactly.
void readScheduleStart(const Reader& r, const YAML::Node& e, const std::string& key,
                       const Scenario& s, const WaypointTrajectory<double>* path,
                       ScheduleEntry& entry) {
  FormationChange<double>& c = entry.change;
  const YAML::Node at = e["at_waypoint"];
  if (!at) {
    if (e["delay"])
      r.fail(e["delay"],
             key + ".delay: only with at_waypoint (the delay after the leader reaches it)");
    if (!e["start"])
      r.fail(e, "missing required key '" + key + ".start' (or '" + key + ".at_waypoint')");
    c.start = r.requiredNumber(e, key, "start", ">= 0", nonnegative);
    return;
  }
  if (!path)
    r.fail(at, key +
                   ".at_waypoint: needs a waypoints leader (leader.type: waypoints), this one is " +
                   leaderTypeName(s.leader.type) + "; give start instead");
  const long long count = static_cast<long long>(s.leader.waypoints.size());
  constexpr IntegerRule waypoint_index{0, 2147483647, "an integer from 0 to 2147483647"};
  entry.at_waypoint = r.integer(e, key, "at_waypoint", 0, waypoint_index);
  if (entry.at_waypoint >= count)
    r.fail(at, key + ".at_waypoint: expected a waypoint from 0 to " + std::to_string(count - 1) +
                   " (leader.points has " + std::to_string(count) + ", counted from 0), got " +
                   std::to_string(entry.at_waypoint));
  entry.delay = r.number(e, key, "delay", 0.0);
  const double arrival = path->arrivalTime(static_cast<std::size_t>(entry.at_waypoint));
  const double start = arrival + entry.delay;
  const YAML::Node place = e["delay"] ? e["delay"] : at;
  if (!std::isfinite(start))
    r.fail(place, key + ".at_waypoint: the leader reaches leader.points[" +
                      std::to_string(entry.at_waypoint) + "] at " + formatDouble(arrival) +
                      " s; with the delay the start is not finite");
  if (start < 0)
    r.fail(place, key + ".delay: the leader reaches leader.points[" +
                      std::to_string(entry.at_waypoint) + "] at " + formatDouble(arrival) +
                      " s; with a delay of " + formatDouble(entry.delay) +
                      " s the start would be " + formatDouble(start) + " s, before 0");
  if (e["start"]) {
    const double given = r.number(e["start"], key + ".start");
    if (given != start)
      r.fail(e["start"], key + ".start: " + formatDouble(given) +
                             " s is not the time at_waypoint " + std::to_string(entry.at_waypoint) +
                             " with a delay of " + formatDouble(entry.delay) + " s resolves to (" +
                             formatDouble(start) + " s); give start or at_waypoint");
  }
  c.start = start;
}

// formation.schedule: a list of {start | at_waypoint [+ delay], offsets, transition[, name]},
// starts increasing, each transition > 0 and over before the next start, one offset per UAV in
// every set.
std::vector<ScheduleEntry> readSchedule(const Reader& r, const YAML::Node& n, const Scenario& s,
                                        std::vector<Warning>& warnings) {
  if (!n.IsSequence() || n.size() == 0)
    r.fail(n, "formation.schedule: expected a non-empty list of {start, offsets, transition}");
  std::vector<ScheduleEntry> out;
  std::set<std::string> names = {s.formation_name};
  // The path the leader flies (LeaderSpec::build), for the times at_waypoint resolves to.
  WaypointTrajectory<double> path;
  if (s.leader.type == LeaderType::waypoints)
    path = WaypointTrajectory<double>::make(s.leader.waypoints, s.leader.speed, s.leader.yaw,
                                            s.leader.turn_rate);
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string key = "formation.schedule[" + std::to_string(i) + "]";
    const YAML::Node e = n[i];
    r.checkMap(e, key, {"start", "offsets", "transition", "name", "at_waypoint", "delay"});
    ScheduleEntry entry;
    FormationChange<double>& c = entry.change;
    readScheduleStart(r, e, key, s, s.leader.type == LeaderType::waypoints ? &path : nullptr,
                      entry);
    const YAML::Node start_node = e["start"] ? e["start"] : e["at_waypoint"];
    c.transition = r.requiredNumber(e, key, "transition", rules::positive);
    const YAML::Node offsets = r.required(e, key, "offsets");
    c.offsets = r.vec3List(offsets, key + ".offsets");
    if (c.offsets.size() != s.offsets.size())
      r.fail(offsets, key + ".offsets: " + std::to_string(c.offsets.size()) + " offsets for " +
                          std::to_string(s.offsets.size()) +
                          " UAVs (formation.offsets); expected one per UAV");
    entry.name = e["name"] ? readPhaseName(r, e["name"], key + ".name")
                           : "formation_" + std::to_string(i + 1);
    if (!names.insert(entry.name).second)
      r.fail(e["name"] ? e["name"] : e,
             key + ".name: '" + entry.name + "' names an earlier formation too");
    if (!out.empty()) {
      const FormationChange<double>& p = out.back().change;
      if (!(c.start > p.start))
        r.fail(start_node, key + ".start: " + formatDouble(c.start) +
                               " s is not after the previous start (" + formatDouble(p.start) +
                               " s); starts must increase");
      if (!(p.start + p.transition <= c.start))
        r.fail(start_node, key + ".start: " + formatDouble(c.start) +
                               " s is before the previous transition ends (" +
                               formatDouble(p.start) + " + " + formatDouble(p.transition) + " = " +
                               formatDouble(p.start + p.transition) + " s)");
    }
    if (c.start >= s.duration)
      r.warn(start_node,
             key + ".start: " + formatDouble(c.start) + " s is not before the end of the run (" +
                 formatDouble(s.duration) + " s): this change has no effect",
             warnings);
    out.push_back(std::move(entry));
  }
  return out;
}

RotorParams<double> readRotors(const Reader& r, const YAML::Node& n, const std::string& path,
                               double arm_length) {
  std::vector<std::string> keys = fieldKeys<RotorParams<double>>();
  keys.insert(std::find(keys.begin(), keys.end(), "max_thrust"),
              "max_speed");  // or max_thrust: k_f max_speed^2
  r.checkMap(n, path, keys);
  RotorParams<double> p;
  p.arm_length = arm_length;
  p.configuration =
      r.choice(r.required(n, path, "configuration"), path + ".configuration", {"x", "plus"}) == "x"
          ? RotorConfiguration::x
          : RotorConfiguration::plus;
  readNamedField(r, n, path, p, "thrust_coefficient");
  readNamedField(r, n, path, p, "torque_coefficient");
  if (n["max_speed"] && n["max_thrust"])
    r.fail(n["max_thrust"], path + ": give max_speed or max_thrust, not both");
  if (n["max_speed"]) {
    const double w = r.number(n, path, "max_speed", 0.0, rules::positive);
    p.max_thrust = p.thrust_coefficient * w * w;
    // A derived quantity: k_f w^2 overflows to inf (max_speed 1e200) or underflows to 0 (1e-200).
    if (!rules::isPositive(p.max_thrust) || !rules::isPositive(p.maxCollective()))
      r.fail(n["max_speed"],
             path +
                 ".max_speed: expected a speed whose max_thrust = thrust_coefficient * max_speed^2 "
                 "(and 4 max_thrust) is finite and > 0, got " +
                 YamlReader::shortText(n["max_speed"].Scalar()) +
                 " (max_thrust = " + approx(p.max_thrust) + " N)");
  } else if (n["max_thrust"]) {
    p.max_thrust = r.number(n, path, "max_thrust", 0.0, rules::positive);
  } else {
    r.fail(n, "missing required key '" + path + ".max_speed' (or '" + path + ".max_thrust')");
  }
  readNamedField(r, n, path, p, "time_constant");
  return p;
}

SensorParams<double> readSensors(const Reader& r, const YAML::Node& n, double substep) {
  const std::string path = "sensors";
  r.checkMap(n, path, fieldKeys<SensorParams<double>>());
  SensorParams<double> p;
  readFields(r, n, path, p);
  const long k = rules::delaySubsteps(p.delay, substep);  // the library's rule (validateSensors)
  if (k < 0)
    r.fail(n["delay"],
           "sensors.delay: expected a whole multiple of the substep dt / attitude_substeps (" +
               formatDouble(substep) + " s: 1, 2, ... of them) or 0, got " +
               YamlReader::shortText(n["delay"].Scalar()));
  if (k > rules::max_delay_substeps) r.fail(n["delay"], "sensors.delay: at most 100000 substeps");
  return p;
}

bool isWholeMultiple(double a, double b) {
  const double k = a / b;
  return k >= 1 - 1e-9 && std::abs(k - std::round(k)) < 1e-9 * std::max(1.0, k);
}

/// plant.rotational, plant.rotors, plant.drag, plant.mass, plant.inertia (physical_plant.hpp).
void readPhysicalPlant(const Reader& r, const YAML::Node& plant, Scenario& s) {
  if (plant["rotational"])
    s.plant.rotational =
        r.choice(plant["rotational"], "plant.rotational", {"euler", "rigid_body"}) == "rigid_body"
            ? RotationalModel::rigid_body
            : RotationalModel::euler;
  if (plant["rotors"]) {
    s.plant.has_rotors = true;
    s.plant.rotors = readRotors(r, plant["rotors"], "plant.rotors", s.vehicle.arm_length);
  }
  readFields(r, plant, "plant", s.plant);  // drag, mass, inertia: PlantOptions' table
}

/// plant.downwash: true (the defaults), false, or a mapping of the model's parameters
/// (include/formation/downwash.hpp); the wake's default half-width at the rotor plane is the
/// vehicle's arm plus the rotor radius.
void readDownwash(const Reader& r, const YAML::Node& n, Scenario& s) {
  const std::string path = "plant.downwash";
  const std::vector<std::string> keys = fieldKeys<DownwashParams<double>>();
  const std::string expected = path + ": expected true, false or a mapping of {" + join(keys) + "}";
  DownwashParams<double> p;
  if (n.IsScalar()) {
    bool on = false;
    try {
      on = n.as<bool>();
    } catch (const YAML::Exception&) {
      r.fail(n, expected + ", got '" + Reader::shortText(n.Scalar()) + "'");
    }
    if (!on) return;
    p.wake_radius = s.vehicle.arm_length + p.rotor_radius;
  } else if (n.IsMap()) {
    r.checkMap(n, path, keys);
    readFields(r, n, path, p);
    if (!n["wake_radius"]) p.wake_radius = s.vehicle.arm_length + p.rotor_radius;
  } else {
    r.fail(n, expected);
  }
  if (!(p.wake_radius > 0 && p.wake_radius <= 100))  // the default, from vehicle.arm_length
    r.fail(n, path + ".wake_radius: its default vehicle.arm_length + rotor_radius = " +
                  approx(p.wake_radius) +
                  " m is not in (0, 100] m; give plant.downwash.wake_radius");
  // What the model derives (disk area, jet scale) is checked by validateDownwash, at the key.
  s.has_downwash = true;
  s.downwash = p;
}

/// The node a library error (formation/validate.hpp) is about: its key's, or the deepest
/// ancestor the file has (a derived or defaulted value), or the document.
YAML::Node nodeOf(const YAML::Node& root, const ParamError& e, bool& own) {
  own = false;
  std::vector<std::string> parts;
  if (e.section) {
    std::string sec = e.section;
    std::size_t pos = 0;
    for (;;) {
      const std::size_t dot = sec.find('.', pos);
      parts.push_back(sec.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos));
      if (dot == std::string::npos) break;
      pos = dot + 1;
    }
  }
  YAML::Node at = root;
  auto child = [](const YAML::Node& n, const std::string& k) -> YAML::Node {
    if (!n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& cn = n;
    return cn[k];
  };
  for (const auto& part : parts) {
    const YAML::Node next = child(at, part);
    if (!next) return at;
    at = next;
  }
  if (e.index >= 0) {
    if (!at.IsSequence() || static_cast<std::size_t>(e.index) >= at.size()) return at;
    at = at[static_cast<std::size_t>(e.index)];
  }
  const YAML::Node leaf = child(at, e.key);
  own = leaf.IsDefined();
  return leaf ? leaf : at;
}

/// The library's checks on what was read and on what is derived from it (the substep, the
/// command filter, the rotors' collective and yaw ratio, the Dryden filters, the drag's
/// stability, the sensor delay, each controller's derived defaults): the functions a C++ or
/// Python user's structs go through (formation/validate.hpp), reported at the key.
}  // namespace

ParamError validateScenarioParams(const Scenario& s) {
  const double h = s.substep();
  ParamError e;
  if (!(e = validateStep(s.dt, s.plant.attitude_substeps)).ok()) return e;
  if (!(e = validateVehicle(s.vehicle)).ok()) return e;
  if (!(e = validatePlant(s.plant)).ok()) return e;
  if (!(e = validateGround(s.ground)).ok()) return e;
  if (!(e = validateWind(Wind<double>{s.wind}, h)).ok()) return e;
  if (!(e = validateAirDrag(Wind<double>{s.wind}, s.plant)).ok()) return e;
  if (!(e = validateSensors(s.sensors, h)).ok()) return e;
  if (!(e = validateAttitudeGains(s.attitude_gains, h)).ok()) return e;
  if (!(e = validateDragStability(s.vehicle, s.plant, h)).ok()) return e;
  if (s.has_downwash && !(e = validateDownwash(s.downwash)).ok()) return e;
  if (!(e = validatePositionGains(s.position_gains)).ok()) return e;
  if (!(e = validateRbf(s.rbf)).ok()) return e;
  if (!(e = validateRbfRobust(s.rbf_robust)).ok()) return e;
  if (!(e = validateObserver(s.dob)).ok()) return e;
  if (!(e = validateSmc(s.smc)).ok()) return e;
  if (!(e = validateMpc(s.mpc)).ok()) return e;
  if (!(e = validateNetworkParams(s)).ok()) return e;
  // Each controller's model as the simulation builds it, its derived defaults filled in: every
  // controller, not only the file's (--controllers may pick another).
  forEachController<double>([&](auto tag) {
    if (e.ok()) e = validateModel(uavModelFor<typename decltype(tag)::type>(s));
  });
  return e;
}

std::optional<StartContact> startTouchingBox(const Scenario& s) {
  if (!s.scene_solid) return std::nullopt;
  const double radius = s.vehicleRadius();
  for (std::size_t i = 0; i < s.initial_positions.size(); ++i)
    for (std::size_t k = 0; k < s.scene.size(); ++k) {
      const SceneBox& b = s.scene[k];
      const double c =
          sphereClearance(AxisBox<double>{b.min, b.max}, s.initial_positions[i], radius);
      if (c <= 0) return StartContact{i, k, c};
    }
  return std::nullopt;
}

std::string startContactMessage(const Scenario& s, const StartContact& c) {
  return "UAV " + std::to_string(c.uav + 1) + " starts touching the box " + s.scene[c.box].name +
         " (clearance " + approx(c.clearance) + " m with vehicle.radius " +
         approx(s.vehicleRadius()) + " m) with scene.solid: true";
}

namespace {

void validateLoaded(const Reader& r, const YAML::Node& root, const Scenario& s) {
  const auto check = [&](const ParamError& e) {
    if (e.ok()) return;
    char key[128];
    formatParamKey(e, key, sizeof key);
    bool own = false;
    const YAML::Node at = nodeOf(root, e, own);
    std::string got;
    if (own && at.IsScalar() && at.Scalar() != "auto")
      got = YamlReader::shortText(at.Scalar());  // as written
    else if (e.integer)
      got = std::to_string(static_cast<long long>(e.value));
    else
      got = std::isfinite(e.value) ? formatDouble(e.value) : approx(e.value);
    r.fail(at, std::string(key) + ": expected " + e.expected + ", got " + got);
  };
  check(validateScenarioParams(s));
}

// What needs the scene's boxes (vehicle.radius, safety.min_clearance) and, with scene.solid,
// starts clear of every box.
void readClearanceChecks(const Reader& r, const YAML::Node& root, const Scenario& s) {
  if (s.scene.empty()) {
    const bool filter =
        root["safety"] && root["safety"]["filter"];  // its spheres are vehicle.radius too
    if (const YAML::Node v = root["vehicle"]; v && v["radius"] && !filter)
      r.fail(v["radius"],
             "vehicle.radius: has no effect without scene.boxes (the clearance to them)");
    if (const YAML::Node safety = root["safety"]; safety && safety["min_clearance"])
      r.fail(safety["min_clearance"], "safety.min_clearance: has no effect without scene.boxes");
    return;
  }
  if (const auto c = startTouchingBox(s)) {  // the batch's jittered starts go through it too
    const YAML::Node starts = root["formation"]["initial_positions"];
    r.fail(starts[c->uav], "formation.initial_positions[" + std::to_string(c->uav) +
                               "]: " + startContactMessage(s, *c));
  }
}

/// name, description, duration, dt, attitude_substeps, output_dt, seed, settle_time, divergence_limit, integrator.
void readTopLevel(const Reader& r, const YAML::Node& root, Scenario& s) {
  const YAML::Node name = r.required(root, "", "name");
  s.name = r.plainName(name, "name");
  if (root["description"]) s.description = r.string(root["description"], "description");
  readNamedField(r, root, "", s, "duration");  // the numbers from the top-level table, in its order
  {
    const YAML::Mark m = r.placeOf(root["duration"]);
    s.duration_line = m.line >= 0 ? m.line + 1 : 1;
    s.duration_column = m.column >= 0 ? m.column + 1 : 1;
  }
  readNamedField(r, root, "", s, "dt");
  if (s.dt > s.duration)
    r.fail(root["dt"], "dt: must not exceed duration (" + formatDouble(s.duration) + " s)");
  if (!isWholeMultiple(s.duration, s.dt))
    r.fail(root["duration"],
           "duration: expected a whole multiple of dt (" + formatDouble(s.dt) + " s)");
  if (s.duration / s.dt > 1e8) r.fail(root["duration"], "duration: more than 1e8 steps of dt");
  s.plant.attitude_substeps = r.integer(root, "", "attitude_substeps", 1, rules::attitude_substeps);
  s.output_dt = s.dt;  // the default
  readNamedField(r, root, "", s, "output_dt");
  if (!isWholeMultiple(s.output_dt, s.dt))
    r.fail(root["output_dt"],
           "output_dt: expected a whole multiple of dt (" + formatDouble(s.dt) + " s)");
  // seed: 63 bits, the echo (and a batch run's scenario.yaml) writes it as a signed 64-bit value.
  readNamedField(r, root, "", s, "seed");
  readNamedField(r, root, "", s, "settle_time");
  if (s.settle_time >= s.duration) {
    if (root["settle_time"])
      r.fail(root["settle_time"],
             "settle_time: must be below duration (" + formatDouble(s.duration) + " s)");
    r.fail(root["duration"], "duration: must exceed settle_time (default " +
                                 formatDouble(s.settle_time) + " s); give a smaller settle_time");
  }
  readNamedField(r, root, "", s, "divergence_limit");
  if (root["integrator"])
    s.plant.integrator = r.choice(root["integrator"], "integrator", {"rk4", "euler"}) == "euler"
                             ? Integrator::euler
                             : Integrator::rk4;
}

/// vehicle: its table (QuadrotorParams), max_tilt and radius.
void readVehicle(const Reader& r, const YAML::Node& root, Scenario& s) {
  if (const YAML::Node v = root["vehicle"]) {
    r.checkMap(v, "vehicle", fieldKeys<QuadrotorParams<double>>({"radius"}));
    readFields(r, v, "vehicle", s.vehicle);
    if (v["max_tilt"]) s.vehicle.max_tilt = r.number(v, "vehicle", "max_tilt", 0.0, rules::tilt);
    s.vehicle_radius = r.number(v, "vehicle", "radius", -1.0, ">= 0 (m)", nonnegative);
  }
}

/// plant: ground, the physical plant, downwash, attitude_coupling, thrust_limits.
void readPlant(const Reader& r, const YAML::Node& root, Scenario& s,
               std::vector<Warning>& warnings) {
  const YAML::Node plant = root["plant"];
  if (plant) {
    r.checkMap(plant, "plant",
               fieldKeys<PlantOptions<double>>(fieldKeys<GroundParams<double>>({"downwash"})));
    readGround(r, plant, s.ground);
    readPhysicalPlant(r, plant, s);
    if (plant["downwash"]) readDownwash(r, plant["downwash"], s);
    if (plant["attitude_coupling"])
      s.plant.attitude_coupling = r.choice(plant["attitude_coupling"], "plant.attitude_coupling",
                                           {"actual", "commanded"}) == "commanded"
                                      ? AttitudeCoupling::commanded
                                      : AttitudeCoupling::actual;
    // thrust_limits: a pair, by hand beside PlantOptions' table (its order ties the two numbers).
    if (const YAML::Node tl = plant["thrust_limits"]) {
      if (!tl.IsSequence() || tl.size() != 2)
        r.fail(tl, "plant.thrust_limits: expected [min, max] in N");
      s.plant.limit_thrust = true;
      s.plant.thrust_min = r.number(tl[0], "plant.thrust_limits[0]");
      s.plant.thrust_max = r.number(tl[1], "plant.thrust_limits[1]");
      if (!(s.plant.thrust_min < s.plant.thrust_max))
        r.fail(tl, "plant.thrust_limits: expected min < max, got [" +
                       formatDouble(s.plant.thrust_min) + ", " + formatDouble(s.plant.thrust_max) +
                       "]");
      const double weight = s.vehicle.mass * s.vehicle.gravity;
      if (s.plant.thrust_max < weight)
        r.warn(tl,
               "plant.thrust_limits: the maximum thrust " + formatDouble(s.plant.thrust_max) +
                   " N is below the vehicle's weight " + approx(weight) + " N: it cannot hover",
               warnings);
    }
  }
}

/// leader and formation (offsets, initial state, name, schedule).
void readLeaderAndFormation(const Reader& r, const YAML::Node& root, Scenario& s,
                            std::vector<Warning>& warnings) {
  s.leader = readLeader(r, r.required(root, "", "leader"), s.input_files);

  const YAML::Node f = r.required(root, "", "formation");
  r.checkMap(f, "formation",
             {"offsets", "initial_positions", "initial_yaws", "schedule", "name", "coupling",
              "on_loss", "close_ranks_cost"});
  const YAML::Node offsets = r.required(f, "formation", "offsets");
  s.offsets = r.vec3List(offsets, "formation.offsets");
  if (s.offsets.empty()) r.fail(offsets, "formation.offsets: expected at least one UAV");
  if (s.offsets.size() > 1000) r.fail(offsets, "formation.offsets: at most 1000 UAVs");
  const YAML::Node starts = r.required(f, "formation", "initial_positions");
  s.initial_positions = r.vec3List(starts, "formation.initial_positions");
  if (s.initial_positions.size() != s.offsets.size())
    r.fail(starts, "formation.initial_positions: " + std::to_string(s.initial_positions.size()) +
                       " positions for " + std::to_string(s.offsets.size()) +
                       " offsets; expected one per UAV");
  s.initial_yaws.assign(s.offsets.size(), 0.0);
  if (const YAML::Node yaws = f["initial_yaws"]) {
    if (!yaws.IsSequence())
      r.fail(yaws, "formation.initial_yaws: expected a list of numbers (rad)");
    if (yaws.size() != s.offsets.size())
      r.fail(yaws, "formation.initial_yaws: " + std::to_string(yaws.size()) + " yaws for " +
                       std::to_string(s.offsets.size()) + " offsets; expected one per UAV");
    for (std::size_t i = 0; i < yaws.size(); ++i)
      s.initial_yaws[i] = r.number(yaws[i], "formation.initial_yaws[" + std::to_string(i) + "]");
  }

  if (f["name"]) s.formation_name = readPhaseName(r, f["name"], "formation.name");
  for (const auto& p : s.initial_positions)
    if (s.ground.enabled && p.z() < 0)
      r.fail(starts, "formation.initial_positions: a start below the ground (z = " +
                         formatDouble(p.z()) + " m) with plant.ground: true; expected z >= 0");
  if (const YAML::Node sched = f["schedule"]) s.schedule = readSchedule(r, sched, s, warnings);
}

/// safety and scene, and the clearance checks of the start.
void readSafetyAndScene(const Reader& r, const YAML::Node& root, Scenario& s,
                        std::vector<Warning>& warnings) {
  if (const YAML::Node safety = root["safety"]) {
    r.checkMap(safety, "safety", {"min_separation", "min_clearance", "filter"});
    s.safety_min_separation = r.number(safety, "safety", "min_separation", 0.0, rules::positive);
    s.safety_min_clearance = r.number(safety, "safety", "min_clearance", 0.0, rules::positive);
  }

  if (const YAML::Node scene = root["scene"]) {
    r.checkMap(scene, "scene", {"boxes", "solid"});
    const YAML::Node boxes = r.required(scene, "scene", "boxes");
    if (!boxes.IsSequence()) r.fail(boxes, "scene.boxes: expected a list of {name, min, max}");
    if (boxes.size() > kMaxSceneBoxes)
      r.fail(boxes, "scene.boxes: at most " + std::to_string(kMaxSceneBoxes) + " boxes, got " +
                        std::to_string(boxes.size()));
    s.scene_solid = r.boolean(scene, "scene", "solid", false);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const std::string key = "scene.boxes[" + std::to_string(i) + "]";
      r.checkMap(boxes[i], key, {"name", "min", "max"});
      SceneBox b;
      b.name = boxes[i]["name"] ? readPhaseName(r, boxes[i]["name"], key + ".name")
                                : "box_" + std::to_string(i + 1);
      b.min = r.vec3(r.required(boxes[i], key, "min"), key + ".min");
      b.max = r.vec3(r.required(boxes[i], key, "max"), key + ".max");
      for (int k = 0; k < 3; ++k)
        if (!(b.min[k] < b.max[k]))
          r.fail(boxes[i]["max"], key + ": expected min < max on every axis");
      s.scene.push_back(b);
    }
  }
  readClearanceChecks(r, root, s);
  if (const YAML::Node safety = root["safety"]; safety && safety["filter"])
    readSafetyFilter(r, safety["filter"], s, warnings);
}

/// wind (with the warning where it lifts more than the weight) and sensors.
void readWindAndSensors(const Reader& r, const YAML::Node& root, Scenario& s,
                        std::vector<Warning>& warnings) {
  if (const YAML::Node wind = root["wind"]) {
    if (!wind.IsSequence()) r.fail(wind, "wind: expected a list of components");
    std::vector<Scenario::InputFile> files;
    for (std::size_t i = 0; i < wind.size(); ++i)
      s.wind.push_back(readWind(r, wind[i], "wind[" + std::to_string(i) + "]", s, files));
    s.input_files.insert(s.input_files.end(), files.begin(), files.end());
    // Warn where the upward wind exceeds the weight: no positive thrust can hold the vehicle.
    const Wind<double> total{s.wind};
    const double weight = s.vehicle.mass * s.vehicle.gravity;
    double worst = -1e300, when = 0;
    // At every step up to 1e5 steps; beyond, at 1e5 evenly spaced steps, so that loading stays
    // fast whatever the duration (walking every step of a 1e8-step scenario takes seconds).
    const long steps = s.steps(), stride = std::max(1L, (steps + 99999) / 100000);
    for (long k = 0; k <= steps; k += stride) {
      const double t = static_cast<double>(k) * s.dt;
      const double fz = total(t).z();
      if (fz > worst) {
        worst = fz;
        when = t;
      }
    }
    if (worst > weight)
      r.warn(wind,
             "wind: the vertical wind reaches " + approx(worst) + " N at t = " + approx(when) +
                 " s, above the vehicle's weight " + approx(weight) +
                 " N: holding position then needs negative thrust",
             warnings);
  }

  if (const YAML::Node wind = root["wind"])
    for (std::size_t i = 0; i < s.wind.size(); ++i)
      if (s.wind[i].kind == WindKind::velocity && !s.plant.drag.any())
        r.fail(wind[i],
               "wind[" + std::to_string(i) + "]: an air-velocity component (" +
                   (s.wind[i].type == WindType::dryden ? "type: dryden" : "kind: velocity") +
                   ") acts only through drag; set plant.drag");
  if (const YAML::Node sn = root["sensors"]) s.sensors = readSensors(r, sn, s.substep());
}

/// controllers: the listed names, each once (default: the paper's).
void readControllers(const Reader& r, const YAML::Node& root, Scenario& s) {
  s.controllers = knownControllers();
  if (const YAML::Node c = root["controllers"]) {
    if (!c.IsSequence() || c.size() == 0)
      r.fail(c, "controllers: expected a non-empty list of controller names");
    s.controllers.clear();
    for (std::size_t i = 0; i < c.size(); ++i) {
      const std::string key = "controllers[" + std::to_string(i) + "]";
      const std::string name_i = r.choice(c[i], key, allControllers());
      if (std::find(s.controllers.begin(), s.controllers.end(), name_i) != s.controllers.end())
        r.fail(c[i], key + ": '" + name_i + "' is listed twice");
      s.controllers.push_back(name_i);
    }
  }
}

/// gains: each controller's section, from its table.
void readGains(const Reader& r, const YAML::Node& root, Scenario& s) {
  if (const YAML::Node g = root["gains"]) {
    r.checkMap(g, "gains", {"position", "attitude", "rbf", "rbf_robust", "dob", "smc", "mpc"});
    if (g["position"]) s.position_gains = readPositionGains(r, g["position"], "gains.position");
    if (g["attitude"]) s.attitude_gains = readAttitudeGains(r, g["attitude"], "gains.attitude");
    if (g["rbf"]) s.rbf = readRbf(r, g["rbf"], "gains.rbf");
    if (g["rbf_robust"]) s.rbf_robust = readRbfRobust(r, g["rbf_robust"], "gains.rbf_robust");
    if (g["dob"]) s.dob = readDob(r, g["dob"], "gains.dob");
    if (g["smc"]) s.smc = readSmc(r, g["smc"], "gains.smc");
    if (g["mpc"]) s.mpc = readMpc(r, g["mpc"], "gains.mpc");
  }
}

Scenario parse(const YAML::Node& root, const std::string& file, std::vector<Warning>& warnings) {
  Reader r(file);
  if (!root || root.IsNull())
    throw InputError(file, 1, 1, "the file is empty; expected a scenario mapping");
  r.indexEmptyValues(root);
  r.checkMap(root, "",
             fieldKeys<Scenario>({"vehicle", "plant", "leader", "formation", "wind", "controllers",
                                  "gains", "safety", "sensors", "scene", "network", "faults"}));
  Scenario s;
  s.file = file;
  readTopLevel(r, root, s);
  readVehicle(r, root, s);
  readPlant(r, root, s, warnings);
  readLeaderAndFormation(r, root, s, warnings);
  readSafetyAndScene(r, root, s, warnings);
  readNetworkAndFaults(r, root, s, warnings);
  readWindAndSensors(r, root, s, warnings);
  readControllers(r, root, s);
  readGains(r, root, s);
  validateLoaded(r, root, s);
  return s;
}

}  // namespace

Scenario loadScenarioFromString(const std::string& text, const std::string& file,
                                std::vector<Warning>& warnings) {
  // Every document is checked, so that nothing after a '---' goes unread; the limits first.
  return loadScenarioFromNode(parseYamlDocument(text, file, "a scenario file"), file, warnings);
}

Scenario loadScenarioFromNode(const YAML::Node& root, const std::string& file,
                              std::vector<Warning>& warnings) {
  try {
    return parse(root, file, warnings);
  } catch (const YAML::Exception& e) {  // anything the schema did not foresee
    InputError error(file, e.mark.line >= 0 ? e.mark.line + 1 : 1,
                     e.mark.column >= 0 ? e.mark.column + 1 : 1, e.msg);
    error.placed = markPlaced(e.mark);
    throw error;
  }
}

Scenario loadScenario(const std::string& path, std::vector<Warning>& warnings) {
  const std::string text = readInputFile(
      path, "scenario file", [&](const std::string& m) { throw InputError(path, 1, 1, m); });
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    throw InputError(path, 1, 1, "the file is empty; expected a scenario mapping");
  return loadScenarioFromString(text, path, warnings);
}

std::vector<std::string> parseControllerList(const std::string& list, const std::string& option) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t comma = list.find(',', pos);
    const std::string item =
        list.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    const auto& known = allControllers();
    if (item.empty()) throw UsageError{option + ": empty controller name"};
    if (std::find(known.begin(), known.end(), item) == known.end())
      throw UsageError{option + ": unknown controller '" + item + "'" + didYouMean(item, known) +
                       "; expected one of: " + join(known)};
    if (std::find(out.begin(), out.end(), item) != out.end())
      throw UsageError{option + ": '" + item + "' is listed twice"};
    out.push_back(item);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

}  // namespace formation::sim
