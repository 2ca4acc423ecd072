// Comma-separated text read into fields, with the line numbers that error
// messages need. Blank lines are skipped; fields are trimmed of spaces and
// of a trailing '\r' (files written on Windows).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace dltsync {

struct TextRow {
  int line = 0;  // 1-based line number in the file
  std::vector<std::string> fields;
};

// Reads path. Returns false with *error ("PATH: what") if it cannot be read.
bool ReadTextTable(const std::string& path, std::vector<TextRow>* rows, std::string* error);
// The same, a row at a time, so that a long file is never whole in memory:
// visit(row, error) for each row in file order; false (and stops) when the
// file cannot be read or visit returns false.
using TextRowVisitor = std::function<bool(const TextRow& row, std::string* error)>;
bool ForEachTextRow(const std::string& path, const TextRowVisitor& visit, std::string* error);

// Parses a whole field as a finite double; false for text, NaN or infinity.
bool ParseFiniteDouble(const std::string& field, double* value);
bool ParseInt(const std::string& field, int* value);

}  // namespace dltsync
