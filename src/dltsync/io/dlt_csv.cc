#include "dltsync/io/dlt_csv.h"

#include <cstdio>

#include "dltsync/io/text_table.h"

namespace dltsync {

bool ReadDltCsv(const std::string& path, std::vector<Dlt>* dlts, std::string* error) {
  dlts->clear();
  std::vector<TextRow> table;
  if (!ReadTextTable(path, &table, error)) return false;
  if (table.size() == 12 || table.size() == 16) {
    *error = path + ": " + std::to_string(table.size()) +
             " lines: DLTs with distortion terms are not supported yet; give the 11-parameter DLT";
    return false;
  }
  if (table.size() != 11) {
    *error = path + ": expected 11 lines (L1..L11, one column per camera), found " + std::to_string(table.size());
    return false;
  }
  const size_t cameras = table.front().fields.size();
  dlts->assign(cameras, Dlt{});
  for (int k = 0; k < 11; ++k) {
    const TextRow& r = table[k];
    if (r.fields.size() != cameras) {
      *error = path + ":" + std::to_string(r.line) + ": expected " + std::to_string(cameras) +
               " columns (one per camera) as on line 1, found " + std::to_string(r.fields.size());
      return false;
    }
    for (size_t c = 0; c < cameras; ++c)
      if (!ParseFiniteDouble(r.fields[c], &(*dlts)[c].L[k])) {
        *error = path + ":" + std::to_string(r.line) + ": L" + std::to_string(k + 1) + " of camera " +
                 std::to_string(c + 1) + " must be a finite number, found '" + r.fields[c] + "'";
        return false;
      }
  }
  return true;
}

std::string FormatDltCsv(const std::vector<Dlt>& dlts) {
  std::string out;
  char buffer[64];
  for (int k = 0; k < 11; ++k) {
    for (size_t c = 0; c < dlts.size(); ++c) {
      std::snprintf(buffer, sizeof buffer, "%s%.17g", c ? "," : "", dlts[c].L[k]);
      out += buffer;
    }
    out += "\n";
  }
  return out;
}

}  // namespace dltsync
