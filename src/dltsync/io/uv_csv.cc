#include "dltsync/io/uv_csv.h"

#include <algorithm>
#include <charconv>
#include <cstdio>

#include "dltsync/io/text_table.h"

namespace dltsync {

namespace {

// The header's columns: where u and v are, and how many fields a row has.
bool ReadUvHeader(const std::string& path, const UvCsvOptions& options, const TextRow& header_row, size_t* fields,
                  int* u_col, int* v_col, std::string* error) {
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
  *fields = header.size();
  *u_col = column(options.u_column);
  *v_col = column(options.v_column);
  if (*u_col < 0 || *v_col < 0) {
    *error = path + ": no column named " + (*u_col < 0 ? options.u_column : options.v_column);
    return false;
  }
  return true;
}

bool ParseUvRow(const std::string& path, const UvCsvOptions& options, const TextRow& r, size_t fields, int u_col,
                int v_col, DigitisedRow* row, std::string* error) {
  const auto where = path + ":" + std::to_string(r.line) + ": ";
  if (r.fields.size() != fields) {
    *error = where + "expected " + std::to_string(fields) + " fields, found " + std::to_string(r.fields.size());
    return false;
  }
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
  return true;
}

}  // namespace

bool ReadUvCsv(const std::string& path, const UvCsvOptions& options, const DigitisedRowSink& sink, std::string* error) {
  bool header_read = false;
  size_t fields = 0;
  int u_col = -1, v_col = -1;
  DigitisedRow row;
  const bool ok = ForEachTextRow(
      path,
      [&](const TextRow& r, std::string* e) {
        if (!header_read) {
          header_read = true;
          return ReadUvHeader(path, options, r, &fields, &u_col, &v_col, e);
        }
        return ParseUvRow(path, options, r, fields, u_col, v_col, &row, e) && sink(row, e);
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
