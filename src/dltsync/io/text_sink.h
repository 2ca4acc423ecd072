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

// A writer's text on its way to a sink: the writer appends to text(), and
// Flush hands it on once it holds kTextPieceBytes (Finish: whatever is left).
class PieceWriter {
 public:
  explicit PieceWriter(const TextSink& sink) : sink_(sink) {}
  std::string& text() { return text_; }
  bool Flush(std::string* error) { return text_.size() < kTextPieceBytes || HandOn(error); }
  bool Finish(std::string* error) { return HandOn(error); }
  size_t handed_on() const { return handed_on_; }  // bytes

 private:
  bool HandOn(std::string* error) {
    if (!sink_(text_, error)) return false;
    handed_on_ += text_.size();
    text_.clear();
    return true;
  }
  const TextSink& sink_;
  std::string text_;
  size_t handed_on_ = 0;
};

inline TextSink CollectInto(std::string* text) {
  return [text](const std::string& piece, std::string*) {
    *text += piece;
    return true;
  };
}

}  // namespace dltsync
