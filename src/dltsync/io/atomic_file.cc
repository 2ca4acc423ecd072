#include "dltsync/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "dltsync/io/interrupt_cleanup.h"

namespace dltsync {

bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error) {
  const std::filesystem::path target(path);
  const std::filesystem::path dir = target.has_parent_path() ? target.parent_path() : ".";
  std::string temp = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = mkstemp(temp.data());
  if (fd < 0) {
    *error = path + ": cannot write (" + std::strerror(errno) + ")";
    return false;
  }
  InterruptGuard guard;  // an interrupt leaves no temporary behind
  guard.Add(temp);
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = path + ": write failed (" + std::strerror(errno) + ")";
      ::close(fd);
      ::unlink(temp.c_str());
      return false;
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::fchmod(fd, 0644) != 0) {
    *error = path + ": cannot flush (" + std::strerror(errno) + ")";
    ::close(fd);
    ::unlink(temp.c_str());
    return false;
  }
  ::close(fd);
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    *error = path + ": cannot rename into place (" + std::strerror(errno) + ")";
    ::unlink(temp.c_str());
    return false;
  }
  return true;
}

}  // namespace dltsync
