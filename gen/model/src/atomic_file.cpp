#include "thrustlut/atomic_file.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace thrustlut {
namespace {

// Temporary files pending commit, for the signal handler (async-signal-safe: fixed storage, unlink).
constexpr int kSlots = 16;
constexpr size_t kPathMax = 4096;
char g_pending[kSlots][kPathMax];
std::atomic<bool> g_used[kSlots];
std::atomic<bool> g_handlers_installed{false};
std::atomic<int> g_counter{0};
// Worker processes to kill on a signal (0: free entry).
constexpr int kChildren = 256;
std::atomic<pid_t> g_children[kChildren];
static_assert(std::atomic<pid_t>::is_always_lock_free, "the signal handler reads the child list");

void WriteStderr(const char* text) {
  size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<size_t>(n);
  }
}

// Async-signal-safe: kill, unlink, write, signal, raise only.
extern "C" void RemovePendingAndReraise(int sig) {
  bool had_children = false;
  for (int k = 0; k < kChildren; ++k) {
    const pid_t p = g_children[k].load();
    if (p > 0) {
      kill(p, SIGKILL);
      had_children = true;
    }
  }
  bool had_files = false;
  for (int k = 0; k < kSlots; ++k) {
    if (g_used[k].load()) {
      unlink(g_pending[k]);
      had_files = true;
    }
  }
  WriteStderr(program_invocation_short_name);
  WriteStderr(sig == SIGINT ? ": interrupted by SIGINT" : sig == SIGTERM ? ": interrupted by SIGTERM" : ": interrupted by SIGHUP");
  if (had_children) WriteStderr("; workers stopped");
  WriteStderr(had_files ? "; temporary files removed, existing outputs unchanged\n" : "\n");
  std::signal(sig, SIG_DFL);
  raise(sig);
}

void InstallHandlers() {
  if (g_handlers_installed.exchange(true)) return;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // keep "ignored" (e.g. nohup)
    struct sigaction sa {};
    sa.sa_handler = RemovePendingAndReraise;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
  }
}

std::string Errno() { return std::strerror(errno); }

}  // namespace

AtomicOutput::AtomicOutput(std::string path) : path_(std::move(path)) {
  const size_t slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  temp_ = dir + "." + base + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(g_counter.fetch_add(1));
  InstallHandlers();
  if (temp_.size() < kPathMax) {
    for (int k = 0; k < kSlots; ++k) {
      bool expected = false;
      if (!g_used[k].load()) {
        std::snprintf(g_pending[k], kPathMax, "%s", temp_.c_str());
        if (g_used[k].compare_exchange_strong(expected, true)) {
          slot_ = k;
          break;
        }
      }
    }
  }
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) unlink(temp_.c_str());
  if (slot_ >= 0) g_used[slot_].store(false);
}

void AtomicOutput::Write(const std::string& bytes) {
  const int fd = open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path_ + ": cannot create temporary file " + temp_ + ": " + Errno());
  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = Errno();
      close(fd);
      throw std::runtime_error(path_ + ": write failed: " + why);
    }
    written += static_cast<size_t>(n);
  }
  if (close(fd) != 0) throw std::runtime_error(path_ + ": close failed: " + Errno());
}

void AtomicOutput::Sync() {
  const int fd = open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path_ + ": temporary file " + temp_ + " is missing: " + Errno());
  const int synced = fsync(fd);
  close(fd);
  if (synced != 0) throw std::runtime_error(path_ + ": fsync failed: " + Errno());
  synced_ = true;
}

void AtomicOutput::Commit() {
  if (!synced_) Sync();
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    throw std::runtime_error(path_ + ": cannot replace the file: " + Errno());
  }
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  AtomicOutput out(path);
  out.Write(bytes);
  out.Commit();
}

std::vector<std::string> RemoveStaleTemporaries(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string prefix = "." + (slash == std::string::npos ? path : path.substr(slash + 1)) + ".tmp-";
  std::vector<std::string> removed;
  DIR* d = opendir(dir.empty() ? "." : dir.c_str());
  if (d == nullptr) return removed;
  while (const dirent* e = readdir(d)) {
    const std::string name = e->d_name;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    // ".<name>.tmp-<pid>-<k>", both decimal, nothing else.
    const std::string rest = name.substr(prefix.size());
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || dash + 1 == rest.size()) continue;
    if (rest.find_first_not_of("0123456789-") != std::string::npos || rest.find('-', dash + 1) != std::string::npos) continue;
    const long pid = std::strtol(rest.substr(0, dash).c_str(), nullptr, 10);
    if (pid <= 0 || pid == static_cast<long>(getpid())) continue;
    if (kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to judge)
    if (unlink((dir + name).c_str()) == 0) removed.push_back(dir + name);
  }
  closedir(d);
  return removed;
}

void InstallInterruptHandlers() { InstallHandlers(); }

void KillChildOnSignal(pid_t pid) {
  InstallHandlers();
  for (int k = 0; k < kChildren; ++k) {
    pid_t expected = 0;
    if (g_children[k].compare_exchange_strong(expected, pid)) return;
  }
}

void ForgetChildOnSignal(pid_t pid) {
  for (int k = 0; k < kChildren; ++k) {
    pid_t expected = pid;
    if (g_children[k].compare_exchange_strong(expected, 0)) return;
  }
}

void TestStopPoint(const char* point) {
  const char* want = std::getenv("THRUSTLUT_TEST_STOP_AT");
  if (want == nullptr || std::strcmp(want, point) != 0) return;
  std::fprintf(stderr, "thrustlut: stopped at test point '%s' (THRUSTLUT_TEST_STOP_AT)\n", point);
  std::fflush(stderr);
  for (;;) pause();
}

}  // namespace thrustlut
