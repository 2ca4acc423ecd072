#include "dltsync/io/interrupt_cleanup.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <mutex>

namespace dltsync {
namespace {

constexpr int kSlots = 256;
constexpr int kMaxPath = 4096;

// A slot is free (0), being written (1) or armed (2: file, 3: directory).
struct Slot {
  std::atomic<int> state{0};
  char path[kMaxPath];
};
Slot g_slots[kSlots];
std::mutex g_mutex;  // serialises registration, never taken by the handler

void WriteStderr(const char* text) {
  size_t left = std::strlen(text);
  while (left > 0) {
    const ssize_t n = ::write(STDERR_FILENO, text, left);
    if (n <= 0) return;
    text += n;
    left -= static_cast<size_t>(n);
  }
}

extern "C" void OnInterrupt(int signal_number) {
  int removed = 0;
  for (int pass = 0; pass < 2; ++pass)  // files, then the directories they were in
    for (int i = kSlots - 1; i >= 0; --i) {
      const int state = g_slots[i].state.load();
      if (state == (pass == 0 ? 2 : 3))
        removed += (pass == 0 ? ::unlink(g_slots[i].path) : ::rmdir(g_slots[i].path)) == 0;
    }
  WriteStderr(signal_number == SIGINT ? "\ndltsync: interrupted" : "\ndltsync: terminated by a signal");
  WriteStderr(removed > 0 ? "; removed the files this run had not finished\n" : "; nothing was written\n");
  ::_exit(128 + signal_number);
}

}  // namespace

void InstallInterruptCleanup() {
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&action.sa_mask, s);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &action, nullptr);
  signal(SIGXFSZ, SIG_IGN);
}

int RemoveOnInterrupt(const std::string& path, bool is_directory) {
  if (path.size() >= kMaxPath) return -1;
  std::lock_guard<std::mutex> lock(g_mutex);
  for (int i = 0; i < kSlots; ++i) {
    if (g_slots[i].state.load() != 0) continue;
    g_slots[i].state.store(1);
    std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
    g_slots[i].state.store(is_directory ? 3 : 2);
    return i;
  }
  return -1;
}

void ReleaseOnInterrupt(int handle) {
  if (handle >= 0 && handle < kSlots) g_slots[handle].state.store(0);
}

void InterruptGuard::Add(const std::string& path, bool is_directory) {
  handles_.push_back(RemoveOnInterrupt(path, is_directory));
}

void InterruptGuard::Release() {
  for (int h : handles_) ReleaseOnInterrupt(h);
  handles_.clear();
}

}  // namespace dltsync
