// The bytes a libFuzzer target receives, as the file (or directory) that a
// user would hand dltsync: the readers' own entry points take paths, so each
// input is written to a private scratch path first.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace dltsync::fuzz {

// A scratch file of this process (name ends with extension), overwritten
// with each input.
inline std::string WriteInput(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("dltsync_fuzz_" + std::to_string(getpid()) + extension)).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace dltsync::fuzz
