// libav error codes as text, for messages (internal to video/).
#pragma once

extern "C" {
#include <libavutil/error.h>
}

#include <string>

namespace dltsync::internal {

inline std::string AvError(int code) {
  char buffer[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(code, buffer, sizeof buffer);
  return buffer;
}

}  // namespace dltsync::internal
