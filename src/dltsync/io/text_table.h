// Comma-separated text read into fields, with the line numbers that error
// messages need. Blank lines are skipped; fields are trimmed of spaces and
// of a trailing '\r' (files written on Windows).
#pragma once

#include <string>
#include <vector>

namespace dltsync {

struct TextRow {
  int line = 0;  // 1-based line number in the file
  std::vector<std::string> fields;
};

// Reads path. Returns false with *error ("PATH: what") if it cannot be read.
bool ReadTextTable(const std::string& path, std::vector<TextRow>* rows, std::string* error);

// Parses a whole field as a finite double; false for text, NaN or infinity.
bool ParseFiniteDouble(const std::string& field, double* value);
bool ParseInt(const std::string& field, int* value);

}  // namespace dltsync
