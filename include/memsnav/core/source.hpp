#pragma once
// The one source interface. Replay of files, the simulator and (later) real devices all deliver Frames
// through it, so `memsnav run`, the pipeline and the estimators never know where data comes from.
#include <string>

#include "memsnav/core/sample.hpp"

namespace memsnav {

class Source {
 public:
  virtual ~Source() = default;
  /// Channel names/units of every Frame this source delivers; valid for the source's lifetime.
  virtual const Layout& layout() const = 0;
  /// Metadata (profile, nominal rate, device).
  virtual const RecordingInfo& info() const = 0;
  /// Fill `out` with the next frame; false at end of data. Implementations throw InputError on bad data.
  virtual bool next(Frame& out) = 0;
};

}  // namespace memsnav
