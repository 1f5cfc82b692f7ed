#include "memsnav/core/source.hpp"

namespace memsnav {

PollStatus Source::poll(Frame& out, std::chrono::nanoseconds /*timeout*/) {
  const std::uint64_t before = stats_.frames;
  if (!next(out)) return PollStatus::end;
  if (stats_.frames == before) stamp(out);  // a source that does not number its frames itself
  return PollStatus::frame;
}

SourceStats Source::stats() const { return stats_; }

SourcePosition Source::position() const {
  const RecordingInfo& i = info();
  return SourcePosition{i.file.empty() ? i.device : i.file, 0};
}

}  // namespace memsnav
