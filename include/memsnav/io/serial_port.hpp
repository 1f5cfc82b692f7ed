#pragma once
// A serial port through Debian's libserialport (8N1, no flow control, raw). Used by the "serial:"
// source and by the simulated microcontroller (bin/memsnav-mcu-sim), so both ends share one way of
// opening, configuring and waiting. Pseudo-terminals (socat's pty pairs) work too: see
// src/io/serial_port.cpp for the two libserialport 0.1.1 limitations this works around.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace memsnav::io {

/// Why open() failed.
enum class SerialOpenError {
  none,
  not_found,          ///< no such file (or a dangling link: the device vanished)
  permission_denied,  ///< EACCES/EPERM (the user is not in the dialout group)
  busy,               ///< EBUSY (another program has the port)
  not_a_tty,          ///< the path is not a terminal device
  other,
};

class SerialPort {
 public:
  SerialPort();
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Open `path` at `baud` (bits/s). On failure returns the reason and fills `message` (with the
  /// library's or the system's text); the port stays closed.
  SerialOpenError open(const std::string& path, int baud, std::string& message);
  void close();
  bool is_open() const;

  /// Wait at most `timeout` for bytes and read up to `n` of them. Returns the count (0: none within
  /// the timeout), or -1 when the device hung up or failed (unplugged, pty closed): close and reopen.
  long read_some(std::uint8_t* buf, std::size_t n, std::chrono::milliseconds timeout);
  /// Write all `n` bytes, waiting at most `timeout`. Returns bytes written, or -1 on a failure.
  long write_all(const std::uint8_t* buf, std::size_t n, std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace memsnav::io
