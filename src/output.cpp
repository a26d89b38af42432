#include "output.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <thread>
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

// The rows of one run in each trace file (errors.csv, disturbance.csv, states.csv).
void errorsRows(std::string& o, const UavRun& r) {
  const std::string prefix = runPrefix(r);
  for (const auto& s : r.samples) {
    rowPrefix(o, prefix, s.t);
    appendV3(o, s.error);
    o += ',';
    appendNumber(o, s.error.norm());
    o += '\n';
  }
}

void disturbanceRows(std::string& o, const UavRun& r) {
  const std::string prefix = runPrefix(r);
  for (const auto& s : r.samples) {
    rowPrefix(o, prefix, s.t);
    appendV3(o, s.disturbance);
    appendV3(o, s.estimate);
    o += '\n';
  }
}

void statesRows(std::string& o, const UavRun& r) {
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

struct TraceFile {
  const char* name;
  const char* header;
  std::size_t columns;  // numbers per row, for the capacity guess (about 20 characters each)
  void (*rows)(std::string&, const UavRun&);
};

const TraceFile kTraceFiles[] = {
    {"errors.csv", "controller,uav,t,ex,ey,ez,norm\n", 5, errorsRows},
    {"disturbance.csv", "controller,uav,t,dx,dy,dz,dhat_x,dhat_y,dhat_z\n", 7, disturbanceRows},
    {"states.csv",
     "controller,uav,t,x,y,z,vx,vy,vz,phi,theta,psi,x_ref,y_ref,z_ref,psi_ref,ft,tau_phi,tau_theta,tau_psi\n", 18,
     statesRows},
};
constexpr std::size_t kTraceFileCount = sizeof kTraceFiles / sizeof kTraceFiles[0];

// The three trace files. Formatting the numbers (shortest round trip, std::to_chars) is most
// of the cost of writing a run's outputs, so each (file, run) block is formatted as its own
// task on up to `threads` threads, then the blocks are joined in order: the same bytes as
// formatting everything on one thread.
std::vector<std::string> traceCsvs(const std::vector<UavRun>& runs, unsigned threads) {
  const std::size_t n_runs = runs.size(), n_tasks = kTraceFileCount * n_runs;
  std::vector<std::string> blocks(n_tasks);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < n_tasks;) {
      const TraceFile& f = kTraceFiles[k / n_runs];
      const UavRun& r = runs[k % n_runs];
      blocks[k].reserve(r.samples.size() * (f.columns * 20 + 16));
      f.rows(blocks[k], r);
    }
  };
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, n_tasks));
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (unsigned k = 0; k + 1 < threads; ++k) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
  }
  std::vector<std::string> files(kTraceFileCount);
  for (std::size_t f = 0; f < kTraceFileCount; ++f) {
    std::size_t size = std::char_traits<char>::length(kTraceFiles[f].header);
    for (std::size_t r = 0; r < n_runs; ++r) size += blocks[f * n_runs + r].size();
    files[f].reserve(size);
    files[f] = kTraceFiles[f].header;
    for (std::size_t r = 0; r < n_runs; ++r) {
      files[f] += blocks[f * n_runs + r];
      std::string().swap(blocks[f * n_runs + r]);
    }
  }
  return files;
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
                  bool separation, unsigned threads) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output folder " + dir.string() + ": " + ec.message());
  std::vector<std::string> traces = traceCsvs(runs, threads);
  std::vector<std::pair<const char*, std::string>> files;
  for (std::size_t f = 0; f < kTraceFileCount; ++f) files.emplace_back(kTraceFiles[f].name, std::move(traces[f]));
  files.emplace_back("summary.csv", summaryCsv(runs));
  files.emplace_back("phases.csv", phasesCsv(s, runs));
  files.emplace_back("scenario.yaml", scenarioToYaml(s));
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
