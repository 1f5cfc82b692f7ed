// libmatio (MATLAB .mat files) and libiio (IIO devices) are opened when a command first needs them, not
// when memsnav starts. Linked the usual way they were mapped and relocated by every process, with
// their dependencies: libmatio pulls in HDF5 and through it libcurl, GnuTLS, Kerberos, LDAP (about 30
// libraries), libiio libxml2, ICU, Avahi and D-Bus. Their start-up work (GnuTLS and p11-kit
// initialise at load) cost every command about 6 MB of resident memory and part of its start-up time
// (docs/reading.md). Each function below has the signature its header declares (the compiler
// refuses a C function declared twice with different types) and forwards to the library's own,
// looked up in that library (not in the global scope, where it would find itself).
#include <dlfcn.h>
#include <iio.h>
#include <matio.h>

#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>

namespace memsnav::io {
namespace {

class LazyLibrary {
 public:
  LazyLibrary(const char* soname, const char* needed_for) : soname_(soname), needed_for_(needed_for) {}
  /// The library's function `name`; std::runtime_error when the library or the function is missing.
  template <class Fn>
  Fn get(const char* name) {
    std::call_once(once_, [this] {
      handle_ = ::dlopen(soname_, RTLD_NOW | RTLD_LOCAL);
      if (!handle_) error_ = ::dlerror();
    });
    if (!handle_)
      throw std::runtime_error(std::string(needed_for_) + " needs " + soname_ + ", which cannot be loaded: " + error_);
    void* sym = ::dlsym(handle_, name);
    if (!sym) throw std::runtime_error(std::string(soname_) + " has no function " + name);
    Fn f = nullptr;
    std::memcpy(&f, &sym, sizeof f);  // object to function pointer: as POSIX specifies dlsym's result
    return f;
  }

 private:
  const char* soname_;
  const char* needed_for_;
  std::once_flag once_;
  void* handle_ = nullptr;
  std::string error_;
};

LazyLibrary& matio() {
  static LazyLibrary lib(MEMSNAV_MATIO_SONAME, "reading MATLAB .mat files");
  return lib;
}
LazyLibrary& libiio() {
  static LazyLibrary lib(MEMSNAV_LIBIIO_SONAME, "an iio: source");
  return lib;
}

}  // namespace
}  // namespace memsnav::io

// One forwarding function: resolved once (a failed lookup throws and is tried again at the next call).
#define MEMSNAV_LAZY(lib, ret, name, params, args)                                            \
  ret name params {                                                                           \
    static const auto fn = memsnav::io::lib().get<decltype(&::name)>(#name);                  \
    return fn args;                                                                           \
  }

extern "C" {
// The functions src/io/formats/pyshoe_mat.cpp calls.
MEMSNAV_LAZY(matio, int, Mat_LogInitFunc, (const char* prog_name, void (*log_func)(int, char*)), (prog_name, log_func))
MEMSNAV_LAZY(matio, mat_t*, Mat_Open, (const char* matname, int mode), (matname, mode))
MEMSNAV_LAZY(matio, int, Mat_Close, (mat_t * mat), (mat))
MEMSNAV_LAZY(matio, void, Mat_VarFree, (matvar_t * matvar), (matvar))
MEMSNAV_LAZY(matio, matvar_t*, Mat_VarRead, (mat_t * mat, const char* name), (mat, name))
MEMSNAV_LAZY(matio, matvar_t*, Mat_VarReadNextInfo, (mat_t * mat), (mat))

// The functions src/io/devices/iio_libiio.cpp calls.
MEMSNAV_LAZY(libiio, struct iio_context*, iio_create_local_context, (void), ())
MEMSNAV_LAZY(libiio, struct iio_context*, iio_create_context_from_uri, (const char* uri), (uri))
MEMSNAV_LAZY(libiio, void, iio_context_destroy, (struct iio_context * ctx), (ctx))
MEMSNAV_LAZY(libiio, struct iio_device*, iio_context_find_device, (const struct iio_context* ctx, const char* name),
             (ctx, name))
MEMSNAV_LAZY(libiio, struct iio_device*, iio_context_get_device, (const struct iio_context* ctx, unsigned int index),
             (ctx, index))
MEMSNAV_LAZY(libiio, unsigned int, iio_context_get_devices_count, (const struct iio_context* ctx), (ctx))
MEMSNAV_LAZY(libiio, void, iio_strerror, (int err, char* dst, size_t len), (err, dst, len))
MEMSNAV_LAZY(libiio, const char*, iio_device_get_id, (const struct iio_device* dev), (dev))
MEMSNAV_LAZY(libiio, const char*, iio_device_get_name, (const struct iio_device* dev), (dev))
MEMSNAV_LAZY(libiio, bool, iio_device_is_trigger, (const struct iio_device* dev), (dev))
MEMSNAV_LAZY(libiio, int, iio_device_set_trigger, (const struct iio_device* dev, const struct iio_device* trigger),
             (dev, trigger))
MEMSNAV_LAZY(libiio, unsigned int, iio_device_get_channels_count, (const struct iio_device* dev), (dev))
MEMSNAV_LAZY(libiio, struct iio_channel*, iio_device_get_channel, (const struct iio_device* dev, unsigned int index),
             (dev, index))
MEMSNAV_LAZY(libiio, const char*, iio_device_find_attr, (const struct iio_device* dev, const char* name), (dev, name))
MEMSNAV_LAZY(libiio, int, iio_device_attr_read_double, (const struct iio_device* dev, const char* attr, double* val),
             (dev, attr, val))
MEMSNAV_LAZY(libiio, ssize_t, iio_device_attr_write, (const struct iio_device* dev, const char* attr, const char* src),
             (dev, attr, src))
MEMSNAV_LAZY(libiio, int, iio_device_attr_write_double, (const struct iio_device* dev, const char* attr, double val),
             (dev, attr, val))
MEMSNAV_LAZY(libiio, struct iio_buffer*, iio_device_create_buffer,
             (const struct iio_device* dev, size_t samples_count, bool cyclic), (dev, samples_count, cyclic))
MEMSNAV_LAZY(libiio, const char*, iio_channel_get_id, (const struct iio_channel* chn), (chn))
MEMSNAV_LAZY(libiio, long, iio_channel_get_index, (const struct iio_channel* chn), (chn))
MEMSNAV_LAZY(libiio, bool, iio_channel_is_output, (const struct iio_channel* chn), (chn))
MEMSNAV_LAZY(libiio, bool, iio_channel_is_scan_element, (const struct iio_channel* chn), (chn))
MEMSNAV_LAZY(libiio, const char*, iio_channel_find_attr, (const struct iio_channel* chn, const char* name), (chn, name))
MEMSNAV_LAZY(libiio, int, iio_channel_attr_read_double, (const struct iio_channel* chn, const char* attr, double* val),
             (chn, attr, val))
MEMSNAV_LAZY(libiio, int, iio_channel_attr_read_longlong,
             (const struct iio_channel* chn, const char* attr, long long* val), (chn, attr, val))
MEMSNAV_LAZY(libiio, const struct iio_data_format*, iio_channel_get_data_format, (const struct iio_channel* chn), (chn))
MEMSNAV_LAZY(libiio, void, iio_channel_enable, (struct iio_channel * chn), (chn))
MEMSNAV_LAZY(libiio, void, iio_channel_disable, (struct iio_channel * chn), (chn))
MEMSNAV_LAZY(libiio, void, iio_channel_convert, (const struct iio_channel* chn, void* dst, const void* src),
             (chn, dst, src))
MEMSNAV_LAZY(libiio, void, iio_buffer_destroy, (struct iio_buffer * buf), (buf))
MEMSNAV_LAZY(libiio, ssize_t, iio_buffer_refill, (struct iio_buffer * buf), (buf))
MEMSNAV_LAZY(libiio, int, iio_buffer_set_blocking_mode, (struct iio_buffer * buf, bool blocking), (buf, blocking))
MEMSNAV_LAZY(libiio, int, iio_buffer_get_poll_fd, (struct iio_buffer * buf), (buf))
MEMSNAV_LAZY(libiio, void*, iio_buffer_first, (const struct iio_buffer* buf, const struct iio_channel* chn), (buf, chn))
MEMSNAV_LAZY(libiio, void*, iio_buffer_end, (const struct iio_buffer* buf), (buf))
MEMSNAV_LAZY(libiio, ptrdiff_t, iio_buffer_step, (const struct iio_buffer* buf), (buf))
}
