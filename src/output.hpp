#pragma once
// Output files (INTERFACES.md "Output files"): errors.csv, disturbance.csv, states.csv (or
// their .npy forms), summary.csv, phases.csv and scenario.yaml (separation.csv, downwash.csv
// when asked for), written as a set.

#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "npy.hpp"
#include "simulation.hpp"

namespace formation::sim {

/// A failure to write an output (a folder or a file): the message names the path and the
/// reason (strerror); `error_number` is the errno (0 where there is none), for Python's OSError.
struct OutputError : std::runtime_error {
  int error_number = 0;
  OutputError(const std::string& what, int err) : std::runtime_error(what), error_number(err) {}
};

/// A lock file held with flock(2) while its owner lives: the kernel (or, on NFS, the server)
/// releases it when the owner ends, however it ends, so that whether a writer is alive is known
/// on every host that shares the file system and in every PID namespace (a PID is not: another
/// host's writer has a PID that does not exist here, or the same PID as a writer of ours). The
/// file holds "HOST PID" for a person looking at it; it is removed when the lock is released.
class FileLock {
 public:
  FileLock() = default;
  ~FileLock() { release(); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  /// Takes the lock of `path` (created if missing): true when taken, false when another owner
  /// holds it. With `wait`, waits for it instead (always true). A file system without locks
  /// (flock fails otherwise) gives true with held() false and no file (liveness is then the
  /// PID's, as for a folder that has no lock file).
  /// Throws OutputError when the file cannot be created.
  bool acquire(const std::filesystem::path& path, bool wait = false);
  /// Removes the file and releases the lock (nothing when not held).
  void release();
  bool held() const { return fd_ >= 0; }
  const std::filesystem::path& path() const { return path_; }

 private:
  friend bool lockHeld(const std::filesystem::path& path, FileLock& claim);
  int fd_ = -1;
  std::filesystem::path path_;
};

/// Whether the lock file `path` is held by a live owner (another process, or another FileLock
/// of this one). Where it is free, the lock is taken and kept in `claim` (so that what it
/// guarded can be removed before anyone else claims it), and false returned. A missing file or
/// a file system without locks gives true: never taken for a leftover.
bool lockHeld(const std::filesystem::path& path, FileLock& claim);

/// Takes the writer's lock of the output folder `dir`, the file `.NAME.lock` beside it (FileLock:
/// held until `lock` is released or destroyed, across hosts and PID namespaces): for a writer
/// that works inside its folder before the set is swapped in (a batch's .partial/), so that a
/// second writer into the same folder waits for the first instead of swapping the folder under
/// it. Calls `waiting` with the lock file's path before it waits (when another writer holds it).
void lockOutputFolder(const std::filesystem::path& dir, FileLock& lock,
                      const std::function<void(const std::filesystem::path&)>& waiting);

/// An output folder written as a set: a run into an existing folder leaves it holding either
/// the complete old set or the complete new set, never a mix. The files go into a sibling
/// staging folder `.NAME.staging-PID`, which commit() swaps in for the folder in one step
/// (renameat2 RENAME_EXCHANGE; two renames where the file system cannot, with no folder for an
/// instant, never a mix). Entries of the old folder that are not output files (outputFileNames(),
/// e.g. a figures/ folder) are carried over. A writer killed part way leaves the staging folder,
/// which the next OutputSet on the same folder cleans up (and puts carried entries back). A
/// writer holds the lock file `.NAME.staging-PID.lock` (FileLock) while its staging folder
/// lives: a staging folder is a leftover only when its lock is free, which holds across hosts
/// and PID namespaces (a staging folder without a lock file: when its PID is gone).
/// The constructor checks and prepares everything that can fail before a long run: an
/// unwritable or invalid folder is reported before the simulation.
/// `names` are the entries the set replaces (default outputFileNames(): a run's folder; a
/// batch's folder gives its own, e.g. runs.csv, aggregate.csv, shard.yaml, runs).
class OutputSet {
 public:
  explicit OutputSet(const std::filesystem::path& dir);  ///< throws std::runtime_error
  OutputSet(const std::filesystem::path& dir, std::vector<std::string> names);
  ~OutputSet();  ///< without commit(): the staging folder is removed
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  const std::filesystem::path& folder() const { return dir_; }
  const std::filesystem::path& staging() const { return staging_; }
  /// Writes the file `name` of the set (a new output file: write it here and add its name to
  /// outputFileNames()).
  void write(const std::string& name, const std::string& content);
  void commit();

 private:
  void recover(const std::filesystem::path& parent, const std::string& name);
  void swapIn();
  std::filesystem::path dir_, staging_;
  std::string token_;  ///< PID, or PID.N when another writer holds PID's lock (another namespace)
  FileLock lock_;      ///< .NAME.staging-TOKEN.lock: held while the staging folder is ours
  std::vector<std::string> names_;
  bool committed_ = false;
};

/// The names of every file the program writes into a run's folder (INTERFACES.md "Output
/// files"): only these are replaced when a run's set is swapped in.
const std::vector<std::string>& outputFileNames();

/// Writes every output file into `dir` (created if needed) as one set (see OutputSet); on
/// failure nothing changes in `dir` and a std::runtime_error says what failed.
/// phases.csv is always written; separation.csv when `separation` (the --separation option).
void writeOutputs(const std::filesystem::path& dir, const Scenario& s,
                  const std::vector<UavRun>& runs, bool separation = false);

/// The files of the set that follow from the runs' metrics: summary.csv, phases.csv,
/// scenario.yaml, separation.csv when `separation`, downwash.csv with plant.downwash,
/// safety.csv with safety.filter, network.csv and formation.csv with a network, coupling or
/// faults (Scenario::hasNetworkOutputs), clearance.csv when the scene has boxes (a new one: add it here).
void writeSummaries(OutputSet& set, const Scenario& s, const std::vector<UavRun>& runs,
                    bool separation = false);

/// The phases.csv text: per controller, UAV and phase (Scenario::phases()), its times and the
/// RMS, mean and maximum tracking error over its output samples.
std::string phasesCsv(const Scenario& s, const std::vector<UavRun>& runs);

/// Runs the scenario and writes its outputs into `set` (then call set.commit()), streaming the
/// traces to files as they are produced: memory does not grow with the length of the run.
/// With TraceFormat::csv the files are byte for byte those of runScenario() followed by
/// writeOutputs(); with TraceFormat::npy the traces are errors.npy, disturbance.npy and
/// states.npy instead (npyTraceFields()), the other files the same.
std::vector<UavRun> runIntoOutputs(OutputSet& set, const Scenario& s, RunOptions options = {},
                                   bool separation = false, TraceFormat format = TraceFormat::csv);

/// The trace files' names in `format`: errors, disturbance, states (.csv or .npy).
std::vector<std::string> traceFileNames(TraceFormat format);

/// The record of trace file `file` (0 errors, 1 disturbance, 2 states) in npy: the CSV's
/// columns, `controller` as '|S<controller_width>', `uav` as '<i4', every other one '<f8'.
std::vector<npy::Field> npyTraceFields(int file, std::size_t controller_width);

/// The numbers of one row of trace file `file` (0 errors, 1 disturbance, 2 states) after its
/// controller and uav: the columns npyTraceFields(file, w) names from its third field on, the
/// doubles both trace writers write (the Python module's Result.traces reads them here).
/// `out` has room for traceRowSize(file) doubles. Throws std::invalid_argument for another file.
void traceRowNumbers(int file, const Sample& s, double* out);
int traceRowSize(int file);

/// The width of the npy traces' `controller` field: the longest name of `controllers` (at least 1).
std::size_t traceControllerWidth(const std::vector<std::string>& controllers);

/// The sink runIntoOutputs gives job `job` (controller `controller`, UAV `uav` from 1): it
/// streams the job's rows of the three trace files in `format` into chunk files `.JOB.NAME.part`
/// of `staging`, buffered in blocks of about 1 MiB (its sample() allocates nothing).
std::unique_ptr<SampleSink> makeTraceSink(const std::filesystem::path& staging, std::size_t job,
                                          const std::string& controller,
                                          std::size_t controller_width, int uav,
                                          TraceFormat format);

/// The bytes of the three npy trace files of a run of `controllers` with `rows` samples in all
/// (rows of each file): headers and records, exactly.
long long npyTraceBytes(const std::vector<std::string>& controllers, long long rows);

/// The downwash.csv text (written with plant.downwash): per controller and UAV, the time [s]
/// it spent inside another UAV's wake and the peak force [N] the wakes gave it.
std::string downwashCsv(const std::vector<UavRun>& runs);

/// The safety.csv text (written with safety.filter): per controller and UAV, the time [s] the
/// filter changed the command (steps times dt), the largest correction |U - U_law| [m/s^2] and
/// the steps with no command satisfying every constraint (the least-violating one flown).
std::string safetyCsv(const std::vector<UavRun>& runs);

/// The network.csv text (written with a network, coupling or faults): per controller, UAV and
/// link the scenario has (leader: network.leader; neighbours: network.neighbours, summed over
/// the senders kept for that UAV), the messages sent, received and lost and the mean and largest
/// age [s] of the information used (empty before any use).
std::string networkCsv(const std::vector<UavRun>& runs);

/// The formation.csv text (written with a network, coupling or faults): per controller and UAV,
/// the shape error's RMS and largest value [m], the time it was lost and the time it adopted a
/// new slot after a loss (formation.on_loss: close_ranks) [s], each empty when none.
std::string formationCsv(const std::vector<UavRun>& runs);

/// The summary.csv text (also used by the batch runner and the golden tests).
std::string summaryCsv(const std::vector<UavRun>& runs);

/// The trace files as writeOutputs writes them: (file name, text) for errors.csv,
/// disturbance.csv and states.csv, in that order (the Python module reads its columns here).
std::vector<std::pair<std::string, std::string>> traceCsvs(const std::vector<UavRun>& runs);

/// The summary as an aligned table for a terminal.
void printSummary(std::ostream& out, const Scenario& s, const std::vector<UavRun>& runs);

/// Writes `content` to `path` atomically (temporary file in the same folder, then rename).
void writeFileAtomically(const std::filesystem::path& path, const std::string& content);

/// clearance.csv (written when the scene has boxes): `controller,uav,box,min_clearance,t_min`,
/// one row per controller, UAV and box (in the runs' order, then the scene's), over every
/// substep of the run (up to its end when it diverged).
std::string clearanceCsv(const Scenario& s, const std::vector<UavRun>& runs);

/// The same text in pieces of about `chunk` bytes, each passed to `emit` in order (the file is
/// streamed: memory does not grow with the number of rows).
void clearanceCsv(const Scenario& s, const std::vector<UavRun>& runs,
                  const std::function<void(const std::string&)>& emit, std::size_t chunk = 1 << 20);

/// At most the bytes clearanceCsv writes for `s` (0 without boxes): every number at its longest.
long long clearanceCsvBytes(const Scenario& s);

}  // namespace formation::sim
