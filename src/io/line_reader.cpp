#include "memsnav/io/line_reader.hpp"

#include <lzma.h>

#include <cerrno>
#include <cstring>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

namespace {
constexpr std::size_t kChunk = 1 << 20;
}

struct LineReader::Xz {
  lzma_stream strm = LZMA_STREAM_INIT;
  std::vector<std::uint8_t> in = std::vector<std::uint8_t>(kChunk);
  bool input_eof = false;
  bool stream_end = false;
  ~Xz() { lzma_end(&strm); }
};

LineReader::LineReader(const std::filesystem::path& path) : name_(path.string()) {
  file_ = std::fopen(name_.c_str(), "rb");
  if (!file_) throw InputError(name_, 0, "", std::string("cannot open: ") + std::strerror(errno));
  if (path.extension() == ".xz") {
    xz_ = std::make_unique<Xz>();
    if (lzma_stream_decoder(&xz_->strm, UINT64_MAX, LZMA_CONCATENATED) != LZMA_OK)
      throw InputError(name_, 0, "", "cannot initialise the xz decoder");
  }
  buf_.resize(2 * kChunk);
}

LineReader::~LineReader() {
  if (file_) std::fclose(file_);
}

bool LineReader::fill() {
  if (eof_) return false;
  // Move the unread tail to the front so a line spanning chunks stays contiguous.
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (buf_.size() - end_ < kChunk) buf_.resize(buf_.size() + kChunk);  // a very long line
  std::size_t got = 0;
  if (!xz_) {
    got = std::fread(buf_.data() + end_, 1, kChunk, file_);
    if (got == 0) {
      if (std::ferror(file_)) throw InputError(name_, line_no_ + 1, "", "read error");
      eof_ = true;
      return false;
    }
  } else {
    auto& s = xz_->strm;
    s.next_out = reinterpret_cast<std::uint8_t*>(buf_.data() + end_);
    s.avail_out = kChunk;
    while (s.avail_out == kChunk && !xz_->stream_end) {
      if (s.avail_in == 0 && !xz_->input_eof) {
        s.next_in = xz_->in.data();
        s.avail_in = std::fread(xz_->in.data(), 1, xz_->in.size(), file_);
        if (s.avail_in == 0) xz_->input_eof = true;
      }
      const lzma_ret r = lzma_code(&s, xz_->input_eof ? LZMA_FINISH : LZMA_RUN);
      if (r == LZMA_STREAM_END) {
        xz_->stream_end = true;
      } else if (r != LZMA_OK) {
        throw InputError(name_, line_no_ + 1, "", "corrupt xz data (lzma error " + std::to_string(r) + ")");
      }
      if (xz_->input_eof && s.avail_out == kChunk && r != LZMA_OK) break;
    }
    got = kChunk - s.avail_out;
    if (got == 0) {
      eof_ = true;
      return false;
    }
  }
  end_ += got;
  return true;
}

bool LineReader::next(std::string_view& line) {
  std::size_t scan = begin_;
  for (;;) {
    const char* start = buf_.data() + scan;
    const void* nl = std::memchr(start, '\n', end_ - scan);
    if (nl) {
      const std::size_t pos = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
      std::size_t len = pos - begin_;
      if (len > 0 && buf_[begin_ + len - 1] == '\r') --len;
      line = std::string_view(buf_.data() + begin_, len);
      begin_ = pos + 1;
      ++line_no_;
      return true;
    }
    const std::size_t consumed = end_ - begin_;
    if (!fill()) {
      if (begin_ == end_) return false;
      // Last line without a trailing newline.
      std::size_t len = end_ - begin_;
      if (len > 0 && buf_[begin_ + len - 1] == '\r') --len;
      line = std::string_view(buf_.data() + begin_, len);
      begin_ = end_;
      ++line_no_;
      return true;
    }
    scan = begin_ + consumed;  // fill() moved data to the front
  }
}

}  // namespace memsnav::io
