#pragma once
// A device-like source replaying a file: a PollingSource (it waits for frames, as serial, IIO and I2C
// sources do), for the checks that refuse offline steps (detector "auto", smoother "rts") on a device.
#include <chrono>
#include <memory>
#include <utility>

#include "memsnav/core/source.hpp"

namespace memsnav::test {

class DeviceReplay final : public PollingSource {
 public:
  explicit DeviceReplay(std::unique_ptr<Source> inner) : inner_(std::move(inner)) {}
  const Layout& layout() const override { return inner_->layout(); }
  const RecordingInfo& info() const override { return inner_->info(); }
  PollStatus poll(Frame& out, std::chrono::nanoseconds) override {
    if (!inner_->next(out)) return PollStatus::end;
    stamp(out);
    return PollStatus::frame;
  }

 private:
  std::unique_ptr<Source> inner_;
};

}  // namespace memsnav::test
