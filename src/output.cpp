#include "output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <memory>
#include <stdexcept>

#include "npy.hpp"
#include "scenario.hpp"
#include "clearance.hpp"
#include "separation.hpp"
#include "text.hpp"

namespace formation::sim {

namespace {

void appendV3(std::string& out, const V3& v) {
  for (int k = 0; k < 3; ++k) {
    out += ',';
    appendNumber(out, v[k]);
  }
}

// "controller,uav," of a run, built once per run.
std::string runPrefix(const UavRun& r) { return r.controller + "," + std::to_string(r.uav) + ","; }

/// Appends `values` comma-separated (appendNumber, `nan_empty`), then the row's end.
void appendRow(std::string& out, std::initializer_list<double> values, bool nan_empty = false) {
  const char* separator = "";
  for (const double v : values) {
    out += separator;
    appendNumber(out, v, nan_empty);
    separator = ",";
  }
  out += '\n';
}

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

const char* const kErrorsHeader = "controller,uav,t,ex,ey,ez,norm\n";
const char* const kDisturbanceHeader = "controller,uav,t,dx,dy,dz,dhat_x,dhat_y,dhat_z\n";
const char* const kStatesHeader =
    "controller,uav,t,x,y,z,vx,vy,vz,phi,theta,psi,x_ref,y_ref,z_ref,psi_ref,ft,tau_phi,tau_theta,"
    "tau_psi\n";

// One row of each trace file: the in-memory writer and the streaming one share these, so that
// both give the same bytes.
void errorsRow(std::string& o, const std::string& prefix, const Sample& s) {
  rowPrefix(o, prefix, s.t);
  appendV3(o, s.error);
  o += ',';
  appendNumber(o, s.error.norm());
  o += '\n';
}

void disturbanceRow(std::string& o, const std::string& prefix, const Sample& s) {
  rowPrefix(o, prefix, s.t);
  appendV3(o, s.disturbance);
  appendV3(o, s.estimate);
  o += '\n';
}

void statesRow(std::string& o, const std::string& prefix, const Sample& s) {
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

using RowFn = void (*)(std::string&, const std::string&, const Sample&);

std::string traceCsv(const std::vector<UavRun>& runs, const char* header, std::size_t columns,
                     RowFn row) {
  std::string o = header;
  o.reserve(csvCapacity(runs, columns));
  for (const auto& r : runs) {
    const std::string prefix = runPrefix(r);
    for (const auto& s : r.samples) row(o, prefix, s);
  }
  return o;
}

std::string errorsCsv(const std::vector<UavRun>& runs) {
  return traceCsv(runs, kErrorsHeader, 5, errorsRow);
}
std::string disturbanceCsv(const std::vector<UavRun>& runs) {
  return traceCsv(runs, kDisturbanceHeader, 7, disturbanceRow);
}
std::string statesCsv(const std::vector<UavRun>& runs) {
  return traceCsv(runs, kStatesHeader, 18, statesRow);
}

}  // namespace

std::string summaryCsv(const std::vector<UavRun>& runs) {
  std::string o =
      "controller,uav,rmse,rmse_settled,max_settled,dhat_rmse_settled,diverged_at,min_separation\n";
  for (const auto& r : runs) {
    o += runPrefix(r);
    const Metrics& m = r.metrics;
    appendRow(o,
              {m.rmse, m.rmse_settled, m.max_settled, m.dhat_rmse_settled, m.diverged_at,
               m.min_separation},
              true);
  }
  return o;
}

std::string downwashCsv(const std::vector<UavRun>& runs) {
  std::string o = "controller,uav,time_in_wake,peak_force\n";
  for (const auto& r : runs) {
    o += runPrefix(r);
    appendRow(o, {r.metrics.wake_time, r.metrics.wake_peak_force});
  }
  return o;
}

std::string safetyCsv(const std::vector<UavRun>& runs) {
  std::string o = "controller,uav,active_time,max_correction,infeasible_steps\n";
  for (const auto& r : runs) {
    o += runPrefix(r);
    appendNumber(o, r.metrics.safety_active_time);
    o += ',';
    appendNumber(o, r.metrics.safety_max_correction);
    o += ',' + std::to_string(r.metrics.safety_infeasible_steps) + '\n';
  }
  return o;
}

namespace {
void appendLinkRow(std::string& o, const UavRun& r, const char* link, const LinkMetrics& l) {
  o += runPrefix(r);
  o += link;
  o += ',' + std::to_string(l.sent) + ',' + std::to_string(l.received) + ',' +
       std::to_string(l.lost) + ',';
  appendNumber(o, l.meanAge(), true);
  o += ',';
  appendNumber(o, l.uses > 0 ? l.max_age : std::nan(""), true);
  o += '\n';
}
}  // namespace

std::string networkCsv(const std::vector<UavRun>& runs) {
  std::string o = "controller,uav,link,sent,received,lost,mean_age,max_age\n";
  for (const auto& r : runs) {
    if (r.metrics.leader_link.present) appendLinkRow(o, r, "leader", r.metrics.leader_link);
    if (r.metrics.neighbour_link.present)
      appendLinkRow(o, r, "neighbours", r.metrics.neighbour_link);
  }
  return o;
}

std::string formationCsv(const std::vector<UavRun>& runs) {
  std::string o = "controller,uav,shape_rmse,shape_max,lost_at,reassigned_at\n";
  for (const auto& r : runs) {
    o += runPrefix(r);
    appendNumber(o, r.metrics.shape_rmse, true);
    o += ',';
    appendNumber(o, r.metrics.shape_max, true);
    o += ',';
    appendNumber(o, r.metrics.lost_at, true);
    o += ',';
    appendNumber(o, r.metrics.reassigned_at, true);
    o += '\n';
  }
  return o;
}

std::vector<std::pair<std::string, std::string>> traceCsvs(const std::vector<UavRun>& runs) {
  return {{"errors.csv", errorsCsv(runs)},
          {"disturbance.csv", disturbanceCsv(runs)},
          {"states.csv", statesCsv(runs)}};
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
namespace fs = std::filesystem;

std::filesystem::path temporaryName(const std::filesystem::path& path) {
  return path.parent_path() /
         ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()));
}

/// Throws OutputError: `what`, ": " and the reason of errno (captured first).
[[noreturn]] void throwErrno(const std::string& what) {
  const int err = errno;
  throw OutputError(what + ": " + std::strerror(err), err);
}

void writeFile(const std::filesystem::path& path, const std::string& content) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throwErrno("cannot write " + path.string());
  const bool written =
      content.empty() || std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int err = errno;
  if (!written) {
    std::fclose(f);
    errno = err;
    throwErrno("error while writing " + path.string());
  }
  if (std::fclose(f) != 0)
    throwErrno("error while writing " + path.string());  // the buffer's last write
}

/// Renames `from` to `to` (throws with both names on failure).
void renameOrThrow(const fs::path& from, const fs::path& to) {
  if (::rename(from.c_str(), to.c_str()) != 0)
    throwErrno("cannot rename " + from.string() + " to " + to.string());
}

/// Moves the entries of `from` that are not the set's (`names`: a figures/ folder, the user's
/// notes) into `to`, unless `to` has an entry of that name already.
void carryOver(const fs::path& from, const fs::path& to, const std::vector<std::string>& names) {
  std::error_code ec;
  for (fs::directory_iterator it(from, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (std::find(names.begin(), names.end(), name) != names.end() || name.rfind(".", 0) == 0)
      continue;  // ours, or a temporary of ours
    if (fs::exists(fs::symlink_status(to / name))) continue;
    renameOrThrow(it->path(), to / name);
  }
}

/// The process `pid` is gone (a writer that was killed).
bool processGone(const std::string& pid_text) {
  long pid = 0;
  if (!parseLong(pid_text, pid) || pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

/// The host's name, for the lock file's text.
std::string hostName() {
  char b[256] = {};
  if (::gethostname(b, sizeof b - 1) != 0) return "unknown-host";
  return b;
}

}  // namespace

bool FileLock::acquire(const fs::path& path, bool wait) {
  release();
  // A lock taken on a file that another owner removed in between (its release, or its clean-up
  // of a leftover) is a lock on nothing: the path must still name the locked file.
  for (int round = 0; round < 1000; ++round) {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) throwErrno("cannot create the lock file " + path.string());
    int r;
    while ((r = ::flock(fd, wait ? LOCK_EX : LOCK_EX | LOCK_NB)) != 0 && errno == EINTR) {
    }
    if (r != 0) {
      const int err = errno;
      ::close(fd);
      if (err == EWOULDBLOCK) return false;
      ::unlink(path.c_str());  // no locks on this file system: no file, liveness by the PID alone
      return true;
    }
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 &&
        held.st_dev == named.st_dev && held.st_ino == named.st_ino) {
      fd_ = fd;
      path_ = path;
      const std::string owner = hostName() + " " + std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) == 0) {
        const ssize_t written = ::write(fd, owner.data(), owner.size());
        (void)written;  // the text is for a person; the lock is what counts
      }
      return true;
    }
    ::close(fd);
  }
  throw OutputError("cannot take the lock file " + path.string() +
                        ": it is removed and created again by another writer",
                    0);
}

void FileLock::release() {
  if (!path_.empty())
    ::unlink(path_.c_str());  // before the lock goes: no one takes a lock on a removed file
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  path_.clear();
}

bool lockHeld(const fs::path& path, FileLock& claim) {
  claim.release();
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return true;  // gone: its owner released it (or it is not ours to judge)
  int r;
  while ((r = ::flock(fd, LOCK_EX | LOCK_NB)) != 0 && errno == EINTR) {
  }
  struct stat held {
  }, named{};
  if (r != 0 || ::fstat(fd, &held) != 0 || ::stat(path.c_str(), &named) != 0 ||
      held.st_dev != named.st_dev || held.st_ino != named.st_ino) {
    ::close(fd);  // held (EWOULDBLOCK), no locks here, or removed in between: not a leftover
    return true;
  }
  claim.fd_ = fd;
  claim.path_ = path;
  return false;
}

const std::vector<std::string>& outputFileNames() {
  static const std::vector<std::string> names = {
      "errors.csv",      "disturbance.csv", "states.csv",     "summary.csv",
      "phases.csv",      "scenario.yaml",   "separation.csv", "errors.npy",
      "disturbance.npy", "states.npy",      "downwash.csv",   "clearance.csv",
      "flight.html",     "safety.csv",      "network.csv",    "formation.csv"};
  return names;
}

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

// ---- the output folder as a set ---------------------------------------------------------

OutputSet::OutputSet(const std::filesystem::path& dir) : OutputSet(dir, outputFileNames()) {}

namespace {
/// The output folder `dir` as OutputSet names it ("out/" -> "out"); throws for an empty path,
/// "." or "..".
fs::path outputFolder(const fs::path& dir) {
  if (dir.empty()) throw std::runtime_error("the output folder is an empty path");
  fs::path d = dir.lexically_normal();
  if (d.filename().empty()) d = d.parent_path();  // "out/" -> "out"
  if (d.empty() || d.filename() == "." || d.filename() == "..")
    throw std::runtime_error("cannot use " + dir.string() +
                             " as the output folder: name a folder (e.g. results/run1)");
  return d;
}
}  // namespace

void lockOutputFolder(const fs::path& dir, FileLock& lock,
                      const std::function<void(const fs::path&)>& waiting) {
  const fs::path d = outputFolder(dir);
  const fs::path parent = d.has_parent_path() ? d.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec)
    throw OutputError("cannot create the output folder " + dir.string() + ": " + ec.message(),
                      ec.value());
  const fs::path path = parent / ("." + d.filename().string() + ".lock");
  if (lock.acquire(path)) return;
  if (waiting) waiting(path);
  lock.acquire(path, true);
}

OutputSet::OutputSet(const std::filesystem::path& dir, std::vector<std::string> names)
    : dir_(dir), names_(std::move(names)) {
  const fs::path d = outputFolder(dir);
  dir_ = d;
  const fs::path parent = d.has_parent_path() ? d.parent_path() : fs::path(".");
  const std::string name = d.filename().string();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec)
    throw OutputError("cannot create the output folder " + dir.string() + ": " + ec.message(),
                      ec.value());
  const auto st = fs::symlink_status(d, ec);
  if (fs::exists(st) && !fs::is_directory(fs::status(d, ec)))
    throw std::runtime_error("cannot create the output folder " + dir.string() +
                             ": it exists and is not a folder");
  recover(parent, name);
  // The staging folder's lock first (so that a folder of ours is never without it): PID, or
  // PID.1, PID.2, ... where a writer of another PID namespace or host holds PID's (or another
  // set of this process writes the same folder).
  const std::string pid = std::to_string(::getpid());
  for (int k = 0;; ++k) {
    token_ = k == 0 ? pid : pid + "." + std::to_string(k);
    const fs::path lock = parent / ("." + name + ".staging-" + token_ + ".lock");
    if (lock_.acquire(lock)) break;
    if (k >= 1000)
      throw OutputError("cannot create the output folder " + dir.string() + ": " + lock.string() +
                            " and 1000 more are held by other writers",
                        0);
  }
  staging_ = parent / ("." + name + ".staging-" + token_);
  fs::remove_all(staging_, ec);  // a leftover of a writer that had our name (its lock is free)
  if (::mkdir(staging_.c_str(), 0777) != 0)
    throwErrno("cannot create the output folder " + dir.string() + ": cannot create " +
               staging_.string());
}

OutputSet::~OutputSet() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  lock_.release();  // after the folder: while it exists, it is marked live
}

void OutputSet::recover(const fs::path& parent, const std::string& name) {
  // Siblings left by a writer that was killed: `.NAME.staging-PID` (the new set before the
  // swap, or the old set after it) and `.NAME.old-PID` (the old set, where the folder could
  // not be exchanged in one step). Entries that are not output files go back into the folder;
  // an old set whose folder is missing is put back; the rest is removed.
  std::error_code ec;
  const std::string staging_prefix = "." + name + ".staging-", old_prefix = "." + name + ".old-";
  // A folder's writer is alive while it holds the lock file .NAME.staging-TOKEN.lock (any host,
  // any PID namespace); a folder without one (no lock file beside it) while its PID exists here.
  // The lock of a leftover is taken (claims) until the leftover is gone.
  std::vector<fs::path> stale;
  std::vector<std::unique_ptr<FileLock>> claims;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    for (const auto& prefix : {staging_prefix, old_prefix}) {
      if (f.rfind(prefix, 0) != 0) continue;
      const std::string token = f.substr(prefix.size());
      if (token.size() >= 5 && token.compare(token.size() - 5, 5, ".lock") == 0) {
        // A lock without its folders (a writer killed after its set was swapped in): removed
        // when free (the next writer of that name would take it over anyway).
        const std::string owner = token.substr(0, token.size() - 5);
        if (prefix == staging_prefix &&
            !fs::exists(fs::symlink_status(parent / (staging_prefix + owner), ec)) &&
            !fs::exists(fs::symlink_status(parent / (old_prefix + owner), ec))) {
          auto claim = std::make_unique<FileLock>();
          if (!lockHeld(it->path(), *claim)) claims.push_back(std::move(claim));
        }
        continue;
      }
      const fs::path lock = parent / (staging_prefix + token + ".lock");
      struct stat st {};
      if (::stat(lock.c_str(), &st) == 0) {
        auto claim = std::make_unique<FileLock>();
        if (lockHeld(lock, *claim)) continue;  // its writer is alive
        claims.push_back(std::move(claim));
      } else if (!processGone(token)) {
        continue;
      }
      stale.push_back(it->path());
    }
  }
  for (const auto& p : stale) {
    const bool old = p.filename().string().rfind(old_prefix, 0) == 0;
    if (old && !fs::exists(fs::symlink_status(dir_, ec))) {
      renameOrThrow(p, dir_);  // killed between its two renames: the old set comes back
      continue;
    }
    if (fs::is_directory(dir_, ec)) carryOver(p, dir_, names_);
    fs::remove_all(p, ec);
  }
  // claims released here: each leftover's lock file goes with it
}

void OutputSet::write(const std::string& name, const std::string& content) {
  if (committed_) throw std::logic_error("OutputSet::write after commit");
  writeFile(staging_ / name, content);
}

void OutputSet::commit() {
  if (committed_) return;
  swapIn();
  lock_.release();  // the staging folder is gone (swapped in, or the old set removed)
}

void OutputSet::swapIn() {
  // Two writers may commit into the same folder at once (two runs started together into an
  // --out that does not exist yet): each step below can find the folder in the state the other
  // left, so it is retried with what it finds, and the later set wins (never a failure, never a
  // mix). A bounded number of rounds: each one that fails means the other writer moved.
  const fs::path parent = staging_.parent_path();
  for (int round = 0;; ++round) {
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(dir_, ec))) {
      if (::rename(staging_.c_str(), dir_.c_str()) == 0) {
        committed_ = true;
        return;
      }
      // ENOTEMPTY / EEXIST: another writer's complete set appeared in between; replace it below.
      if ((errno != ENOTEMPTY && errno != EEXIST) || round >= 16)
        throwErrno("cannot rename " + staging_.string() + " to " + dir_.string());
      continue;
    }
    // One atomic step where the file system allows it: the folder and the staging folder trade
    // places, so that DIR is the complete old set, then the complete new set.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dir_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;  // staging_ now holds the old set
      carryOver(staging_, dir_, names_);
      fs::remove_all(staging_, ec);
      return;
    }
    if (errno == ENOENT && round < 16)
      continue;  // the folder went away in between (another writer's two renames)
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
      throwErrno("cannot replace the output folder " + dir_.string());
    // Two renames: for an instant there is no DIR (never a mix); a later run restores the old
    // set if the writer is killed in between (see recover()).
    const fs::path old = parent / ("." + dir_.filename().string() + ".old-" + token_);
    if (::rename(dir_.c_str(), old.c_str()) != 0) {
      if (errno == ENOENT && round < 16) continue;
      throwErrno("cannot rename " + dir_.string() + " to " + old.string());
    }
    if (::rename(staging_.c_str(), dir_.c_str()) != 0) {
      const int err = errno;
      if ((err == ENOTEMPTY || err == EEXIST) &&
          round < 16) {  // another writer's set came in between
        if (fs::is_directory(dir_, ec))
          carryOver(old, dir_, names_);  // the kept entries go to the newer set
        fs::remove_all(old, ec);         // the oldest set
        continue;
      }
      ::rename(old.c_str(), dir_.c_str());  // put the old set back
      errno = err;
      throwErrno("cannot rename " + staging_.string() + " to " + dir_.string());
    }
    committed_ = true;
    carryOver(old, dir_, names_);
    fs::remove_all(old, ec);
    return;
  }
}

// ---- streaming the traces ---------------------------------------------------------------

namespace {

const char* const kTraceStems[3] = {"errors", "disturbance", "states"};
const RowFn kTraceRows[3] = {errorsRow, disturbanceRow, statesRow};
const char* const kTraceHeaders[3] = {kErrorsHeader, kDisturbanceHeader, kStatesHeader};
constexpr std::size_t kFlushBytes = 1 << 20;

fs::path chunkPath(const fs::path& staging, std::size_t job, const std::string& file) {
  return staging / ("." + std::to_string(job) + "." + file + ".part");
}

/// Appends `size` bytes to the open file `out` (throws naming `path`).
void put(std::FILE* out, const char* data, std::size_t size, const fs::path& path) {
  if (size && std::fwrite(data, 1, size, out) != size)
    throwErrno("error while writing " + path.string());
}
void put(std::FILE* out, const std::string& content, const fs::path& path) {
  put(out, content.data(), content.size(), path);
}

struct File {
  std::FILE* f = nullptr;
  fs::path path;
  explicit File(fs::path p, const char* mode) : path(std::move(p)) {
    f = std::fopen(path.c_str(), mode);
    if (!f) throwErrno("cannot write " + path.string());
  }
  void close() {
    std::FILE* g = f;
    f = nullptr;
    if (g && std::fclose(g) != 0) throwErrno("error while writing " + path.string());
  }
  ~File() {
    if (f) std::fclose(f);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
};

/// A job's rows of the three CSV trace files, buffered and written to its chunk files.
class CsvChunkSink : public SampleSink {
 public:
  CsvChunkSink(const fs::path& staging, std::size_t job, const std::string& prefix)
      : prefix_(prefix),
        files_{File(chunkPath(staging, job, "errors.csv"), "wb"),
               File(chunkPath(staging, job, "disturbance.csv"), "wb"),
               File(chunkPath(staging, job, "states.csv"), "wb")} {
    for (auto& b : buffers_) b.reserve(kFlushBytes + 4096);
  }
  void sample(const Sample& s) override {
    for (int k = 0; k < 3; ++k) {
      kTraceRows[k](buffers_[k], prefix_, s);
      if (buffers_[k].size() >= kFlushBytes) flush(k);
    }
  }
  void end(const UavRun&) override {
    for (int k = 0; k < 3; ++k) {
      flush(k);
      files_[k].close();
    }
  }

 private:
  void flush(int k) {
    put(files_[k].f, buffers_[k], files_[k].path);
    buffers_[k].clear();
  }
  std::string prefix_;
  std::string buffers_[3];
  File files_[3];
};

// ---- npy records: the CSV's columns, packed, little-endian (src/npy.hpp) ----

// The numbers of a row after controller and uav, in the CSV's column order (the same
// expressions as errorsRow, disturbanceRow and statesRow).
constexpr int kNpyNumbers[3] = {5, 7, 18};
void put3(double*& v, const V3& x) {
  *v++ = x[0];
  *v++ = x[1];
  *v++ = x[2];
}
void errorsNumbers(const Sample& s, double* v) {
  *v++ = s.t;
  put3(v, s.error);
  *v = s.error.norm();
}
void disturbanceNumbers(const Sample& s, double* v) {
  *v++ = s.t;
  put3(v, s.disturbance);
  put3(v, s.estimate);
}
void statesNumbers(const Sample& s, double* v) {
  *v++ = s.t;
  put3(v, s.state.position);
  put3(v, s.state.velocity);
  put3(v, s.state.euler);
  put3(v, s.reference);
  *v++ = s.yaw_reference;
  *v++ = s.thrust;
  put3(v, s.torque);
}
using NumbersFn = void (*)(const Sample&, double*);
const NumbersFn kNpyRows[3] = {errorsNumbers, disturbanceNumbers, statesNumbers};

std::size_t controllerWidth(const std::vector<std::string>& controllers) {
  std::size_t n = 1;
  for (const auto& c : controllers) n = std::max(n, c.size());
  return n;
}

/// A job's records of the three npy trace files: each record is the job's fixed prefix
/// (controller, uav) and the row's doubles copied into a buffer that is written out in blocks
/// of about 1 MiB (nothing allocated per sample).
class NpyChunkSink : public SampleSink {
 public:
  NpyChunkSink(const fs::path& staging, std::size_t job, const std::string& controller,
               std::size_t width, int uav)
      : prefix_(width + 4, '\0'),
        files_{File(chunkPath(staging, job, "errors.npy"), "wb"),
               File(chunkPath(staging, job, "disturbance.npy"), "wb"),
               File(chunkPath(staging, job, "states.npy"), "wb")} {
    controller.copy(&prefix_[0], std::min(width, controller.size()));  // NUL padded, as numpy's 'S'
    const std::int32_t u = uav;
    std::memcpy(&prefix_[width], &u,
                4);  // little-endian: the caller checks npy::hostIsLittleEndian()
    for (int k = 0; k < 3; ++k) {
      record_[k] = prefix_.size() + 8 * static_cast<std::size_t>(kNpyNumbers[k]);
      buffers_[k].reset(new char[kFlushBytes + record_[k]]);
    }
  }
  void sample(const Sample& s) override {
    double v[18];
    for (int k = 0; k < 3; ++k) {
      char* p = buffers_[k].get() + used_[k];
      std::memcpy(p, prefix_.data(), prefix_.size());
      kNpyRows[k](s, v);
      std::memcpy(p + prefix_.size(), v, 8 * static_cast<std::size_t>(kNpyNumbers[k]));
      used_[k] += record_[k];
      if (used_[k] >= kFlushBytes) flush(k);
    }
  }
  void end(const UavRun&) override {
    for (int k = 0; k < 3; ++k) {
      flush(k);
      files_[k].close();
    }
  }

 private:
  void flush(int k) {
    put(files_[k].f, buffers_[k].get(), used_[k], files_[k].path);
    used_[k] = 0;
  }
  std::string prefix_;
  std::unique_ptr<char[]> buffers_[3];
  std::size_t used_[3] = {0, 0, 0}, record_[3] = {0, 0, 0};
  File files_[3];
};

}  // namespace

std::vector<std::string> traceFileNames(TraceFormat format) {
  const std::string ext = format == TraceFormat::npy ? ".npy" : ".csv";
  return {kTraceStems[0] + ext, kTraceStems[1] + ext, kTraceStems[2] + ext};
}

std::vector<npy::Field> npyTraceFields(int file, std::size_t controller_width) {
  static const std::vector<std::string> columns[3] = {
      {"t", "ex", "ey", "ez", "norm"},
      {"t", "dx", "dy", "dz", "dhat_x", "dhat_y", "dhat_z"},
      {"t", "x", "y", "z", "vx", "vy", "vz", "phi", "theta", "psi", "x_ref", "y_ref", "z_ref",
       "psi_ref", "ft", "tau_phi", "tau_theta", "tau_psi"}};
  if (file < 0 || file > 2)
    throw std::invalid_argument("npyTraceFields: no trace file " + std::to_string(file));
  std::vector<npy::Field> f = {{"controller", "|S" + std::to_string(controller_width)},
                               {"uav", "<i4"}};
  for (const auto& c : columns[file]) f.push_back({c, "<f8"});
  return f;
}

long long npyTraceBytes(const std::vector<std::string>& controllers, long long rows) {
  const std::size_t width = controllerWidth(controllers);
  long long bytes = 0;
  for (int k = 0; k < 3; ++k) {
    const auto fields = npyTraceFields(k, width);
    bytes += static_cast<long long>(npy::headerSize(fields)) +
             rows * static_cast<long long>(npy::recordSize(fields));
  }
  return bytes;
}

std::unique_ptr<SampleSink> makeTraceSink(const fs::path& staging, std::size_t job,
                                          const std::string& controller,
                                          std::size_t controller_width, int uav,
                                          TraceFormat format) {
  if (format == TraceFormat::npy)
    return std::make_unique<NpyChunkSink>(staging, job, controller, controller_width, uav);
  return std::make_unique<CsvChunkSink>(staging, job, controller + "," + std::to_string(uav) + ",");
}

std::size_t traceControllerWidth(const std::vector<std::string>& controllers) {
  return controllerWidth(controllers);
}

void traceRowNumbers(int file, const Sample& s, double* out) {
  if (file < 0 || file > 2)
    throw std::invalid_argument("traceRowNumbers: no trace file " + std::to_string(file));
  kNpyRows[file](s, out);
}

int traceRowSize(int file) {
  if (file < 0 || file > 2)
    throw std::invalid_argument("traceRowSize: no trace file " + std::to_string(file));
  return kNpyNumbers[file];
}

std::vector<UavRun> runIntoOutputs(OutputSet& set, const Scenario& s, RunOptions options,
                                   bool separation, TraceFormat format) {
  const fs::path staging = set.staging();
  const std::size_t n_uav = s.uavCount(), n_jobs = s.controllers.size() * n_uav;
  const bool npy = format == TraceFormat::npy;
  if (npy && !npy::hostIsLittleEndian())
    throw std::runtime_error(
        "the npy traces are written on little-endian hosts only (use the csv format)");
  const std::size_t width = controllerWidth(s.controllers);
  options.sink_for = [&](std::size_t j) {
    return makeTraceSink(staging, j, s.controllers[j / n_uav], width,
                         static_cast<int>(j % n_uav + 1), format);
  };
  const std::vector<UavRun> runs = runScenario(s, options);
  // The chunks, in job order (controller, then UAV), after each file's header. An npy header
  // is written here, when the rows are counted (its length does not depend on the count).
  const std::vector<std::string> names = traceFileNames(format);
  std::vector<char> buf(kFlushBytes);
  for (int k = 0; k < 3; ++k) {
    File out(staging / names[k], "wb");
    if (npy) {
      const auto fields = npyTraceFields(k, width);
      const std::size_t record = npy::recordSize(fields);
      unsigned long long rows = 0;
      for (std::size_t j = 0; j < n_jobs; ++j) {
        const fs::path chunk = chunkPath(staging, j, names[k]);
        std::error_code ec;
        const std::uintmax_t size = fs::file_size(chunk, ec);
        if (ec || size % record != 0)
          throw std::runtime_error("the trace chunk " + chunk.string() + " is missing or damaged");
        rows += size / record;
      }
      put(out.f, npy::header(fields, rows), out.path);
    } else {
      put(out.f, kTraceHeaders[k], out.path);
    }
    for (std::size_t j = 0; j < n_jobs; ++j) {
      const fs::path chunk = chunkPath(staging, j, names[k]);
      {
        File in(chunk, "rb");
        for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), in.f)) > 0;)
          if (std::fwrite(buf.data(), 1, n, out.f) != n)
            throwErrno("error while writing " + out.path.string());
        if (std::ferror(in.f)) throwErrno("error while reading " + chunk.string());
      }
      std::error_code ec;
      fs::remove(chunk, ec);
    }
    out.close();
  }
  writeSummaries(set, s, runs, separation);
  return runs;
}

void writeSummaries(OutputSet& set, const Scenario& s, const std::vector<UavRun>& runs,
                    bool separation) {
  set.write("summary.csv", summaryCsv(runs));
  set.write("phases.csv", phasesCsv(s, runs));
  set.write("scenario.yaml", scenarioToYaml(s));
  if (separation) {  // streamed in pieces of 1 MiB (300 UAVs give a file of a gigabyte)
    File out(set.staging() / "separation.csv", "wb");
    separationCsv(s, runs, [&out](const std::string& part) { put(out.f, part, out.path); });
    out.close();
  }
  if (s.has_downwash) set.write("downwash.csv", downwashCsv(runs));
  if (s.has_safety_filter) set.write("safety.csv", safetyCsv(runs));
  if (s.hasNetworkOutputs()) {
    set.write("network.csv", networkCsv(runs));
    set.write("formation.csv", formationCsv(runs));
  }
  if (!s.scene.empty()) {  // streamed as separation.csv is (1000 UAVs x 10,000 boxes give 388 MB)
    File out(set.staging() / "clearance.csv", "wb");
    clearanceCsv(s, runs, [&out](const std::string& part) { put(out.f, part, out.path); });
    out.close();
  }
}

void writeOutputs(const std::filesystem::path& dir, const Scenario& s,
                  const std::vector<UavRun>& runs, bool separation) {
  OutputSet set(dir);
  set.write("errors.csv", errorsCsv(runs));
  set.write("disturbance.csv", disturbanceCsv(runs));
  set.write("states.csv", statesCsv(runs));
  writeSummaries(set, s, runs, separation);
  set.commit();
}

void printSummary(std::ostream& out, const Scenario& s, const std::vector<UavRun>& runs) {
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %4s %12s %14s %13s %19s %12s %17s\n", "controller", "uav",
                "rmse[m]", "rmse_settled[m]", "max_settled[m]", "dhat_rmse_settled[N]",
                "diverged_at[s]", "min_separation[m]");
  out << "scenario " << s.name << ": " << s.controllers.size() << " controller(s) x "
      << s.uavCount() << " UAV(s), " << s.duration << " s, settled from t = " << s.settle_time
      << " s\n"
      << line;
  auto fmt = [](double x) {
    char b[32];
    if (std::isnan(x)) return std::string("-");
    std::snprintf(b, sizeof b, "%.6g", x);
    return std::string(b);
  };
  for (const auto& r : runs) {
    std::snprintf(line, sizeof line, "%-10s %4d %12s %14s %13s %19s %12s %17s\n",
                  r.controller.c_str(), r.uav, fmt(r.metrics.rmse).c_str(),
                  fmt(r.metrics.rmse_settled).c_str(), fmt(r.metrics.max_settled).c_str(),
                  fmt(r.metrics.dhat_rmse_settled).c_str(), fmt(r.metrics.diverged_at).c_str(),
                  fmt(r.metrics.min_separation).c_str());
    out << line;
  }
}

namespace {
const char* const kClearanceHeader = "controller,uav,box,min_clearance,t_min\n";
// The longest shortest-round-trip double ("-2.2250738585072014e-308").
constexpr long long kMaxNumberChars = 24;
}  // namespace

void clearanceCsv(const Scenario& s, const std::vector<UavRun>& runs,
                  const std::function<void(const std::string&)>& emit, std::size_t chunk) {
  std::string o = kClearanceHeader;
  o.reserve(chunk + 256);
  for (const auto& r : runs) {
    const std::string prefix = r.controller + "," + std::to_string(r.uav) + ",";
    for (std::size_t k = 0; k < s.scene.size(); ++k) {
      const BoxClearance c = k < r.clearance.size() ? r.clearance[k] : BoxClearance{};
      o += prefix + s.scene[k].name + ",";
      appendNumber(o, std::isfinite(c.min_clearance) ? c.min_clearance : std::nan(""), true);
      o += ',';
      appendNumber(o, c.t_min, true);
      o += '\n';
      if (o.size() >= chunk) {
        emit(o);
        o.clear();
      }
    }
  }
  if (!o.empty()) emit(o);
}

std::string clearanceCsv(const Scenario& s, const std::vector<UavRun>& runs) {
  std::string all;
  clearanceCsv(s, runs, [&all](const std::string& part) { all += part; });
  return all;
}

long long clearanceCsvBytes(const Scenario& s) {
  if (s.scene.empty()) return 0;
  long long controller = 0, names = 0;
  for (const auto& c : s.controllers)
    controller = std::max(controller, static_cast<long long>(c.size()));
  for (const auto& b : s.scene) names += static_cast<long long>(b.name.size());
  const long long uav = static_cast<long long>(std::to_string(s.uavCount()).size());
  const long long boxes = static_cast<long long>(s.scene.size());
  const long long runs =
      static_cast<long long>(s.controllers.size()) * static_cast<long long>(s.uavCount());
  // Per row: controller, uav, box, two numbers, four commas and the newline.
  const long long per_run = boxes * (controller + uav + 2 * kMaxNumberChars + 5) + names;
  return static_cast<long long>(std::char_traits<char>::length(kClearanceHeader)) + runs * per_run;
}

}  // namespace formation::sim
