#pragma once
// Streaming line reader for plain and xz-compressed text (".xz" suffix -> liblzma). Constant memory:
// plain files are read in 256 KiB blocks; xz files are decompressed by a thread of their own into a
// small bounded queue of blocks, so decompression overlaps with parsing. The returned view is valid
// until the next call. A UTF-8 byte-order mark at the start of the file is skipped.
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace memsnav::io {

class LineReader {
 public:
  /// Opens `path` (throws InputError naming the file if it cannot be opened or is a directory).
  explicit LineReader(const std::filesystem::path& path);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// Next line without its end-of-line ("\n" or "\r\n"); false at end of file.
  bool next(std::string_view& line) {
    // Inline for the common case (the line is complete in the buffer): lines are short and many.
    const void* nl = line_no_ > 0 ? std::memchr(buf_.data() + begin_, '\n', end_ - begin_) : nullptr;
    if (!nl) return next_slow(line);
    const std::size_t stop = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
    std::size_t len = stop - begin_;
    if (len > 0 && buf_[stop - 1] == '\r') --len;
    line = std::string_view(buf_.data() + begin_, len);
    begin_ = stop + 1;
    ++line_no_;
    return true;
  }
  /// 1-based number of the line last returned by next().
  std::size_t line_number() const { return line_no_; }
  /// The path as given, for error messages.
  const std::string& name() const { return name_; }

 private:
  bool next_slow(std::string_view& line);  // refills the buffer; handles the first and the last line
  bool fill();                             // append more bytes to buf_; false at EOF
  std::string name_;
  int fd_ = -1;
  class XzStage;
  std::unique_ptr<XzStage> xz_;
  std::vector<char> buf_;
  std::size_t begin_ = 0;  // start of unread data in buf_
  std::size_t end_ = 0;    // end of valid data in buf_
  bool eof_ = false;
  std::size_t line_no_ = 0;
};

}  // namespace memsnav::io
