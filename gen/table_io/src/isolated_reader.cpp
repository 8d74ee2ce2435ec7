// The isolated reader (LoadOptions::isolate): a child process (fork) loads the image first, under
// a time limit, and reports through a pipe. A crash or an endless loop inside HDF5 then ends only
// the child, and becomes a refusal. Only when the child loaded the table does this process load
// the same bytes the same way (HDF5 is deterministic: the same calls on the same bytes).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "table_loader.hpp"

namespace thrustlut::table_io_internal {
namespace {

// The child's exit statuses besides 0 (loaded): refused (the InputError's text follows on the pipe),
// failed otherwise (another exception's text). Anything else is a crash.
constexpr int kChildRefused = 97;
constexpr int kChildFailed = 98;

// Writes all of `text` to fd, ignoring failures (the reader then sees a shorter message).
void WriteAll(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0 && errno != EINTR) return;
    if (n > 0) done += static_cast<size_t>(n);
  }
}

// The child: load, report on `fd`, _exit (no atexit handlers, no flushing of the parent's streams).
[[noreturn]] void RunChild(int fd, const std::string& path, const LoadOptions& options, const std::string& image,
                           ProbeKind kind) {
  const struct rlimit no_core = {0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  int code = 0;
  try {
    const int version = kind == ProbeKind::kAny ? ReadFileVersion(path, options, &image) : 0;
    const bool set = kind == ProbeKind::kSet || version == kTableSetFormatVersion;
    if (kind == ProbeKind::kFailureSet || version == kFailureSetFormatVersion ||
        version == kCombinationFailureSetFormatVersion) {
      LoadFailureSetFrom(path, options, &image);
    } else if (set) {
      LoadTableSetFrom(path, options, &image);
    } else {
      LoadTableFrom(path, options, &image);
    }
  } catch (const InputError& e) {
    WriteAll(fd, e.what());
    code = kChildRefused;
  } catch (const std::exception& e) {
    WriteAll(fd, e.what());
    code = kChildFailed;
  } catch (...) {
    code = kChildFailed;
  }
  ::_exit(code);
}

// The child's report: what it wrote on `fd` until it closed the pipe, or (*timed_out) until the
// time limit.
std::string ReadReport(int fd, double seconds, bool* timed_out) {
  std::string message;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  *timed_out = false;
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      *timed_out = true;
      break;
    }
    struct pollfd p = {fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child has exited (or closed the pipe)
    if (message.size() < 65536) message.append(buf, static_cast<size_t>(n));
  }
  return message;
}

// Waits for the child and returns its wait status; a child that ran out of time is stopped first.
int ReapChild(pid_t pid, bool timed_out) {
  int status = 0;
  bool reaped = false;
  if (timed_out) {
    // SIGABRT first, so that a sanitizer in the child prints where it was; SIGKILL only if the child
    // is still there after 5 s (never to a pid already reaped, which may be another process's now).
    ::kill(pid, SIGABRT);
    for (int i = 0; i < 50 && !reaped; ++i) {
      reaped = ::waitpid(pid, &status, WNOHANG) == pid;
      if (!reaped) ::usleep(100000);
    }
    if (!reaped) ::kill(pid, SIGKILL);
  }
  while (!reaped && ::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

// Returns when the child loaded the table; otherwise throws what it found, or the refusal its end
// (a time-out, a signal, a foreign exit status) means.
void JudgeChild(const std::string& path, const LoadOptions& options, int status, const std::string& message,
                bool timed_out) {
  if (timed_out) {
    std::ostringstream s;
    s << path << ": HDF5 did not finish reading the file within " << options.isolate_seconds
      << " s in the isolated reader (--untrusted): the file is corrupted or crafted; refused";
    throw InputError(s.str());
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) return;
  if (code == kChildRefused) throw InputError(message);
  if (code == kChildFailed) throw std::runtime_error(message.empty() ? path + ": the isolated reader failed" : message);
  // A signal, or another exit status (a sanitizer's, in an instrumented build).
  const std::string how = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status)) + ", " + ::strsignal(WTERMSIG(status))
                                              : "exit status " + std::to_string(code);
  throw InputError(path + ": reading the file crashed the isolated reader (--untrusted; " + how +
                   "), inside HDF5: the file is corrupted or crafted; refused");
}

}  // namespace

// Both processes read these bytes, never the file again. A table file is about the size of its
// arrays, so the loader's limit applies to the file.
std::string ReadWholeFile(const std::string& path, std::uint64_t limit) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": " + FileReader::kNotHdf5);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path + ": cannot read the file");
  if (static_cast<std::uint64_t>(size) > limit) {
    throw InputError(path + ": the file has " + std::to_string(size) + " bytes, more than the loader's limit of " +
                     std::to_string(limit) + " bytes: raise it with --max-table-bytes (LoadOptions::max_bytes) if the file is trusted");
  }
  std::string bytes(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(bytes.data(), size)) throw InputError(path + ": cannot read the file");
  return bytes;
}

void ProbeInChild(const std::string& path, const LoadOptions& options, const std::string& image, ProbeKind kind) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error(path + ": cannot create a pipe for the isolated reader");
  std::fflush(nullptr);  // nothing buffered twice
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::runtime_error(path + ": cannot fork the isolated reader (" + std::strerror(errno) + ")");
  }
  if (pid == 0) {
    ::close(fds[0]);
    RunChild(fds[1], path, options, image, kind);
  }
  ::close(fds[1]);
  bool timed_out = false;
  const std::string message = ReadReport(fds[0], options.isolate_seconds, &timed_out);
  ::close(fds[0]);
  const int status = ReapChild(pid, timed_out);
  JudgeChild(path, options, status, message, timed_out);
}

}  // namespace thrustlut::table_io_internal
