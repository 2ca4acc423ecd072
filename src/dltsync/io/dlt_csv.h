// DLT coefficient files (interface.md): 11 lines, L1 first, one coefficient
// per line, one comma-separated column per camera, no header; the layout of
// DLTdv and Argus, in dltsync's pixel convention ((0,0) the centre of the
// top-left pixel, v down). The 12- and 16-parameter forms with distortion
// terms are not read yet: such files are refused with a message.
#pragma once

#include <string>
#include <vector>

#include "dltsync/core/dlt_types.h"

namespace dltsync {

bool ReadDltCsv(const std::string& path, std::vector<Dlt>* dlts, std::string* error);
std::string FormatDltCsv(const std::vector<Dlt>& dlts);

}  // namespace dltsync
