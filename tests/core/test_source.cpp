// The Source base: a source that does not number its frames gets them numbered by the default poll().
#include <gtest/gtest.h>

#include "memsnav/core/source.hpp"

using namespace memsnav;

namespace {
class Three : public Source {
 public:
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  bool next(Frame& out) override {
    if (n_ == 3) return false;
    out = Frame{};
    out.t_ns = n_++ * 10;
    return true;
  }

 private:
  Layout layout_{{{"x_g", Unit::g}}};
  RecordingInfo info_{"", 0.0, "three", {}, "", 0, ""};
  std::int64_t n_ = 0;
};
}  // namespace

TEST(SourceBase, DefaultPollNumbersFramesAndEnds) {
  Three s;
  Frame f;
  for (std::uint64_t i = 0; i < 3; ++i) {
    ASSERT_EQ(s.poll(f, std::chrono::milliseconds(1)), PollStatus::frame);
    EXPECT_EQ(f.seq, i);
  }
  EXPECT_EQ(s.poll(f, std::chrono::milliseconds(1)), PollStatus::end);
  EXPECT_EQ(s.stats().frames, 3U);
  EXPECT_EQ(s.stats().timeouts, 0U);
  EXPECT_EQ(s.position().file, "three");
  EXPECT_EQ(s.position_line(), 0U);
  EXPECT_EQ(s.time_axis(), nullptr);
}
