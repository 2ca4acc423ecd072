// Reading a whole JSON file, with messages that name the file.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace dltsync {

// Returns false with *error = "PATH: why" if the file cannot be opened or is
// not valid JSON (the parser's message says where).
bool ReadJsonFile(const std::string& path, nlohmann::json* json, std::string* error);

}  // namespace dltsync
