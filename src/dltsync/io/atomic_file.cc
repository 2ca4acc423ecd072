#include "dltsync/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace dltsync {

AtomicFileWriter::~AtomicFileWriter() { Abandon(); }

void AtomicFileWriter::Abandon() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(temp_.c_str());
    fd_ = -1;
  }
  guard_.Release();
}

bool AtomicFileWriter::Open(const std::string& path, std::string* error) {
  Abandon();
  path_ = path;
  const std::filesystem::path target(path);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
  temp_ = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  fd_ = mkstemp(temp_.data());
  if (fd_ < 0) {
    *error = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  guard_.Add(temp_);  // an interrupt leaves no temporary behind
  return true;
}

bool AtomicFileWriter::Write(const std::string& text, std::string* error) {
  if (fd_ < 0) {
    *error = path_ + ": not open for writing";
    return false;
  }
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = path_ + ": write failed (" + std::strerror(errno) + ")";
      Abandon();
      return false;
    }
    written += static_cast<size_t>(n);
  }
  return true;
}

bool AtomicFileWriter::Commit(std::string* error) {
  if (fd_ < 0) {
    *error = path_ + ": not open for writing";
    return false;
  }
  if (::fsync(fd_) != 0 || ::fchmod(fd_, 0644) != 0) {
    *error = path_ + ": cannot flush (" + std::strerror(errno) + ")";
    Abandon();
    return false;
  }
  ::close(fd_);
  fd_ = -1;
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    *error = path_ + ": cannot rename into place (" + std::strerror(errno) + ")";
    ::unlink(temp_.c_str());
    guard_.Release();
    return false;
  }
  guard_.Release();
  return true;
}

bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error) {
  AtomicFileWriter writer;
  return writer.Open(path, error) && writer.Write(content, error) && writer.Commit(error);
}

SpoolFile::~SpoolFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool SpoolFile::Open(std::string* error) {
  const char* tmpdir = std::getenv("TMPDIR");
  std::string path = std::string(tmpdir && *tmpdir ? tmpdir : "/tmp") + "/dltsync-spool-XXXXXX";
  fd_ = mkstemp(path.data());
  if (fd_ < 0) {
    *error = path + ": cannot create a temporary file (" + std::strerror(errno) + ")";
    return false;
  }
  ::unlink(path.c_str());  // unnamed from now on: closing it frees it
  return true;
}

bool SpoolFile::Write(const std::string& text, std::string* error) {
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + written, text.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = std::string("cannot write a temporary file (") + std::strerror(errno) + ")";
      return false;
    }
    written += static_cast<size_t>(n);
    size_ += static_cast<size_t>(n);
  }
  return true;
}

bool SpoolFile::ReadAt(size_t offset, size_t size, std::string* out, std::string* error) const {
  out->resize(size);
  for (size_t done = 0; done < size;) {
    const ssize_t n = ::pread(fd_, out->data() + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      *error = std::string("cannot read a temporary file (") + (n < 0 ? std::strerror(errno) : "it is shorter") + ")";
      return false;
    }
    done += static_cast<size_t>(n);
  }
  return true;
}

bool SpoolFile::CopyTo(AtomicFileWriter* out, std::string* error) {
  std::string chunk(1 << 20, '\0');
  for (off_t at = 0;;) {
    const ssize_t n = ::pread(fd_, chunk.data(), chunk.size(), at);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = std::string("cannot read a temporary file (") + std::strerror(errno) + ")";
      return false;
    }
    if (n == 0) return true;
    at += n;
    if (!out->Write(chunk.substr(0, static_cast<size_t>(n)), error)) return false;
  }
}

}  // namespace dltsync
