#include "dltsync/io/uv_csv.h"

#include <algorithm>
#include <cstdio>

#include "dltsync/io/text_table.h"

namespace dltsync {

bool ReadUvCsv(const std::string& path, const UvCsvOptions& options, std::vector<DigitisedRow>* rows,
               std::string* error) {
  rows->clear();
  std::vector<TextRow> table;
  if (!ReadTextTable(path, &table, error)) return false;
  if (table.empty()) {
    *error = path + ": empty file; expected the header frame,time_s,marker,u,v";
    return false;
  }
  const auto& header = table.front().fields;
  const std::vector<std::string> expected = {"frame", "time_s", "marker", "u", "v"};
  if (header.size() < expected.size() || !std::equal(expected.begin(), expected.end(), header.begin())) {
    *error = path + ":" + std::to_string(table.front().line) +
             ": the header must begin frame,time_s,marker,u,v (interface.md)";
    return false;
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int u_col = column(options.u_column), v_col = column(options.v_column);
  if (u_col < 0 || v_col < 0) {
    *error = path + ": no column named " + (u_col < 0 ? options.u_column : options.v_column);
    return false;
  }
  for (size_t i = 1; i < table.size(); ++i) {
    const TextRow& r = table[i];
    const auto where = path + ":" + std::to_string(r.line) + ": ";
    if (r.fields.size() != header.size()) {
      *error =
          where + "expected " + std::to_string(header.size()) + " fields, found " + std::to_string(r.fields.size());
      return false;
    }
    DigitisedRow row;
    if (!ParseInt(r.fields[0], &row.frame) || row.frame < 0) {
      *error = where + "frame must be an integer >= 0, found '" + r.fields[0] + "'";
      return false;
    }
    if (!ParseFiniteDouble(r.fields[1], &row.time_s)) {
      *error = where + "time_s must be a finite number, found '" + r.fields[1] + "'";
      return false;
    }
    row.marker = r.fields[2];
    if (row.marker.empty()) {
      *error = where + "empty marker name";
      return false;
    }
    if (!ParseFiniteDouble(r.fields[u_col], &row.u_px) || !ParseFiniteDouble(r.fields[v_col], &row.v_px)) {
      *error = where + options.u_column + " and " + options.v_column + " must be finite numbers, found '" +
               r.fields[u_col] + "', '" + r.fields[v_col] + "'";
      return false;
    }
    rows->push_back(std::move(row));
  }
  return true;
}

std::string FormatUvCsv(const std::vector<DigitisedRow>& rows) {
  std::string out = "frame,time_s,marker,u,v\n";
  char buffer[128];
  for (const DigitisedRow& r : rows) {
    std::snprintf(buffer, sizeof buffer, "%d,%.9f,", r.frame, r.time_s);
    out += buffer;
    out += r.marker;
    std::snprintf(buffer, sizeof buffer, ",%.4f,%.4f\n", r.u_px, r.v_px);
    out += buffer;
  }
  return out;
}

}  // namespace dltsync
