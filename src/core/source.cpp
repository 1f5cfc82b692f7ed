#include "memsnav/core/source.hpp"

#include "memsnav/core/time_axis.hpp"

namespace memsnav {

PollStatus Source::poll(Frame& out, std::chrono::nanoseconds /*timeout*/) {
  const std::uint64_t before = stats_.frames;
  if (!next(out)) return PollStatus::end;
  if (stats_.frames == before) stamp(out);  // a source that does not number its frames itself
  return PollStatus::frame;
}

bool PollingSource::next(Frame& out) {
  for (;;) {
    switch (poll(out, std::chrono::seconds(1))) {
      case PollStatus::frame: return true;
      case PollStatus::end: return false;
      case PollStatus::timeout: break;
    }
  }
}

SourceStats Source::stats() const {
  SourceStats s = stats_;
  if (const TimeAxisCheck* t = time_axis()) {
    s.time_gaps = t->gaps().size();
    s.duplicate_times = t->duplicates();
  }
  return s;
}

SourcePosition Source::position() const {
  const RecordingInfo& i = info();
  return SourcePosition{i.file.empty() ? i.device : i.file, 0};
}

}  // namespace memsnav
