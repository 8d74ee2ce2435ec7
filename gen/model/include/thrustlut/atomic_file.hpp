// Writing output files so that a failed or interrupted run never truncates or replaces an existing
// one: everything goes to a temporary file in the target folder, renamed over the target at the end.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace thrustlut {

class AtomicOutput {
 public:
  /// Reserves a temporary name next to `path` (".<name>.tmp-<pid>-<k>"). Nothing is created yet.
  /// The temporary file is removed if the process gets SIGINT, SIGTERM or SIGHUP before Commit().
  explicit AtomicOutput(std::string path);
  /// Removes the temporary file unless committed.
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::string& temp_path() const { return temp_; }
  const std::string& path() const { return path_; }

  /// Writes `bytes` to the temporary file and flushes it to disk. Throws std::runtime_error.
  void Write(const std::string& bytes);
  /// fsyncs the temporary file (written by Write or by a library through temp_path()). Throws
  /// std::runtime_error naming the file. Several outputs that must appear together are all synced
  /// first and then committed, so a failure leaves every target as it was.
  void Sync();
  /// Sync() unless done, then renames the temporary over the target. Throws std::runtime_error.
  void Commit();

 private:
  std::string path_;
  std::string temp_;
  int slot_ = -1;
  bool synced_ = false;
  bool committed_ = false;
};

/// Writes a whole file atomically.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

/// Removes temporaries of `path` (".<name>.tmp-<pid>-<k>") left by runs that were killed with
/// SIGKILL: those whose process no longer exists on this machine. A live process's temporary,
/// e.g. of a concurrent run to the same output, is kept (so is one of a live process that merely
/// reuses a dead run's pid: it goes at a later run). Returns the names removed.
std::vector<std::string> RemoveStaleTemporaries(const std::string& path);

/// Installs the SIGINT/SIGTERM/SIGHUP handler (also done by AtomicOutput): it kills the children
/// registered below with SIGKILL, removes pending temporary files, writes "<program>: interrupted
/// by SIGINT ..." to stderr and re-raises the signal, so the exit status says what happened.
void InstallInterruptHandlers();
/// Registers a worker process for the handler (at most 256 at a time).
void KillChildOnSignal(pid_t pid);
/// Forgets a worker registered with KillChildOnSignal (once it has been reaped).
void ForgetChildOnSignal(pid_t pid);

/// A test hook: when the environment variable THRUSTLUT_TEST_STOP_AT equals `point`, prints
/// "thrustlut: stopped at test point '<point>' (THRUSTLUT_TEST_STOP_AT)" to stderr and waits for a
/// signal forever. Points: "solve" (generate: the first slice is solved, workers are running, the
/// temporary table file exists when streaming) and "write" (the first slice is in the temporary
/// table file, flushed). The crash-safety test kills generate there.
void TestStopPoint(const char* point);

}  // namespace thrustlut
