#include "dltsync/io/text_table.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace dltsync {
namespace {
std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}
}  // namespace

bool ReadTextTable(const std::string& path, std::vector<TextRow>* rows, std::string* error) {
  rows->clear();
  return ForEachTextRow(
      path,
      [rows](const TextRow& row, std::string*) {
        rows->push_back(row);
        return true;
      },
      error);
}

bool ForEachTextRow(const std::string& path, const TextRowVisitor& visit, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  std::string line;
  int number = 0;
  TextRow row;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte order mark
    if (Trim(line).empty()) continue;
    row.line = number;
    row.fields.clear();
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, ',')) row.fields.push_back(Trim(field));
    if (!line.empty() && line.back() == ',') row.fields.emplace_back();
    if (!visit(row, error)) return false;
  }
  if (in.bad()) {
    *error = path + ": read error";
    return false;
  }
  return true;
}

bool ParseFiniteDouble(const std::string& field, double* value) {
  if (field.empty()) return false;
  const char* begin = field.data();
  const char* end = begin + field.size();
  if (*begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

bool ParseInt(const std::string& field, int* value) {
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, *value);
  return !field.empty() && ec == std::errc() && ptr == end;
}

}  // namespace dltsync
