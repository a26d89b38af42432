#include "flight_view.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "npy.hpp"
#include "text.hpp"

// The files of share/formation/viewer/ and three.js, embedded at build time (src/CMakeLists.txt).
namespace formation::sim::viewer_assets {
extern const char kTemplate[];
extern const std::size_t kTemplateSize;
extern const char kLicense[];
extern const std::size_t kLicenseSize;
extern const char kThree[];
extern const std::size_t kThreeSize;
}  // namespace formation::sim::viewer_assets

namespace formation::sim {
namespace fs = std::filesystem;
namespace {

// The fields read from states (x, y, z, phi, theta, psi, x_ref, y_ref, z_ref) and errors (norm).
const std::vector<std::string> kStateFields = {"x",   "y",     "z",     "phi",  "theta",
                                               "psi", "x_ref", "y_ref", "z_ref"};

struct Traces {
  std::vector<std::string> controller;  // per row
  std::vector<int> uav;
  std::vector<double> t;
  std::vector<std::vector<double>> fields;  // [field][row]
};

double parseDouble(const std::string& text, const fs::path& file, std::size_t line) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size())
    throw std::runtime_error(file.string() + ":" + std::to_string(line) + ": not a number: '" +
                             shortened(text, 40) + "'");
  return v;
}

Traces readCsv(const fs::path& p, const std::vector<std::string>& fields) {
  const std::string text = readFileText(p);
  Traces tr;
  tr.fields.resize(fields.size());
  std::vector<int> index;  // column of controller, uav, t, fields...
  std::size_t pos = 0, line = 0;
  std::vector<std::string> cells;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++line;
    cells.clear();
    for (std::size_t a = pos;;) {
      const std::size_t b = std::min(text.find(',', a), eol);
      cells.emplace_back(text, a, b - a);
      if (b >= eol) break;
      a = b + 1;
    }
    pos = eol + 1;
    if (line == 1) {
      std::vector<std::string> want = {"controller", "uav", "t"};
      want.insert(want.end(), fields.begin(), fields.end());
      for (const auto& w : want) {
        const auto it = std::find(cells.begin(), cells.end(), w);
        if (it == cells.end()) throw std::runtime_error(p.string() + ":1: no column " + w);
        index.push_back(static_cast<int>(it - cells.begin()));
      }
      continue;
    }
    if (cells.size() == 1 && cells[0].empty()) continue;
    for (int i : index)
      if (static_cast<std::size_t>(i) >= cells.size())
        throw std::runtime_error(p.string() + ":" + std::to_string(line) + ": too few columns");
    tr.controller.push_back(cells[static_cast<std::size_t>(index[0])]);
    tr.uav.push_back(
        static_cast<int>(parseDouble(cells[static_cast<std::size_t>(index[1])], p, line)));
    tr.t.push_back(parseDouble(cells[static_cast<std::size_t>(index[2])], p, line));
    for (std::size_t f = 0; f < fields.size(); ++f)
      tr.fields[f].push_back(parseDouble(cells[static_cast<std::size_t>(index[3 + f])], p, line));
  }
  return tr;
}

Traces readNpy(const fs::path& p, const std::vector<std::string>& fields) {
  const std::string bytes = readFileText(p);
  const npy::Header h = npy::parseHeader(bytes);
  const std::size_t rec = npy::recordSize(h.fields);
  if (bytes.size() < h.data_offset + rec * h.rows)
    throw std::runtime_error(p.string() + ": shorter than its header says");
  struct Col {
    std::size_t offset = 0, size = 0;
    std::string type;
  };
  std::map<std::string, Col> cols;
  std::size_t off = 0;
  for (const auto& f : h.fields) {
    cols[f.name] = Col{off, npy::typeSize(f.type), f.type};
    off += npy::typeSize(f.type);
  }
  auto col = [&](const std::string& name, const char* type) {
    const auto it = cols.find(name);
    if (it == cols.end() || (type && it->second.type != type))
      throw std::runtime_error(p.string() + ": no field " + name);
    return it->second;
  };
  const Col c = col("controller", nullptr), u = col("uav", "<i4"), t = col("t", "<f8");
  std::vector<Col> fc;
  for (const auto& f : fields) fc.push_back(col(f, "<f8"));
  Traces tr;
  tr.fields.resize(fields.size());
  const char* base = bytes.data() + h.data_offset;
  auto f8 = [](const char* q) {
    double v;
    std::memcpy(&v, q, 8);
    return v;
  };
  for (unsigned long long r = 0; r < h.rows; ++r) {
    const char* row = base + r * rec;
    std::string name(row + c.offset, c.size);
    name.erase(std::find(name.begin(), name.end(), '\0'), name.end());
    tr.controller.push_back(name);
    std::int32_t uav;
    std::memcpy(&uav, row + u.offset, 4);
    tr.uav.push_back(uav);
    tr.t.push_back(f8(row + t.offset));
    for (std::size_t f = 0; f < fields.size(); ++f) tr.fields[f].push_back(f8(row + fc[f].offset));
  }
  return tr;
}

Traces readTraces(const fs::path& folder, const std::string& name,
                  const std::vector<std::string>& fields) {
  if (fs::is_regular_file(folder / (name + ".npy")))
    return readNpy(folder / (name + ".npy"), fields);
  if (fs::is_regular_file(folder / (name + ".csv")))
    return readCsv(folder / (name + ".csv"), fields);
  throw std::runtime_error(folder.string() + ": no " + name + ".csv or " + name + ".npy");
}

void appendJsonString(std::string& out, const std::string& s) {
  out += '"';
  for (const unsigned char ch : s) {
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '/':
        out += "/";
        break;
      default:
        if (ch < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", ch);
          out += buf;
        } else {
          out += static_cast<char>(ch);
        }
    }
  }
  out += '"';
}

void appendJsonNumber(std::string& out, double x) {
  if (!std::isfinite(x)) throw std::runtime_error("a non-finite number in the viewer's data");
  appendNumber(out, x);
}

void appendBase64(std::string& out, const std::vector<unsigned char>& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out += '"';
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += digits[(v >> 6) & 63];
    out += digits[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = bytes[i] << 16;
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8);
    out += digits[(v >> 18) & 63];
    out += digits[(v >> 12) & 63];
    out += digits[(v >> 6) & 63];
    out += '=';
  }
  out += '"';
}

/// The values in units of `scale` as little-endian integers of `bytes_per` bytes, rounded half
/// to even, non-finite values 0, clipped to the type's range (flight_view.py's _ints).
void appendInts(std::string& out, const std::vector<double>& values, double scale, int bytes_per) {
  const double lo = bytes_per == 2 ? -32768.0 : -2147483648.0,
               hi = bytes_per == 2 ? 32767.0 : 2147483647.0;
  std::vector<unsigned char> bytes;
  bytes.reserve(values.size() * static_cast<std::size_t>(bytes_per));
  for (const double x : values) {
    double q = std::isfinite(x) ? std::nearbyint(x / scale) : 0.0;
    q = std::min(std::max(q, lo), hi);
    const auto v = static_cast<std::uint32_t>(static_cast<std::int32_t>(q));
    for (int b = 0; b < bytes_per; ++b)
      bytes.push_back(static_cast<unsigned char>((v >> (8 * b)) & 0xff));
  }
  appendBase64(out, bytes);
}

double number(const YAML::Node& n, double fallback) {
  if (!n || !n.IsScalar()) return fallback;
  return n.as<double>();
}

std::string smallFile(const fs::path& p) {
  return fs::is_regular_file(p) ? readFileText(p) : std::string();
}

/// The "runs" object of the page's data: per controller its sample count and the states,
/// references and errors on the output grid (a UAV whose run stopped early holds its last
/// sample), as scaled integers. Widens [lo, hi] to every position; `max_n`: the most samples.
std::string runsJson(const Traces& st, const Traces& er,
                     const std::vector<std::string>& controllers, int nu, double dt,
                     std::array<double, 3>& lo, std::array<double, 3>& hi, int& max_n) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string runs = "{";
  max_n = 0;
  for (std::size_t ci = 0; ci < controllers.size(); ++ci) {
    const std::string& c = controllers[ci];
    long n = 0;
    for (std::size_t r = 0; r < st.t.size(); ++r)
      if (st.controller[r] == c) n = std::max(n, std::lround(st.t[r] / dt) + 1);
    max_n = std::max(max_n, static_cast<int>(n));
    const std::size_t N = static_cast<std::size_t>(n), U = static_cast<std::size_t>(nu);
    std::vector<std::vector<double>> block(kStateFields.size(), std::vector<double>(N * U, nan));
    for (std::size_t r = 0; r < st.t.size(); ++r) {
      if (st.controller[r] != c || st.uav[r] < 1) continue;
      const std::size_t k = static_cast<std::size_t>(std::lround(st.t[r] / dt)),
                        u = static_cast<std::size_t>(st.uav[r] - 1);
      for (std::size_t f = 0; f < kStateFields.size(); ++f) block[f][k * U + u] = st.fields[f][r];
    }
    std::vector<double> err(N * U, nan);
    for (std::size_t r = 0; r < er.t.size(); ++r) {
      if (er.controller[r] != c || er.uav[r] < 1 || er.uav[r] > nu) continue;
      const long k = std::lround(er.t[r] / dt);
      if (k >= 0 && k < n)
        err[static_cast<std::size_t>(k) * U + static_cast<std::size_t>(er.uav[r] - 1)] =
            er.fields[0][r];
    }
    // a UAV whose run stopped early (diverged) holds its last sample
    auto hold = [&](std::vector<double>& a) {
      for (std::size_t u = 0; u < U; ++u) {
        double last = nan;
        for (std::size_t k = 0; k < N; ++k) {
          double& v = a[k * U + u];
          if (std::isfinite(v))
            last = v;
          else
            v = last;
        }
      }
    };
    for (auto& b : block) hold(b);
    hold(err);
    auto interleave = [&](std::size_t f0) {
      std::vector<double> v(N * U * 3);
      for (std::size_t i = 0; i < N * U; ++i)
        for (std::size_t j = 0; j < 3; ++j) v[i * 3 + j] = block[f0 + j][i];
      return v;
    };
    const std::vector<double> pos = interleave(0), att = interleave(3), ref = interleave(6);
    for (std::size_t i = 0; i < N * U; ++i)
      if (std::isfinite(pos[i * 3]) && std::isfinite(pos[i * 3 + 1]) &&
          std::isfinite(pos[i * 3 + 2]))
        for (std::size_t j = 0; j < 3; ++j) {
          lo[j] = std::min(lo[j], pos[i * 3 + j]);
          hi[j] = std::max(hi[j], pos[i * 3 + j]);
        }
    if (ci) runs += ",";
    appendJsonString(runs, c);
    runs += ":{\"n\":" + std::to_string(n) + ",\"pos\":";
    appendInts(runs, pos, 1e-6, 4);
    runs += ",\"att\":";
    appendInts(runs, att, 1e-3, 2);
    runs += ",\"ref\":";
    appendInts(runs, ref, 1e-3, 4);
    runs += ",\"err\":";
    appendInts(runs, err, 1e-3, 4);
    runs += "}";
  }
  runs += "}";
  return runs;
}

/// The "boxes" array of the page's data: the scene's boxes (name, min, max); widens [lo, hi] to them.
std::string boxesJson(const YAML::Node& sc, std::array<double, 3>& lo, std::array<double, 3>& hi) {
  std::string boxes = "[";
  const YAML::Node scene = sc["scene"];
  if (scene && scene.IsMap() && scene["boxes"] && scene["boxes"].IsSequence()) {
    bool first = true;
    for (const auto& b : scene["boxes"]) {
      if (!first) boxes += ",";
      first = false;
      boxes += "{\"name\":";
      appendJsonString(boxes, b["name"] ? b["name"].as<std::string>() : std::string());
      for (const char* key : {"min", "max"}) {
        boxes += std::string(",\"") + key + "\":[";
        for (std::size_t j = 0; j < 3; ++j) {
          const double v = b[key][j].as<double>();
          if (j) boxes += ",";
          appendJsonNumber(boxes, v);
          lo[j] = std::min(lo[j], v);
          hi[j] = std::max(hi[j], v);
        }
        boxes += "]";
      }
      boxes += "}";
    }
  }
  boxes += "]";
  return boxes;
}

/// The sum of the scenario's constant wind velocities, added into `wind`; whether it has any.
bool constantWindVelocity(const YAML::Node& sc, std::array<double, 3>& wind) {
  bool have_wind = false;
  YAML::Node winds = sc["wind"];
  if (winds && winds.IsMap()) {
    YAML::Node seq(YAML::NodeType::Sequence);
    seq.push_back(winds);
    winds = seq;
  }
  if (winds && winds.IsSequence())
    for (const auto& w : winds) {
      if (!w.IsMap() || !w["type"] || w["type"].as<std::string>() != "constant") continue;
      if (w["kind"] && w["kind"].as<std::string>() != "velocity") continue;
      const YAML::Node a = w["amplitude"];
      if (!a || !a.IsSequence() || a.size() != 3) continue;
      for (std::size_t j = 0; j < 3; ++j) wind[j] += a[j].as<double>();
      have_wind = true;
    }
  return have_wind;
}

/// `out` made safe inside <script>: no "</" (JSON allows "\\/").
std::string scriptSafe(const std::string& out) {
  std::string safe;
  safe.reserve(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i] == '<' && i + 1 < out.size() && out[i + 1] == '/')
      safe += "<\\";
    else
      safe += out[i];
  }
  return safe;
}

}  // namespace

bool flightViewAvailable() { return viewer_assets::kThreeSize > 0; }

std::string flightViewData(const fs::path& folder) {
  const fs::path scenario_path = folder / "scenario.yaml";
  if (!fs::is_regular_file(scenario_path))
    throw std::runtime_error(folder.string() + ": no scenario.yaml");
  const YAML::Node sc = YAML::LoadFile(scenario_path.string());
  const Traces st = readTraces(folder, "states", kStateFields);
  const Traces er = readTraces(folder, "errors", {"norm"});
  std::vector<std::string> controllers;
  for (const auto& c : st.controller)
    if (std::find(controllers.begin(), controllers.end(), c) == controllers.end())
      controllers.push_back(c);
  if (controllers.empty())
    throw std::runtime_error(folder.string() + ": the traces have no samples");
  int nu = 0;
  for (int u : st.uav) nu = std::max(nu, u);
  const double dt = number(sc["output_dt"], 0.0);
  if (!(dt > 0)) throw std::runtime_error(scenario_path.string() + ": no output_dt");
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());

  int max_n = 0;
  const std::string runs = runsJson(st, er, controllers, nu, dt, lo, hi, max_n);

  const std::string boxes = boxesJson(sc, lo, hi);
  if (!(std::isfinite(lo[0]) && std::isfinite(lo[1]) && std::isfinite(lo[2]))) {
    lo = {0, 0, 0};
    hi = {1, 1, 1};
  }

  std::array<double, 3> wind{0, 0, 0};  // the sum of the constant wind velocities
  const bool have_wind = constantWindVelocity(sc, wind);
  const YAML::Node plant = sc["plant"], safety = sc["safety"];
  bool downwash = false;
  if (plant && plant.IsMap() && plant["downwash"]) {
    const YAML::Node d = plant["downwash"];
    downwash = !d.IsNull() && !(d.IsScalar() && d.as<std::string>() == "false");
  }
  auto safetyValue = [&](const char* key) {
    return safety && safety.IsMap() ? number(safety[key], 0.0) : 0.0;
  };

  std::string out = "{\"format\":1,\"name\":";
  appendJsonString(
      out, sc["name"] ? sc["name"].as<std::string>() : fs::absolute(folder).filename().string());
  out += ",\"description\":";
  appendJsonString(out, sc["description"] ? sc["description"].as<std::string>() : std::string());
  out += ",\"duration\":";
  appendJsonNumber(out, number(sc["duration"], (max_n - 1) * dt));
  out += ",\"output_dt\":";
  appendJsonNumber(out, dt);
  out += ",\"controllers\":[";
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    if (i) out += ",";
    appendJsonString(out, controllers[i]);
  }
  out += "],\"uavs\":" + std::to_string(nu);
  out += ",\"scale\":{\"pos\":1e-06,\"ref\":0.001,\"err\":0.001,\"att\":0.001},\"bounds\":[";
  for (const auto* b : {&lo, &hi}) {
    out += b == &lo ? "[" : ",[";
    for (std::size_t j = 0; j < 3; ++j) {
      if (j) out += ",";
      appendJsonNumber(out, (*b)[j]);
    }
    out += "]";
  }
  out += "],\"boxes\":" + boxes + ",\"wind\":";
  if (have_wind) {
    out += "[";
    for (std::size_t j = 0; j < 3; ++j) {
      if (j) out += ",";
      appendJsonNumber(out, wind[j]);
    }
    out += "]";
  } else {
    out += "null";
  }
  out += std::string(",\"downwash\":") + (downwash ? "true" : "false") + ",\"min_separation\":";
  appendJsonNumber(out, safetyValue("min_separation"));
  out += ",\"min_clearance\":";
  appendJsonNumber(out, safetyValue("min_clearance"));
  out += ",\"files\":{";
  bool first = true;
  for (const char* name : {"summary.csv", "clearance.csv", "downwash.csv"}) {
    if (!first) out += ",";
    first = false;
    appendJsonString(out, name);
    out += ":";
    if (fs::is_regular_file(folder / name))
      appendJsonString(out, smallFile(folder / name));
    else
      out += "null";
  }
  out += "},\"runs\":" + runs + "}";
  return scriptSafe(out);
}

std::string flightViewHtml(const fs::path& folder) {
  if (!flightViewAvailable())
    throw std::runtime_error(
        "--view: this formation_sim was built without three.js (Debian's libjs-three was not found "
        "at build time); install it and rebuild, or use scripts/flight_view.py");
  const std::string page(viewer_assets::kTemplate, viewer_assets::kTemplateSize);
  const std::string three(viewer_assets::kThree, viewer_assets::kThreeSize);
  std::string license(viewer_assets::kLicense, viewer_assets::kLicenseSize);
  std::string revision = "?";
  if (const auto at = three.find("REVISION=\""); at != std::string::npos) {
    const auto end = three.find('"', at + 10);
    if (end != std::string::npos) revision = three.substr(at + 10, end - at - 10);
  }
  if (const auto at = license.find("@THREE_REVISION@"); at != std::string::npos)
    license.replace(at, 16, revision);
  const auto a = page.find("/*@THREE_JS@*/"), b = page.find("/*@DATA@*/");
  if (a == std::string::npos || b == std::string::npos || b < a)
    throw std::runtime_error("the viewer's template has no placeholders");
  return page.substr(0, a) + license + three + page.substr(a + 14, b - a - 14) +
         flightViewData(folder) + page.substr(b + 10);
}

}  // namespace formation::sim
