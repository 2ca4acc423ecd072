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
#include <vector>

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

// Debian's Chromium, headless, as this machine allows it: no sandbox (root),
// none of its network calls, WebGL in software (SwiftShader), a profile of
// its own in `profile`, and the page's console messages on its stderr.
inline std::string HeadlessChromium(const std::filesystem::path& profile) {
  return "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader "
         "--disable-quic --no-first-run --disable-background-networking --disable-component-update --disable-sync "
         "--enable-logging=stderr --v=0 --user-data-dir=" +
         profile.string();
}

// The page's console messages in Chromium's stderr, of every level (its log
// does not tell them apart), less the GL driver's performance notes.
inline std::vector<std::string> ConsoleMessages(const std::string& log) {
  std::vector<std::string> messages;
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);)
    if (line.find(":CONSOLE") != std::string::npos && line.find("GL Driver Message") == std::string::npos)
      messages.push_back(line);
  return messages;
}

// What report.html's script counted of its 3D view (data-view-pixels on
// <body>, the pixels unlike the background), or -1 where it is absent.
inline long ViewPixels(const std::string& dom) {
  const std::string key = "data-view-pixels=\"";
  const size_t at = dom.find(key);
  return at == std::string::npos ? -1 : std::stol(dom.substr(at + key.size()));
}

}  // namespace dltsync::testing
