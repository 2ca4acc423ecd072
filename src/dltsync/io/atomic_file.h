// Files written whole or not at all: the content goes to a temporary file in
// the same directory, which is flushed and then renamed over the target, so
// a reader (or a crash) never sees half a file. An interrupt (SIGINT...)
// while writing removes the temporary (interrupt_cleanup.h).
#pragma once

#include <cstdio>
#include <string>

#include "dltsync/io/interrupt_cleanup.h"

namespace dltsync {

bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error);

// The same, streamed: Open, Write as often as needed, then Commit. Until
// Commit succeeds the target is untouched; destroying the writer without a
// Commit (or after a failed Write) removes the temporary.
class AtomicFileWriter {
 public:
  AtomicFileWriter() = default;
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  ~AtomicFileWriter();

  bool Open(const std::string& path, std::string* error);
  bool Write(const std::string& text, std::string* error);
  bool Commit(std::string* error);

 private:
  void Abandon();
  std::string path_, temp_;
  int fd_ = -1;
  InterruptGuard guard_;
};

// Text too long to keep in memory until it can be written where it belongs
// (run's digitised CSVs, written once the whole run has succeeded): an
// unnamed temporary file in $TMPDIR (or /tmp), gone when closed or when the
// process ends, however it ends.
class SpoolFile {
 public:
  SpoolFile() = default;
  SpoolFile(const SpoolFile&) = delete;
  SpoolFile& operator=(const SpoolFile&) = delete;
  ~SpoolFile();

  bool Open(std::string* error);
  bool Write(const std::string& text, std::string* error);
  // Appends everything written so far to out.
  bool CopyTo(AtomicFileWriter* out, std::string* error);
  // Bytes [offset, offset + size) of what was written, in *out.
  bool ReadAt(size_t offset, size_t size, std::string* out, std::string* error) const;
  size_t size() const { return size_; }

 private:
  int fd_ = -1;
  size_t size_ = 0;
};

}  // namespace dltsync
