// Where a writer puts an output that may be long (points3d.csv of a
// 20-minute recording is about 100 MB), piece by piece: a file being written
// (AtomicFileWriter::Write) or, for short outputs and tests, a string. The
// sink returns false, with *error set, to stop the writer.
#pragma once

#include <functional>
#include <string>

namespace dltsync {

using TextSink = std::function<bool(const std::string& piece, std::string* error)>;

// Writers hand on their text in pieces of about this many bytes.
constexpr size_t kTextPieceBytes = 1 << 20;

inline TextSink CollectInto(std::string* text) {
  return [text](const std::string& piece, std::string*) {
    *text += piece;
    return true;
  };
}

}  // namespace dltsync
