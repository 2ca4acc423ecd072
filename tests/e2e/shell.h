// What the end-to-end tests share: running a command line as a user would
// (its exit status, its output to files), and reading back what it wrote.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace dltsync::testing {

// The command's exit status (-1 if it did not exit); its stdout to out, its
// stderr to err, or to out as well when err is empty.
inline int Shell(const std::string& cmd, const std::filesystem::path& out, const std::filesystem::path& err = {}) {
  const std::string errors = err.empty() ? " 2>&1" : " 2> " + err.string();
  const int raw = std::system((cmd + " > " + out.string() + errors).c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

inline std::string ReadText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline nlohmann::json ReadJson(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

}  // namespace dltsync::testing
