// The echo: a loaded scenario written back as YAML (scenario.yaml in the output folder), every
// default filled in, so that it reloads to the same run.
#include "scenario.hpp"
#include "scenario_network.hpp"
#include "scenario_safety.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

#include <cstdio>
#include <sstream>
#include <string>

namespace formation::sim {

namespace {
std::string v3(const V3& v) {
  return "[" + formatDouble(v.x()) + ", " + formatDouble(v.y()) + ", " + formatDouble(v.z()) + "]";
}
/// A YAML double-quoted scalar: quotes and backslashes escaped, every control character as
/// an escape (\n, \t, \r, \xNN), so that any string reads back as itself.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7f) {
      static const char digits[] = "0123456789abcdef";
      out += "\\x";
      out += digits[c >> 4];
      out += digits[c & 15];
    } else {
      out += ch;
    }
  }
  return out + "\"";
}
/// A name (letters, digits, '_', '-') as a YAML scalar that reads back as that string: plain,
/// or quoted where YAML would read it as something else: null (null, Null, NULL), a boolean
/// (true, yes, on, y, ... in any of YAML 1.1's spellings), a number (1, 1e3, 0x1f, -5, .inf is
/// not a plain name but 1_000 is a YAML 1.1 int), or text starting with an indicator ('-').
std::string nameText(const std::string& name) {
  static const char* const special[] = {"null",  "Null",  "NULL", "true", "True", "TRUE", "false",
                                        "False", "FALSE", "yes",  "Yes",  "YES",  "no",   "No",
                                        "NO",    "on",    "On",   "ON",   "off",  "Off",  "OFF",
                                        "y",     "Y",     "n",    "N"};
  bool quote = name.empty() || name[0] == '-';
  for (const char* w : special) quote = quote || name == w;
  if (!quote) {  // anything that starts like a number: digits, '+', '.', or 0x / 0o forms
    const char c = name[0];
    quote = (c >= '0' && c <= '9') || c == '+' || c == '.';
  }
  return quote ? quoted(name) : name;
}
std::string yawText(const YawMode<double>& y) {
  return y.heading ? "heading" : formatDouble(y.fixed);
}
std::string kindName(WindKind k) {
  return k == WindKind::velocity       ? "velocity"
         : k == WindKind::acceleration ? "acceleration"
                                       : "force";
}
// `, kind: K` unless a force (the default), then `, uavs: [...]` when set: so that the echo of a
// scenario without them is unchanged.
std::string uavsText(const WindComponent<double>& w) {
  if (w.uavs.empty()) return "";
  std::string t = ", uavs: [";
  for (std::size_t i = 0; i < w.uavs.size(); ++i)
    t += (i ? ", " : "") + std::to_string(w.uavs[i] + 1);
  return t + "]";
}
std::string kindText(const WindComponent<double>& w) {
  return (w.kind == WindKind::force ? "" : ", kind: " + kindName(w.kind)) + uavsText(w);
}
// The plant section: PlantOptions' table, each physical-plant key only when set (so that the
// echo of a scenario without them is unchanged), then the ground when it is on.
std::string plantText(const Scenario& s) {
  const PlantOptions<double>& p = s.plant;
  std::string out = blockFields(p, "  ", [&](const std::string& key) -> std::string {
    if (key == "attitude_coupling")
      return p.attitude_coupling == AttitudeCoupling::commanded ? "commanded" : "actual";
    if (key == "thrust_limits")
      return p.limit_thrust
                 ? "[" + formatDouble(p.thrust_min) + ", " + formatDouble(p.thrust_max) + "]"
                 : "";
    if (key == "rotational") return p.rotational == RotationalModel::rigid_body ? "rigid_body" : "";
    if (!p.has_rotors) return "";  // rotors: a nested block
    const auto& r = p.rotors;
    const std::string block = blockFields(r, "    ", [&](const std::string& rotor_key) {
      return rotor_key == "configuration"
                 ? std::string(r.configuration == RotorConfiguration::x ? "x" : "plus")
                 : formatDouble(r.max_thrust);
    });
    return "\n" + block.substr(0, block.size() - 1);
  });
  if (s.ground.enabled) out += blockFields(s.ground, "  ");
  return out;
}
std::string num(double x) { return formatDouble(x); }

/// The top-level keys, vehicle and plant.
void echoTop(std::ostream& o, const Scenario& s) {
  o << "# The scenario as it was run by formation_sim, every default filled in.\n";
  o << blockFields(s, "", [&](const std::string& key) -> std::string {
    if (key == "name") return nameText(s.name);
    if (key == "description") return quoted(s.description);
    if (key == "attitude_substeps") return std::to_string(s.plant.attitude_substeps);
    return s.plant.integrator == Integrator::rk4 ? "rk4" : "euler";
  });
  o << "vehicle:\n"
    << blockFields(s.vehicle, "  ", [&](const std::string&) {
         return s.vehicle.hasTiltLimit() ? num(s.vehicle.max_tilt)
                                         : std::string();  // max_tilt: absent, none
       });
  if (!s.scene.empty() || s.has_safety_filter)
    o << "  radius: " << num(s.vehicleRadius())
      << "\n";  // what the clearance (and the filter) is of
  o << "plant:\n" << plantText(s);
  if (s.has_downwash) {
    o << "  downwash:\n" << blockFields(s.downwash, "    ");
  }
}

/// A list of [x, y, z] points as a nested block (blockFields): `\n    - [x, y, z]` each.
std::string pointsBlock(const std::vector<V3>& points) {
  std::string out;
  for (const auto& p : points) out += "\n    - " + v3(p);
  return out;
}

/// leader: every key of its type, from its table.
void echoLeader(std::ostream& o, const LeaderSpec& l) {
  o << "leader:\n";
  switch (l.type) {
    case LeaderType::spiral:
      o << "  type: spiral\n" << blockFields(l.spiral, "  ");
      break;
    case LeaderType::harmonic: {
      const auto& h = l.harmonic;
      o << "  type: harmonic\n"
        << blockFields(h, "  ", [&](const std::string& key) {
             if (key == "yaw") return yawText(h.yaw);
             const auto& terms = h.axis[key == "x" ? 0 : key == "y" ? 1 : 2];
             if (terms.empty()) return std::string("[]");
             std::string out;
             for (const auto& t : terms) out += "\n    - {" + flowFields(t) + "}";
             return out;
           });
      break;
    }
    case LeaderType::waypoints:
      o << "  type: waypoints\n"
        << blockFields(l, "  ", [&](const std::string& key) {
             return key == "points" ? pointsBlock(l.waypoints) : yawText(l.yaw);
           });
      break;
    case LeaderType::hover:
      o << "  type: hover\n" << blockFields(l.hover, "  ");
      break;
    case LeaderType::series:
      o << "  type: series\n  file: " << quoted(l.series_file) << "\n";
      if (!l.series_yaw) o << "  yaw: " << yawText(l.yaw) << "\n";
      break;
  }
}

/// formation (offsets, initial state, schedule), safety and scene.
void echoFormation(std::ostream& o, const Scenario& s) {
  o << "formation:\n  offsets:\n";
  for (const auto& d : s.offsets) o << "    - " << v3(d) << "\n";
  o << "  initial_positions:\n";
  for (const auto& p : s.initial_positions) o << "    - " << v3(p) << "\n";
  o << "  initial_yaws: [";
  for (std::size_t i = 0; i < s.initial_yaws.size(); ++i)
    o << (i ? ", " : "") << num(s.initial_yaws[i]);
  o << "]\n";
  if (!s.schedule.empty() || s.formation_name != "formation_0")
    o << "  name: " << nameText(s.formation_name) << "\n";
  if (!s.schedule.empty()) {
    o << "  schedule:\n";
    for (const auto& e : s.schedule) {
      o << "    - name: " << nameText(e.name) << "\n";
      if (e.at_waypoint >= 0)  // the resolved start beside it: a reload checks that they agree
        o << "      at_waypoint: " << e.at_waypoint << "\n      delay: " << num(e.delay) << "\n";
      o << "      start: " << num(e.change.start)
        << "\n      transition: " << num(e.change.transition) << "\n      offsets:\n";
      for (const auto& d : e.change.offsets) o << "        - " << v3(d) << "\n";
    }
  }
  echoCoupling(o, s);
  if (s.safety_min_separation > 0 || s.safety_min_clearance > 0 || s.has_safety_filter)
    o << "safety:\n";
  if (s.safety_min_separation > 0)
    o << "  min_separation: " << num(s.safety_min_separation) << "\n";
  if (s.safety_min_clearance > 0) o << "  min_clearance: " << num(s.safety_min_clearance) << "\n";
  echoSafetyFilter(o, s);
  if (!s.scene.empty() || s.scene_solid) {
    o << "scene:\n";
    if (s.scene_solid) o << "  solid: true\n";
    o << "  boxes:";
    if (s.scene.empty()) o << " []";
    o << "\n";
    for (const auto& b : s.scene)
      o << "    - {name: " << nameText(b.name) << ", min: " << v3(b.min) << ", max: " << v3(b.max)
        << "}\n";
  }
}

/// wind: one flow mapping per component.
void echoWind(std::ostream& o, const Scenario& s) {
  o << "wind:";
  if (s.wind.empty()) o << " []";
  o << "\n";
  for (const auto& w : s.wind) {
    switch (w.type) {
      case WindType::constant:
        o << "  - {type: constant, amplitude: " << v3(w.amplitude) << kindText(w) << "}\n";
        break;
      case WindType::step:
        o << "  - {type: step, start: " << num(w.start) << ", amplitude: " << v3(w.amplitude)
          << kindText(w) << "}\n";
        break;
      case WindType::rectangle:
        o << "  - {type: rectangle, start: " << num(w.start) << ", duration: " << num(w.duration)
          << ", amplitude: " << v3(w.amplitude) << kindText(w) << "}\n";
        break;
      case WindType::one_minus_cosine:
        o << "  - {type: one_minus_cosine, start: " << num(w.start)
          << ", duration: " << num(w.duration) << ", amplitude: " << v3(w.amplitude)
          << ", wavelength: " << (w.wavelength == GustWavelength::full ? "full" : "half")
          << kindText(w) << "}\n";
        break;
      case WindType::dryden:
        o << "  - {type: dryden, " << flowFields(w.dryden) << uavsText(w) << "}\n";
        break;
      case WindType::series: {
        // Every key, the file absolute (the echo reloads the same samples from any folder).
        o << "  - {type: series, file: " << quoted(w.series ? w.series->source : std::string())
          << ", kind: " << kindName(w.kind) << ", scale: " << num(w.scale)
          << ", time_offset: " << num(w.time_offset) << ", interpolation: "
          << (w.interpolation == SeriesInterpolation::hold ? "hold" : "linear") << ", outside: "
          << (w.outside == SeriesOutside::zero     ? "zero"
              : w.outside == SeriesOutside::repeat ? "repeat"
                                                   : "hold")
          << ", uavs: [";
        for (std::size_t i = 0, n = w.uavs.empty() ? s.uavCount() : w.uavs.size(); i < n; ++i)
          o << (i ? ", " : "") << (w.uavs.empty() ? i + 1 : w.uavs[i] + 1);
        o << "]}\n";
        break;
      }
      case WindType::sine:
        o << "  - {type: sine, amplitude: " << v3(w.amplitude)
          << ", angular_frequency: " << num(w.angular_frequency) << ", phase: " << num(w.phase)
          << kindText(w) << "}\n";
        break;
    }
  }
}

/// sensors, controllers and gains.
void echoGains(std::ostream& o, const Scenario& s) {
  if (s.sensors.enabled()) {
    const auto& n = s.sensors;
    o << "sensors:\n" << blockFields(n, "  ");
  }
  o << "controllers: [" << join(s.controllers) << "]\n";
  const auto& p = s.position_gains;
  const auto& a = s.attitude_gains;
  const auto& r = s.rbf;
  o << "gains:\n";
  o << "  position: {" << flowFields(p) << "}\n";
  o << "  attitude: {" << flowFields(a, [&](const std::string& key) -> std::string {
    if (key == "design") return a.design == AttitudeDesign::robust ? "robust" : "paper";
    return a.bandwidth > 0 ? num(a.bandwidth) : std::string();  // bandwidth: left out when derived
  }) << "}\n";
  o << "  rbf:\n"
    << blockFields(r, "    ", [&](const std::string& key) -> std::string {
         if (key == "initial_weights")
           return r.initial_weights == RbfInitialWeights::zero ? "zero" : "uniform";
         return r.update == RbfUpdate::per_stage
                    ? "per_stage"
                    : "";  // update: per_step, the default, is left out
       });
  const auto autoText = [&](double x) { return x > 0 ? num(x) : std::string("auto"); };
  const auto boundText = [&](const V3& b) {
    return b.minCoeff() > 0 ? v3(b) : std::string("auto");
  };
  const auto& rr = s.rbf_robust;
  o << "  rbf_robust:\n"
    << blockFields(rr, "    ", [&](const std::string& key) -> std::string {
         if (key == "bandwidth") return autoText(rr.bandwidth);
         if (key == "leakage") return rr.leakage >= 0 ? num(rr.leakage) : std::string("auto");
         if (key == "boundary_layer") return autoText(rr.boundary_layer);
         if (key == "bound") return boundText(rr.bound);
         if (key == "initial_weights")
           return rr.initial_weights == RbfInitialWeights::zero ? "zero" : "uniform";
         return rr.learning == RbfLearning::tracking
                    ? "tracking"
                    : (rr.learning == RbfLearning::composite ? "composite" : "prediction");
       });
  const auto& d = s.dob;
  o << "  dob: {" << flowFields(d, [&](const std::string& key) {
    if (key == "bound") return boundText(d.bound);
    return autoText(key == "bandwidth" ? d.bandwidth : d.boundary_layer);
  }) << "}\n";
  o << "  smc: {" << flowFields(s.smc) << "}\n";
  const auto& m = s.mpc;
  o << "  mpc:\n"
    << blockFields(m, "    ",
                   [&](const std::string& key) { return v3(key == "u_min" ? m.u_min : m.u_max); });
}

}  // namespace

std::string scenarioToYaml(const Scenario& s) {
  std::ostringstream o;
  echoTop(o, s);
  echoLeader(o, s.leader);
  echoFormation(o, s);
  echoNetworkAndFaults(o, s);
  echoWind(o, s);
  echoGains(o, s);
  return o.str();
}

}  // namespace formation::sim
