#include "dltsync/io/uv_csv.h"

#include <algorithm>
#include <charconv>
#include <cstdio>

#include "dltsync/io/text_table.h"

namespace dltsync {

namespace {

// Where a row's fields are: u, v and the weight (-1: none).
struct UvColumns {
  size_t fields = 0;
  int u = -1, v = -1, weight = -1;
};

// The header's columns.
bool ReadUvHeader(const std::string& path, const UvCsvOptions& options, const TextRow& header_row, UvColumns* columns,
                  std::string* error) {
  const auto& header = header_row.fields;
  const std::vector<std::string> expected = {"frame", "time_s", "marker", "u", "v"};
  if (header.size() < expected.size() || !std::equal(expected.begin(), expected.end(), header.begin())) {
    *error = path + ":" + std::to_string(header_row.line) +
             ": the header must begin frame,time_s,marker,u,v (docs/formats.md)";
    return false;
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  columns->fields = header.size();
  columns->u = column(options.u_column);
  columns->v = column(options.v_column);
  columns->weight = options.weight_column.empty() ? -1 : column(options.weight_column);
  if (columns->u < 0 || columns->v < 0) {
    *error = path + ": no column named " + (columns->u < 0 ? options.u_column : options.v_column);
    return false;
  }
  return true;
}

bool ParseWeight(const std::string& where, const UvCsvOptions& options, const std::string& field, double* weight,
                 std::string* error) {
  if (!ParseFiniteDouble(field, weight) || !(*weight > 0.0 && *weight <= 1.0)) {
    *error = where + options.weight_column + " must be a number in (0, 1], found '" + field +
             "' (a keypoint the detector did not find has no row)";
    return false;
  }
  return true;
}

bool ParseUvRow(const std::string& path, const UvCsvOptions& options, const TextRow& r, const UvColumns& columns,
                DigitisedRow* row, std::string* error) {
  const auto where = path + ":" + std::to_string(r.line) + ": ";
  if (r.fields.size() != columns.fields) {
    *error = where + "expected " + std::to_string(columns.fields) + " fields, found " + std::to_string(r.fields.size());
    return false;
  }
  const int u_col = columns.u, v_col = columns.v;
  if (!ParseInt(r.fields[0], &row->frame) || row->frame < 0) {
    *error = where + "frame must be an integer >= 0, found '" + r.fields[0] + "'";
    return false;
  }
  if (!ParseFiniteDouble(r.fields[1], &row->time_s)) {
    *error = where + "time_s must be a finite number, found '" + r.fields[1] + "'";
    return false;
  }
  row->marker = r.fields[2];
  if (row->marker.empty()) {
    *error = where + "empty marker name";
    return false;
  }
  if (!ParseFiniteDouble(r.fields[u_col], &row->u_px) || !ParseFiniteDouble(r.fields[v_col], &row->v_px)) {
    *error = where + options.u_column + " and " + options.v_column + " must be finite numbers, found '" +
             r.fields[u_col] + "', '" + r.fields[v_col] + "'";
    return false;
  }
  row->weight = 1.0;
  return columns.weight < 0 || ParseWeight(where, options, r.fields[columns.weight], &row->weight, error);
}

}  // namespace

bool ReadUvCsv(const std::string& path, const UvCsvOptions& options, const DigitisedRowSink& sink, std::string* error) {
  bool header_read = false;
  UvColumns columns;
  DigitisedRow row;
  const bool ok = ForEachTextRow(
      path,
      [&](const TextRow& r, std::string* e) {
        if (!header_read) {
          header_read = true;
          return ReadUvHeader(path, options, r, &columns, e);
        }
        return ParseUvRow(path, options, r, columns, &row, e) && sink(row, e);
      },
      error);
  if (ok && !header_read) {
    *error = path + ": empty file; expected the header frame,time_s,marker,u,v";
    return false;
  }
  return ok;
}

bool ReadUvCsv(const std::string& path, const UvCsvOptions& options, std::vector<DigitisedRow>* rows,
               std::string* error) {
  rows->clear();
  return ReadUvCsv(
      path, options,
      [rows](const DigitisedRow& row, std::string*) {
        rows->push_back(row);
        return true;
      },
      error);
}

std::string FormatUvCsv(const std::vector<DigitisedRow>& rows) {
  const bool weighted = std::any_of(rows.begin(), rows.end(), [](const DigitisedRow& r) { return r.weight != 1.0; });
  std::string out = weighted ? "frame,time_s,marker,u,v,weight\n" : "frame,time_s,marker,u,v\n";
  char buffer[128];
  for (const DigitisedRow& r : rows) {
    std::snprintf(buffer, sizeof buffer, "%d,%.9f,", r.frame, r.time_s);
    out += buffer;
    out += r.marker;
    std::snprintf(buffer, sizeof buffer, ",%.4f,%.4f", r.u_px, r.v_px);
    out += buffer;
    if (weighted) std::snprintf(buffer, sizeof buffer, ",%.4f\n", r.weight);
    out += weighted ? buffer : "\n";
  }
  return out;
}

}  // namespace dltsync

namespace dltsync {

namespace {
// x printed with `decimals` (correctly rounded, as printf does) and parsed back.
double AsWritten(double x, int decimals) {
  char text[64];
  const auto printed = std::to_chars(text, text + sizeof text, x, std::chars_format::fixed, decimals);
  double y = x;
  std::from_chars(text, printed.ptr, y);
  return y;
}
}  // namespace

void RoundAsWritten(std::vector<DetectedRow>* rows) {
  for (DetectedRow& d : *rows) {
    d.row.time_s = AsWritten(d.row.time_s, 9);
    d.row.u_px = AsWritten(d.row.u_px, 4);
    d.row.v_px = AsWritten(d.row.v_px, 4);
  }
}

std::string DetectedRowsCsvHeader() { return "frame,time_s,marker,u,v,decision_margin,hamming\n"; }

std::string FormatDetectedRows(const std::vector<DetectedRow>& rows) {
  std::string csv;
  char line[256];
  for (const DetectedRow& d : rows) {
    const DigitisedRow& row = d.row;
    std::snprintf(line, sizeof line, "%d,%.9f,%s,%.4f,%.4f,%.2f,%d\n", row.frame, row.time_s, row.marker.c_str(),
                  row.u_px, row.v_px, d.decision_margin, d.hamming);
    csv += line;
  }
  return csv;
}

}  // namespace dltsync
