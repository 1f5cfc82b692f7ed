#include "memsnav/io/line_reader.hpp"

#include <fcntl.h>
#include <lzma.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "memsnav/core/error.hpp"

namespace memsnav::io {

namespace {
// Block size of a read: 256 KiB is as fast as 1 MiB (a read(2) per 256 KiB costs nothing beside parsing
// it) and keeps the reader's buffer (two blocks) at 0.5 MiB of a process's memory. The fuzz build
// (fuzz/CMakeLists.txt) makes it small, so inputs of a few KiB cross block boundaries and grow the
// buffer as megabyte files do here.
#ifndef MEMSNAV_LINE_READER_CHUNK
#define MEMSNAV_LINE_READER_CHUNK (1 << 18)
#endif
constexpr std::size_t kChunk = MEMSNAV_LINE_READER_CHUNK;
constexpr std::size_t kXzBlocks = 4;  // decompressed blocks in flight: bounds memory to ~1 MiB

// read(2) that retries on EINTR and fills as much of [p, p+n) as the file has; returns bytes read.
std::size_t read_some(int fd, char* p, std::size_t n) {
  for (;;) {
    const ssize_t got = ::read(fd, p, n);
    if (got >= 0) return static_cast<std::size_t>(got);
    if (errno != EINTR) throw std::runtime_error(std::string("read error: ") + std::strerror(errno));
  }
}
}  // namespace

// Decompresses on its own thread into up to kXzBlocks full blocks; the reader takes them in order.
// Errors (corrupt data, read failure) are handed over in order too, after the blocks before them.
class LineReader::XzStage {
 public:
  XzStage(int fd, const std::string& name) : fd_(fd) {
    if (lzma_stream_decoder(&strm_, UINT64_MAX, LZMA_CONCATENATED) != LZMA_OK)
      throw InputError(name, 0, "", "cannot initialise the xz decoder");
    thread_ = std::thread([this] { run(); });
  }
  ~XzStage() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    space_.notify_all();
    thread_.join();
    lzma_end(&strm_);
  }
  XzStage(const XzStage&) = delete;
  XzStage& operator=(const XzStage&) = delete;

  /// Appends the next decompressed block to `out`; false at the end of the stream. Throws
  /// std::runtime_error with the decoder's message when the stage failed.
  bool take(std::vector<char>& out, std::size_t& end) {
    std::unique_lock lock(mu_);
    data_.wait(lock, [&] { return !full_.empty() || done_; });
    if (full_.empty()) {
      if (!error_.empty()) throw std::runtime_error(error_);
      return false;
    }
    std::vector<char> block = std::move(full_.front());
    full_.pop_front();
    lock.unlock();
    std::memcpy(out.data() + end, block.data(), block.size());
    end += block.size();
    lock.lock();
    free_.push_back(std::move(block));
    lock.unlock();
    space_.notify_one();
    return true;
  }

 private:
  void run() {
    try {
      for (;;) {
        std::vector<char> block;
        {
          std::unique_lock lock(mu_);
          space_.wait(lock, [&] { return stop_ || !free_.empty() || allocated_ < kXzBlocks; });
          if (stop_) return;
          if (!free_.empty()) {
            block = std::move(free_.back());
            free_.pop_back();
          } else {
            ++allocated_;
          }
        }
        block.resize(kChunk);
        block.resize(decode(block.data(), kChunk));
        const bool last = stream_end_ || block.empty();
        {
          std::lock_guard lock(mu_);
          if (!block.empty()) full_.push_back(std::move(block));
          done_ = last;
        }
        data_.notify_one();
        if (last) return;
      }
    } catch (const std::exception& e) {
      {
        std::lock_guard lock(mu_);
        error_ = e.what();
        done_ = true;
      }
      data_.notify_one();
    }
  }

  std::size_t decode(char* out, std::size_t cap) {
    strm_.next_out = reinterpret_cast<std::uint8_t*>(out);
    strm_.avail_out = cap;
    while (strm_.avail_out > 0 && !stream_end_) {
      if (strm_.avail_in == 0 && !input_eof_) {
        strm_.next_in = in_.data();
        strm_.avail_in = read_some(fd_, reinterpret_cast<char*>(in_.data()), in_.size());
        input_eof_ = strm_.avail_in == 0;
      }
      const lzma_ret r = lzma_code(&strm_, input_eof_ ? LZMA_FINISH : LZMA_RUN);
      if (r == LZMA_STREAM_END) stream_end_ = true;
      else if (r != LZMA_OK) throw std::runtime_error("corrupt xz data (lzma error " + std::to_string(r) + ")");
    }
    return cap - strm_.avail_out;
  }

  int fd_;
  lzma_stream strm_ = LZMA_STREAM_INIT;
  std::vector<std::uint8_t> in_ = std::vector<std::uint8_t>(kChunk);
  bool input_eof_ = false;
  bool stream_end_ = false;  // decoder state above: touched by the thread only

  std::mutex mu_;
  std::condition_variable space_, data_;
  std::deque<std::vector<char>> full_;
  std::vector<std::vector<char>> free_;
  std::size_t allocated_ = 0;
  bool stop_ = false, done_ = false;
  std::string error_;
  std::thread thread_;  // last: started after everything it uses exists
};

LineReader::LineReader(const std::filesystem::path& path) : name_(path.string()) {
  fd_ = ::open(name_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw InputError(name_, 0, "", std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw InputError(name_, 0, "", "is a directory");
  }
  try {
    buf_.resize(2 * kChunk);
    if (path.extension() == ".xz") xz_ = std::make_unique<XzStage>(fd_, name_);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

LineReader::~LineReader() {
  xz_.reset();  // joins the decompression thread before its file is closed
  if (fd_ >= 0) ::close(fd_);
}

bool LineReader::fill() {
  if (eof_) return false;
  // Move the unread tail to the front so a line spanning blocks stays contiguous.
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (buf_.size() - end_ < kChunk) buf_.resize(buf_.size() + kChunk);  // a very long line
  const std::size_t before = end_;
  try {
    if (xz_) {
      xz_->take(buf_, end_);
    } else {
      end_ += read_some(fd_, buf_.data() + end_, kChunk);
    }
  } catch (const std::runtime_error& e) {
    throw InputError(name_, line_no_ + 1, "", e.what());
  }
  if (end_ == before) {
    eof_ = true;
    return false;
  }
  return true;
}

bool LineReader::next_slow(std::string_view& line) {
  std::size_t scan = begin_;
  for (;;) {
    const char* start = buf_.data() + scan;
    const void* nl = std::memchr(start, '\n', end_ - scan);
    std::size_t stop = 0;
    if (nl) {
      stop = static_cast<std::size_t>(static_cast<const char*>(nl) - buf_.data());
    } else {
      const std::size_t consumed = end_ - begin_;
      if (fill()) {
        scan = begin_ + consumed;  // fill() moved data to the front
        continue;
      }
      if (begin_ == end_) return false;
      stop = end_;  // last line without a trailing newline
    }
    std::size_t len = stop - begin_;
    if (len > 0 && buf_[begin_ + len - 1] == '\r') --len;
    line = std::string_view(buf_.data() + begin_, len);
    begin_ = stop < end_ ? stop + 1 : end_;
    if (++line_no_ == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // UTF-8 BOM
    return true;
  }
}

}  // namespace memsnav::io
