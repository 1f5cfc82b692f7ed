#pragma once
// The "serial" source: a microcontroller that samples the ADC and streams the memsnav serial line
// protocol v1 (docs/serial-protocol.md, core/serial_protocol.hpp) over a UART / USB-serial link,
// read through libserialport (io/serial_port.hpp).
//   serial:PORT[,baud=N,timeout_ms=T,reconnect_s=S,profile=NAME]
//     baud         line speed, bits/s (default 115200; ignored by pseudo-terminals)
//     timeout_ms   how long to wait for the device's header frame at open, and for a valid frame while
//                  bytes keep arriving (default 3000 ms; then InputError: the stream never syncs)
//     reconnect_s  grace period after a disconnect (unplugged adapter, closed pty): the port is
//                  reopened every 100 ms until then (default 5 s; then InputError: the device vanished)
//     profile      sensor profile of the recording (default: the device's, else SourceOptions::testbed)
// Frame::seq is the device's frame counter (unwrapped to 64 bits), so stats().dropped_frames counts
// frames lost on the line (CRC errors, dropped bytes) and while disconnected. Frame::t_ns is the
// microcontroller's clock (unwrapped) from the first frame delivered.
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "memsnav/core/serial_protocol.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/io/serial_port.hpp"
#include "memsnav/io/sources.hpp"

namespace memsnav::io {

struct SerialSpec {
  std::string port;
  int baud = 115200;
  std::chrono::milliseconds timeout{3000};
  double reconnect_s = 5.0;
  std::string profile;
  bool operator==(const SerialSpec&) const = default;
};

/// Parse the part after "serial:". InputError("serial:REST", 0, key, ...) for bad keys/values.
SerialSpec parse_serial_spec(const std::string& rest);

class SerialSource : public PollingSource {
 public:
  /// Opens the port and waits for the header frame. InputError naming the port when it does not
  /// exist, permission is denied, it is busy, or no header arrives within spec.timeout.
  SerialSource(SerialSpec spec, const SourceOptions& options);
  const Layout& layout() const override { return layout_; }
  const RecordingInfo& info() const override { return info_; }
  // next() (PollingSource) blocks until a frame (a serial stream has no end); errors as poll().
  /// A frame or timeout. Reconnects after a disconnect; InputError when the device stays away longer
  /// than reconnect_s, when bytes arrive but no valid frame for timeout_ms, or when the device's layout
  /// changes mid-stream.
  PollStatus poll(Frame& out, std::chrono::nanoseconds timeout) override;

  /// The decoder's counters (CRC errors, resyncs, bytes skipped, lost frames, ...).
  const serial::DecoderStats& decoder_stats() const { return decoder_.stats(); }
  std::uint64_t disconnects() const { return disconnects_; }
  std::uint64_t reconnects() const { return reconnects_; }
  std::uint64_t overruns() const { return overruns_; }  ///< frames flagged kFlagOverrun by the device
  bool connected() const { return port_.is_open(); }

 private:
  using Clock = std::chrono::steady_clock;
  bool read_message(serial::Message& m, Clock::time_point deadline);
  void open_port();
  bool try_reconnect(Clock::time_point now);
  void lost_connection(Clock::time_point now);
  void set_layout(const serial::DeviceHeader& h, const SourceOptions& options);
  void check_header(const serial::DeviceHeader& h) const;
  void fill(const serial::Message& m, bool before_header, Frame& out);
  std::string where() const { return "serial:" + spec_.port; }

  SerialSpec spec_;
  SerialPort port_;
  serial::StreamDecoder decoder_;
  serial::DeviceHeader header_;
  Layout layout_;
  RecordingInfo info_;
  std::deque<serial::Message> pending_;  ///< samples that came before the header (decoded as unsigned)
  Clock::time_point disconnected_at_{}, last_try_{}, last_valid_{};
  std::uint64_t bytes_at_last_valid_ = 0;
  std::uint64_t disconnects_ = 0, reconnects_ = 0, overruns_ = 0;
  std::string last_open_error_;
  bool have_first_ = false;
  std::int64_t first_t_us_ = 0;
};

/// A parsed "serial:" spec -> SerialSource.
std::unique_ptr<Source> open_serial_source(const SerialSpec& spec, const SourceOptions& options);

}  // namespace memsnav::io
