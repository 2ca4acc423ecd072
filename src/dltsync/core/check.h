// Precondition checks for programming errors (never for bad user input).
//
// DLTSYNC_CHECK(cond) << "message" throws dltsync::CheckError naming file:line
// and the failed condition. Bad input from files is reported through statuses
// and messages instead; see design.md.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dltsync {

class CheckError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace internal {
// Collects the streamed message and throws when destroyed at the end of the
// full expression that created it.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* condition) {
    stream_ << file << ":" << line << ": check failed: " << condition << " ";
  }
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  [[noreturn]] ~CheckFailure() noexcept(false) { throw CheckError(stream_.str()); }
  template <typename T>
  CheckFailure& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};
}  // namespace internal

}  // namespace dltsync

#define DLTSYNC_CHECK(condition) \
  if (condition) {               \
  } else                         \
    ::dltsync::internal::CheckFailure(__FILE__, __LINE__, #condition)
