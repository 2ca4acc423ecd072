// libav error codes as text, for messages (internal to video/), and the
// libraries' own last error message: FFmpeg's log is kept off the terminal
// (dltsync's one-line errors say what happened) and its last error line is
// added to those errors instead.
#pragma once

extern "C" {
#include <libavutil/error.h>
#include <libavutil/log.h>
}

#include <cstdarg>
#include <string>

namespace dltsync::internal {

inline std::string AvError(int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buffer, sizeof buffer);
  return buffer;
}

// The last error FFmpeg logged on this thread ("" if none since the last call).
inline std::string& LastAvLogError() {
  thread_local std::string last;
  return last;
}

inline void KeepAvLogErrors(void* context, int level, const char* format, va_list args) {
  if (level > AV_LOG_ERROR) return;
  char line[512];
  int print_prefix = 0;
  av_log_format_line2(context, level, format, args, line, sizeof line, &print_prefix);
  std::string text(line);
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  LastAvLogError() = text;
}

// Routes FFmpeg's log to LastAvLogError (call before using libav).
inline void QuietAvLog() { av_log_set_callback(KeepAvLogErrors); }

// AvError(code), with what FFmpeg logged about it if anything.
inline std::string AvErrorWithLog(int code) {
  std::string text = AvError(code);
  std::string& logged = LastAvLogError();
  if (!logged.empty()) text += ": " + logged;
  logged.clear();
  return text;
}

}  // namespace dltsync::internal
