// What an interrupted run leaves behind: nothing. Files and directories that
// are not finished yet (temporaries, outputs of a run still writing) are
// registered here; if the process gets SIGINT, SIGTERM or SIGHUP before they
// are released, the handler removes them (files first, then directories,
// newest first), says so on stderr and exits with 128 + the signal number.
//
// The handler is async-signal-safe: it walks a fixed table of paths with
// unlink(2), rmdir(2) and write(2) only. Registering and releasing are
// thread-safe.
#pragma once

#include <string>
#include <vector>

namespace dltsync {

// Installs the handler (once, from main). Also ignores SIGXFSZ, so that a
// file-size limit makes write(2) fail with EFBIG (reported like a full disk)
// instead of killing the process.
void InstallInterruptCleanup();

// Registers path for removal on interrupt; returns a handle for
// ReleaseOnInterrupt, or -1 when the table (256 entries) is full.
int RemoveOnInterrupt(const std::string& path, bool is_directory = false);

// The path is finished (or already removed): keep it on interrupt.
void ReleaseOnInterrupt(int handle);

// Registers a set of paths for as long as it lives; Release() keeps them.
class InterruptGuard {
 public:
  InterruptGuard() = default;
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  ~InterruptGuard() { Release(); }
  void Add(const std::string& path, bool is_directory = false);
  void Release();

 private:
  std::vector<int> handles_;
};

}  // namespace dltsync
