// libserialport behind io::SerialPort.
//
// Two limitations of libserialport 0.1.1 (Debian 12) are worked around here so that the same code
// path serves real UARTs / USB-serial adapters and the pseudo-terminals the tests (and socat users)
// connect to:
//  1. sp_get_port_by_name() looks up device details at /sys/class/tty/<name without "/dev/"> and
//     refuses a name it cannot find there, which is every pseudo-terminal (/dev/pts/N). A real device
//     is therefore named by its canonical path (/dev/ttyUSB0 behind /dev/serial/by-id/...); a
//     symbolic link to anything else (socat's link=PATH) is spelled "/dev/../../../PATH": open()
//     resolves that to PATH, and the sysfs lookup lands on PATH itself, which is a link, as it wants.
//  2. sp_open() reads the modem lines with ioctl(TIOCMGET), which a pseudo-terminal does not have
//     (ENOTTY), so it fails. ioctl() is interposed below: for the TIOCM* requests only, on a
//     pseudo-terminal slave only, and only after the real call failed with ENOTTY, it reports "no
//     modem lines" (all 0) instead of the failure. Every other call goes straight to the C library.
//     (Upstream declined pty support in libserialport PR #4; a later release may make this moot.)
#include "memsnav/io/serial_port.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdarg>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace {

using RealIoctl = int (*)(int, unsigned long, ...);

RealIoctl real_ioctl() {
  static const RealIoctl fn = [] {
    void* sym = dlsym(RTLD_NEXT, "ioctl");
    RealIoctl f = nullptr;
    std::memcpy(&f, &sym, sizeof f);
    return f;
  }();
  return fn;
}

bool is_pty_slave(int fd) {
  struct stat st {};
  if (fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  const unsigned maj = major(st.st_rdev);
  return maj >= 136 && maj <= 143;  // UNIX98 pty slaves (Documentation/admin-guide/devices.txt)
}

}  // namespace

extern "C" int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);  // what the C library's own wrapper does
  va_end(ap);
  const RealIoctl real = real_ioctl();
  if (real == nullptr) {
    errno = ENOSYS;
    return -1;
  }
  const int r = real(fd, request, arg);
  if (r < 0 && errno == ENOTTY &&
      (request == TIOCMGET || request == TIOCMSET || request == TIOCMBIS || request == TIOCMBIC) &&
      is_pty_slave(fd)) {
    if (request == TIOCMGET && arg != nullptr) *static_cast<int*>(arg) = 0;
    return 0;
  }
  return r;
}

namespace memsnav::io {

namespace {
namespace fs = std::filesystem;

// The name libserialport accepts for `path` (see the file comment), or "" when there is none.
std::string libserialport_name(const std::string& path) {
  char resolved[PATH_MAX];
  if (realpath(path.c_str(), resolved) == nullptr) return "";
  const std::string real = resolved;
  if (real.rfind("/dev/", 0) == 0) {
    const std::string sys = "/sys/class/tty/" + real.substr(5);
    char target[PATH_MAX];
    if (readlink(sys.c_str(), target, sizeof target) > 0) return real;
  }
  std::error_code ec;
  if (!fs::is_symlink(path, ec)) return "";
  const std::string abs = fs::absolute(path, ec).string();
  if (ec || abs.empty() || abs[0] != '/') return "";
  return "/dev/../../.." + abs;
}

SerialOpenError from_errno(int e) {
  switch (e) {
    case ENOENT:
    case ENODEV:
    case ENXIO: return SerialOpenError::not_found;
    case EACCES:
    case EPERM: return SerialOpenError::permission_denied;
    case EBUSY: return SerialOpenError::busy;
    case ENOTTY: return SerialOpenError::not_a_tty;
    default: return SerialOpenError::other;
  }
}
}  // namespace

struct SerialPort::Impl {
  sp_port* port = nullptr;
  sp_event_set* events = nullptr;
  int fd = -1;
};

SerialPort::SerialPort() : impl_(std::make_unique<Impl>()) {}
SerialPort::~SerialPort() { close(); }

bool SerialPort::is_open() const { return impl_->port != nullptr; }

void SerialPort::close() {
  if (impl_->events) sp_free_event_set(impl_->events);
  if (impl_->port) {
    sp_close(impl_->port);
    sp_free_port(impl_->port);
  }
  *impl_ = Impl{};
}

SerialOpenError SerialPort::open(const std::string& path, int baud, std::string& message) {
  close();
  // Check existence and access first: libserialport's messages for these are generic.
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    message = std::strerror(errno);
    return from_errno(errno);
  }
  if (!S_ISCHR(st.st_mode)) {
    message = "not a character device (a serial port is /dev/ttyUSB0, /dev/ttyACM0, /dev/serial0, ...)";
    return SerialOpenError::not_a_tty;
  }
  if (access(path.c_str(), R_OK | W_OK) != 0) {
    message = std::strerror(errno);
    return from_errno(errno);
  }
  const std::string name = libserialport_name(path);
  if (name.empty()) {
    message = "libserialport cannot name this device (a pseudo-terminal must be given as a symbolic link, "
              "e.g. socat's link=PATH)";
    return SerialOpenError::not_a_tty;
  }
  sp_port* p = nullptr;
  if (sp_get_port_by_name(name.c_str(), &p) != SP_OK) {
    message = sp_last_error_message();
    return from_errno(sp_last_error_code());
  }
  if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
    const int e = sp_last_error_code();
    char* m = sp_last_error_message();
    message = m ? m : "sp_open failed";
    sp_free_error_message(m);
    sp_free_port(p);
    return from_errno(e);
  }
  impl_->port = p;
  const bool configured = sp_set_baudrate(p, baud) == SP_OK && sp_set_bits(p, 8) == SP_OK &&
                          sp_set_parity(p, SP_PARITY_NONE) == SP_OK && sp_set_stopbits(p, 1) == SP_OK &&
                          sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE) == SP_OK;
  if (!configured) {
    char* m = sp_last_error_message();
    message = std::string("cannot set ") + std::to_string(baud) + " baud 8N1: " + (m ? m : "");
    sp_free_error_message(m);
    close();
    return SerialOpenError::other;
  }
  sp_new_event_set(&impl_->events);
  sp_add_port_events(impl_->events, p, static_cast<sp_event>(SP_EVENT_RX_READY | SP_EVENT_ERROR));
  sp_get_port_handle(p, &impl_->fd);
  return SerialOpenError::none;
}

long SerialPort::read_some(std::uint8_t* buf, std::size_t n, std::chrono::milliseconds timeout) {
  if (!impl_->port) return -1;
  // libserialport takes a timeout of 0 as "wait forever": a zero timeout only reads what is there.
  const auto ms = static_cast<unsigned>(std::max<long long>(0, timeout.count()));
  if (ms > 0 && sp_wait(impl_->events, ms) != SP_OK) return -1;
  const int got = sp_nonblocking_read(impl_->port, buf, n);
  if (got < 0) return -1;
  if (got > 0) return got;
  // Nothing read: a quiet line, or a hang-up (unplugged adapter, closed pty master).
  pollfd pfd{impl_->fd, POLLIN, 0};
  if (::poll(&pfd, 1, 0) > 0 && (pfd.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) return -1;
  return 0;
}

long SerialPort::write_all(const std::uint8_t* buf, std::size_t n, std::chrono::milliseconds timeout) {
  if (!impl_->port) return -1;
  const auto ms = static_cast<unsigned>(std::max<long long>(1, timeout.count()));  // 0 would be forever
  const int w = sp_blocking_write(impl_->port, buf, n, ms);
  return w < 0 ? -1 : w;
}

}  // namespace memsnav::io
