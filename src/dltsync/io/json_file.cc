#include "dltsync/io/json_file.h"

#include <cerrno>
#include <cstring>
#include <fstream>

namespace dltsync {

bool ReadJsonFile(const std::string& path, nlohmann::json* json, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  try {
    *json = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    *error = path + ": not valid JSON (" + e.what() + ")";
    return false;
  }
  return true;
}

}  // namespace dltsync
