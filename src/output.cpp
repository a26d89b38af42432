#include "output.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include "scenario.hpp"
#include "separation.hpp"

namespace formation::sim {

void appendNumber(std::string& out, double x, bool nan_empty) {
  if (std::isnan(x)) {
    if (!nan_empty) out += "nan";
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

namespace {

void appendV3(std::string& out, const V3& v) {
  for (int k = 0; k < 3; ++k) {
    out += ',';
    appendNumber(out, v[k]);
  }
}

// "controller,uav," of a run, built once per run.
std::string runPrefix(const UavRun& r) { return r.controller + "," + std::to_string(r.uav) + ","; }

void rowPrefix(std::string& out, const std::string& prefix, double t) {
  out += prefix;
  appendNumber(out, t);
}

// A capacity guess for a CSV of `columns` numbers per sample (about 20 characters each).
std::size_t csvCapacity(const std::vector<UavRun>& runs, std::size_t columns) {
  std::size_t rows = 0;
  for (const auto& r : runs) rows += r.samples.size();
  return rows * (columns * 20 + 16) + 256;
}

std::string errorsCsv(const std::vector<UavRun>& runs) {
  std::string o = "controller,uav,t,ex,ey,ez,norm\n";
  o.reserve(csvCapacity(runs, 5));
  for (const auto& r : runs) {
    const std::string prefix = runPrefix(r);
    for (const auto& s : r.samples) {
      rowPrefix(o, prefix, s.t);
      appendV3(o, s.error);
      o += ',';
      appendNumber(o, s.error.norm());
      o += '\n';
    }
  }
  return o;
}

std::string disturbanceCsv(const std::vector<UavRun>& runs) {
  std::string o = "controller,uav,t,dx,dy,dz,dhat_x,dhat_y,dhat_z\n";
  o.reserve(csvCapacity(runs, 7));
  for (const auto& r : runs) {
    const std::string prefix = runPrefix(r);
    for (const auto& s : r.samples) {
      rowPrefix(o, prefix, s.t);
      appendV3(o, s.disturbance);
      appendV3(o, s.estimate);
      o += '\n';
    }
  }
  return o;
}

std::string statesCsv(const std::vector<UavRun>& runs) {
  std::string o =
      "controller,uav,t,x,y,z,vx,vy,vz,phi,theta,psi,x_ref,y_ref,z_ref,psi_ref,ft,tau_phi,tau_theta,tau_psi\n";
  o.reserve(csvCapacity(runs, 18));
  for (const auto& r : runs) {
    const std::string prefix = runPrefix(r);
    for (const auto& s : r.samples) {
      rowPrefix(o, prefix, s.t);
      appendV3(o, s.state.position);
      appendV3(o, s.state.velocity);
      appendV3(o, s.state.euler);
      appendV3(o, s.reference);
      o += ',';
      appendNumber(o, s.yaw_reference);
      o += ',';
      appendNumber(o, s.thrust);
      appendV3(o, s.torque);
      o += '\n';
    }
  }
  return o;
}

}  // namespace

std::string summaryCsv(const std::vector<UavRun>& runs) {
  std::string o = "controller,uav,rmse,rmse_settled,max_settled,dhat_rmse_settled,diverged_at,min_separation\n";
  for (const auto& r : runs) {
    o += r.controller + "," + std::to_string(r.uav) + ",";
    appendNumber(o, r.metrics.rmse, true);
    o += ',';
    appendNumber(o, r.metrics.rmse_settled, true);
    o += ',';
    appendNumber(o, r.metrics.max_settled, true);
    o += ',';
    appendNumber(o, r.metrics.dhat_rmse_settled, true);
    o += ',';
    appendNumber(o, r.metrics.diverged_at, true);
    o += ',';
    appendNumber(o, r.metrics.min_separation, true);
    o += '\n';
  }
  return o;
}

std::vector<std::pair<std::string, std::string>> traceCsvs(const std::vector<UavRun>& runs) {
  return {{"errors.csv", errorsCsv(runs)}, {"disturbance.csv", disturbanceCsv(runs)}, {"states.csv", statesCsv(runs)}};
}

std::string phasesCsv(const Scenario& s, const std::vector<UavRun>& runs) {
  const std::vector<PhaseSpec> phases = s.phases();
  std::string o = "controller,uav,phase,kind,start,end,samples,rmse,mean,max\n";
  for (const auto& r : runs) {
    const std::string prefix = runPrefix(r);
    for (std::size_t k = 0; k < phases.size(); ++k) {
      const PhaseMetrics pm = k < r.metrics.phases.size() ? r.metrics.phases[k] : PhaseMetrics{};
      o += prefix + phases[k].name + "," + phases[k].kind + ",";
      appendNumber(o, phases[k].start);
      o += ',';
      appendNumber(o, phases[k].end);
      o += "," + std::to_string(pm.samples) + ",";
      appendNumber(o, pm.rmse(), true);
      o += ',';
      appendNumber(o, pm.mean(), true);
      o += ',';
      appendNumber(o, pm.max(), true);
      o += '\n';
    }
  }
  return o;
}

namespace {
std::filesystem::path temporaryName(const std::filesystem::path& path) {
  return path.parent_path() / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
}

void writeFile(const std::filesystem::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) throw std::runtime_error("error while writing " + path.string());
}
}  // namespace

void writeFileAtomically(const std::filesystem::path& path, const std::string& content) {
  const auto tmp = temporaryName(path);
  try {
    writeFile(tmp, content);
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

void writeOutputs(const std::filesystem::path& dir, const Scenario& s, const std::vector<UavRun>& runs,
                  bool separation) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output folder " + dir.string() + ": " + ec.message());
  std::vector<std::pair<const char*, std::string>> files = {
      {"errors.csv", errorsCsv(runs)},       {"disturbance.csv", disturbanceCsv(runs)},
      {"states.csv", statesCsv(runs)},       {"summary.csv", summaryCsv(runs)},
      {"phases.csv", phasesCsv(s, runs)},    {"scenario.yaml", scenarioToYaml(s)},
  };
  if (separation) files.emplace_back("separation.csv", separationCsv(s, runs));
  std::vector<std::filesystem::path> written;
  try {
    for (const auto& [name, content] : files) {
      written.push_back(temporaryName(dir / name));
      writeFile(written.back(), content);
    }
    for (const auto& [name, content] : files) std::filesystem::rename(temporaryName(dir / name), dir / name);
  } catch (...) {
    for (const auto& p : written) std::filesystem::remove(p, ec);
    throw;
  }
}

void printSummary(std::ostream& out, const Scenario& s, const std::vector<UavRun>& runs) {
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %4s %12s %14s %13s %19s %12s %17s\n", "controller", "uav", "rmse[m]",
                "rmse_settled[m]", "max_settled[m]", "dhat_rmse_settled[N]", "diverged_at[s]", "min_separation[m]");
  out << "scenario " << s.name << ": " << s.controllers.size() << " controller(s) x " << s.uavCount()
      << " UAV(s), " << s.duration << " s, settled from t = " << s.settle_time << " s\n"
      << line;
  auto fmt = [](double x) {
    char b[32];
    if (std::isnan(x)) return std::string("-");
    std::snprintf(b, sizeof b, "%.6g", x);
    return std::string(b);
  };
  for (const auto& r : runs) {
    std::snprintf(line, sizeof line, "%-10s %4d %12s %14s %13s %19s %12s %17s\n", r.controller.c_str(), r.uav,
                  fmt(r.metrics.rmse).c_str(), fmt(r.metrics.rmse_settled).c_str(), fmt(r.metrics.max_settled).c_str(),
                  fmt(r.metrics.dhat_rmse_settled).c_str(), fmt(r.metrics.diverged_at).c_str(),
                  fmt(r.metrics.min_separation).c_str());
    out << line;
  }
}

}  // namespace formation::sim
