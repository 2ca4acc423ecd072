// Files written whole or not at all: the content goes to a temporary file in
// the same directory, which is flushed and then renamed over the target, so
// a reader (or a crash) never sees half a file. An interrupt (SIGINT...)
// while writing removes the temporary (interrupt_cleanup.h).
#pragma once

#include <string>

namespace dltsync {

bool WriteFileAtomically(const std::string& path, const std::string& content, std::string* error);

}  // namespace dltsync
