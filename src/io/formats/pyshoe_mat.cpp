#include "memsnav/io/formats/pyshoe_mat.hpp"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdint>
#include <vector>
#include <iterator>
#include <fstream>
#include <functional>
#include <mutex>

#include <matio.h>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"

namespace memsnav::io {

namespace {

// matio reports problems through a log function (stderr by default); the reader raises InputError with
// its own message instead, so the library's log is silenced once.
void quiet_log(int /*level*/, char* /*message*/) {}
void init_matio_log() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("memsnav", quiet_log); });
}

struct MatFile {
  mat_t* m = nullptr;
  explicit MatFile(const std::string& path) {
    init_matio_log();
    m = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  }
  ~MatFile() {
    if (m) Mat_Close(m);
  }
  MatFile(const MatFile&) = delete;
  MatFile& operator=(const MatFile&) = delete;
};

struct Var {
  matvar_t* v = nullptr;
  explicit Var(matvar_t* p) : v(p) {}
  ~Var() {
    if (v) Mat_VarFree(v);
  }
  Var(const Var&) = delete;
  Var& operator=(const Var&) = delete;
};

// MATLAB v5 layout: a 128-byte header (endian mark "IM"/"MI" at 126), then data elements, each a tag
// (uint32 type, uint32 byte count; a small element packs both into 4 bytes when the upper half of the
// first word is non-zero) and its data, padded to 8 bytes unless compressed (type 15). libmatio trusts
// the byte count and allocates it before reading: walk the top-level tags first and refuse a count the
// file cannot hold. False when the file has no v5 header at all: libmatio would then read it as MATLAB
// v4, whose variable headers it also trusts (a 1.8 GB allocation from a 1 kB file), so it is not opened.
bool check_v5_elements(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (b.size() < 128 || !((b[126] == 'I' && b[127] == 'M') || (b[126] == 'M' && b[127] == 'I'))) return false;
  const bool little = b[126] == 'I';
  // The version word before the mark: 0x0100 for v5/v7. With any other libmatio does not take the file
  // as v5 and falls back to reading it as v4 (the 1.8 GB allocation above, from a fuzzed 1 kB file).
  if ((little ? (b[124] | b[125] << 8) : (b[125] | b[124] << 8)) != 0x0100) return false;
  const auto u32 = [&](std::size_t at) {
    const std::uint32_t x0 = b[at], x1 = b[at + 1], x2 = b[at + 2], x3 = b[at + 3];
    return little ? (x0 | x1 << 8 | x2 << 16 | x3 << 24) : (x3 | x2 << 8 | x1 << 16 | x0 << 24);
  };
  // The sub-elements of a matrix (array flags, dims, name, data; nested matrices of cells and structs)
  // must lie inside it: libmatio allocates a sub-element's byte count before reading it. libmatio takes
  // the first 16 bytes of a matrix as its array flags whatever their tag says, so a tag there with
  // another size would make this walk and libmatio's disagree on where the name's tag is (a fuzzed file
  // whose first tag claimed 143 bytes hid a name claiming 2.9 GB): the array flags must be a uint32
  // element of 8 bytes, as MATLAB writes them.
  const std::function<void(std::uint64_t, std::uint64_t, int)> check_children = [&](std::uint64_t from,
                                                                                     std::uint64_t end, int depth) {
    if (end > from && (end - from < 16 || u32(static_cast<std::size_t>(from)) != 6 ||
                       u32(static_cast<std::size_t>(from + 4)) != 8))
      throw InputError(path, 0, "data element " + std::to_string(from - 8),
                       "matrix at byte " + std::to_string(from - 8) +
                           " does not start with its array flags (a uint32 element of 8 bytes): a corrupt .mat");
    std::uint64_t p = from;
    while (p + 8 <= end) {
      const std::uint32_t t = u32(static_cast<std::size_t>(p));
      if ((t >> 16) != 0) {
        p += 8;
        continue;
      }
      const std::uint64_t n = u32(static_cast<std::size_t>(p + 4));
      if (p + 8 + n > end)
        throw InputError(path, 0, "data element " + std::to_string(p),
                         "sub-element at byte " + std::to_string(p) + " claims " + std::to_string(n) +
                             " bytes, but its matrix ends " + std::to_string(end - p - 8) +
                             " bytes after it (a truncated or corrupt .mat)");
      if (t == 14 && depth < 16) check_children(p + 8, p + 8 + n, depth + 1);
      p += 8 + (n + 7) / 8 * 8;
    }
  };
  std::size_t at = 128;
  while (at + 8 <= b.size()) {
    const std::uint32_t type = u32(at);
    if ((type >> 16) != 0) {  // small data element: tag and up to 4 bytes of data in 8 bytes
      at += 8;
      continue;
    }
    const std::uint64_t nbytes = u32(at + 4);
    const std::uint64_t padded = type == 15 ? nbytes : (nbytes + 7) / 8 * 8;
    if (at + 8 + padded > b.size() + 7)
      throw InputError(path, 0, "data element " + std::to_string(at), "data element at byte " + std::to_string(at) + " claims " + std::to_string(nbytes) +
                                        " bytes, but the file has " + std::to_string(b.size() - at - 8) +
                                        " after it (a truncated or corrupt .mat)");
    if (type == 14) check_children(at + 8, std::min<std::uint64_t>(at + 8 + nbytes, b.size()), 0);
    at += 8 + padded;
  }
  return true;
}

// An element count for a message: the product of a corrupt header's dims can exceed every integer type.
std::string element_count_text(double elements) {
  if (elements < 9.0e15) return std::to_string(static_cast<long long>(elements));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", elements);
  return buf;
}

// Variable names, each size claim checked against the file first: a corrupt header can claim gigabytes
// that libmatio would allocate before noticing the data is not there. zlib-compressed data (MATLAB v7)
// expands at most ~1030:1, so a claim beyond that of the file's size cannot be real.
std::vector<std::string> variable_names(const std::string& path) {
  if (!check_v5_elements(path)) return {};  // not v5/v7: no PyShoe variables (and libmatio never sees it)
  MatFile f(path);
  std::vector<std::string> names;
  if (!f.m) return names;
  std::error_code ec;
  const auto file_bytes = static_cast<double>(std::filesystem::file_size(path, ec));
  while (matvar_t* v = Mat_VarReadNextInfo(f.m)) {
    Var info(v);
    const std::string name = v->name ? v->name : "";
    double elements = 1.0;
    for (int i = 0; i < v->rank; ++i) elements *= static_cast<double>(v->dims[i]);
    if (!ec && elements * 8.0 > 1100.0 * file_bytes + 65536.0)
      throw InputError(path, 0, name.empty() ? "variable" : name,
                       "claims " + element_count_text(elements) + " elements, more than a file of " +
                           std::to_string(static_cast<long long>(file_bytes)) + " bytes can hold (corrupt header)");
    if (!name.empty()) names.push_back(name);
  }
  return names;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "none" : s;
}

// A real numeric matrix, column-major, as doubles; dims out. nullopt when the variable is absent.
struct Matrix {
  std::size_t rows = 0, cols = 0;
  std::vector<double> data;  // column-major
  double at(std::size_t r, std::size_t c) const { return data[c * rows + r]; }
};

std::optional<Matrix> read_matrix(mat_t* m, const std::string& file, const std::string& name,
                                  const std::vector<std::string>& present) {
  if (std::find(present.begin(), present.end(), name) == present.end()) return std::nullopt;
  Var v(Mat_VarRead(m, name.c_str()));
  if (!v.v || (v.v->data == nullptr && v.v->nbytes > 0))
    throw InputError(file, 0, name, "variable cannot be read (a truncated or corrupt file?)");
  if (v.v->rank != 2 || v.v->isComplex)
    throw InputError(file, 0, name, "expected a real 2-D matrix, rank " + std::to_string(v.v->rank));
  Matrix out;
  out.rows = v.v->dims[0];
  out.cols = v.v->dims[1];
  const std::size_t n = out.rows * out.cols;
  out.data.resize(n);
  if (n > 0 && !v.v->data) throw InputError(file, 0, name, "variable has no data (a truncated file?)");
  switch (v.v->class_type) {
    case MAT_C_DOUBLE:
      std::memcpy(out.data.data(), v.v->data, n * sizeof(double));
      break;
    case MAT_C_SINGLE: {
      const auto* p = static_cast<const float*>(v.v->data);
      for (std::size_t i = 0; i < n; ++i) out.data[i] = static_cast<double>(p[i]);
      break;
    }
    // Integer classes: the stance labels (zv_*_opt) are stored as int64.
    case MAT_C_INT64: {
      const auto* p = static_cast<const std::int64_t*>(v.v->data);
      for (std::size_t i = 0; i < n; ++i) out.data[i] = static_cast<double>(p[i]);
      break;
    }
    case MAT_C_UINT8: {
      const auto* p = static_cast<const std::uint8_t*>(v.v->data);
      for (std::size_t i = 0; i < n; ++i) out.data[i] = static_cast<double>(p[i]);
      break;
    }
    default:
      throw InputError(file, 0, name, "expected a double, single, int64 or uint8 matrix (MATLAB class " +
                                          std::to_string(static_cast<int>(v.v->class_type)) + ")");
  }
  return out;
}

std::string read_text(mat_t* m, const std::string& name, const std::vector<std::string>& present) {
  if (std::find(present.begin(), present.end(), name) == present.end()) return {};
  Var v(Mat_VarRead(m, name.c_str()));
  if (!v.v || v.v->class_type != MAT_C_CHAR || !v.v->data) return {};
  std::size_t n = 1;
  for (int i = 0; i < v.v->rank; ++i) n *= v.v->dims[i];
  std::string s;
  if (v.v->data_size == 1) {
    s.assign(static_cast<const char*>(v.v->data), n);
  } else if (v.v->data_size == 2) {
    const auto* p = static_cast<const std::uint16_t*>(v.v->data);
    for (std::size_t i = 0; i < n; ++i) s += p[i] < 128 ? static_cast<char>(p[i]) : '?';
  }
  return s;
}

// A vector stored as 1 x N or N x 1.
std::vector<double> as_vector(const Matrix& x, const std::string& file, const std::string& name) {
  if (x.rows != 1 && x.cols != 1)
    throw InputError(file, 0, name,
                     "expected a vector, found " + std::to_string(x.rows) + " x " + std::to_string(x.cols));
  return x.data;
}

void check_finite(const Matrix& x, const std::string& file, const std::string& name) {
  for (std::size_t c = 0; c < x.cols; ++c)
    for (std::size_t r = 0; r < x.rows; ++r)
      if (!std::isfinite(x.at(r, c)))
        throw InputError(file, 0, name,
                         "row " + std::to_string(r + 1) + ", column " + std::to_string(c + 1) + " is not a finite number");
}

constexpr const char* kTrialErrorNames[] = {"shoe", "ared", "ared_dup", "mbgtd", "vicon"};

}  // namespace

std::string AxisTransform::text() const {
  std::string s;
  for (int i = 0; i < 3; ++i) {
    if (i) s += ", ";
    if (sign[static_cast<std::size_t>(i)] < 0) s += "-";
    s += static_cast<char>('x' + axis[static_cast<std::size_t>(i)]);
  }
  return s;
}

std::optional<AxisTransform> frd_from_rest(const Eigen::Vector3d& f) {
  const double g = units::kStandardGravity;
  const double n = f.norm();
  if (!(n >= 0.5 * g && n <= 1.5 * g)) return std::nullopt;
  Eigen::Index k = 0;
  f.cwiseAbs().maxCoeff(&k);
  AxisTransform t;
  // Cyclic permutations are rotations: the dominant axis becomes z.
  if (k == 0) t.axis = {1, 2, 0};
  if (k == 1) t.axis = {2, 0, 1};
  if (f[k] > 0.0) t.sign = {1.0, -1.0, -1.0};  // axis points up: 180 deg about x
  return t;
}

bool looks_like_pyshoe_mat(const std::filesystem::path& path) {
  const auto names = variable_names(path.string());
  const auto has = [&](const char* n) { return std::find(names.begin(), names.end(), n) != names.end(); };
  return has("imu") && has("ts");
}

PyShoeTrial read_pyshoe_mat(const std::filesystem::path& path, bool with_imu) {
  PyShoeTrial t;
  t.file = path.string();
  const std::string& file = t.file;
  if (!check_v5_elements(file))
    throw InputError(file, 0, "", "not a MATLAB v5/v7 .mat file (no version 0x0100 and endian mark 'IM' or 'MI' at "
                                  "bytes 124-127; MATLAB v4 files are not read)");
  MatFile f(file);
  if (!f.m) throw InputError(file, 0, "", "not a MATLAB .mat file (libmatio cannot open it)");
  const auto present = variable_names(file);
  const auto need = [&](const std::string& name) {
    auto m = read_matrix(f.m, file, name, present);
    if (!m)
      throw InputError(file, 0, name,
                       "no variable '" + name + "' (variables: " + joined(present) + "; a truncated file?)");
    return *m;
  };
  const Matrix ts = need("ts");
  check_finite(ts, file, "ts");
  t.ts_s = as_vector(ts, file, "ts");
  const std::size_t n = t.ts_s.size();
  if (n == 0) throw InputError(file, 0, "ts", "no samples");
  if (with_imu) {
    const Matrix imu = need("imu");
    if (imu.cols != 6)
      throw InputError(file, 0, "imu", "expected N x 6 (acc x y z, gyro x y z), found " + std::to_string(imu.rows) +
                                           " x " + std::to_string(imu.cols));
    if (imu.rows != n)
      throw InputError(file, 0, "imu", std::to_string(imu.rows) + " rows but ts has " + std::to_string(n) + " samples");
    check_finite(imu, file, "imu");
    t.imu.resize(n);
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t c = 0; c < 6; ++c) t.imu[r][c] = imu.at(r, c);
  }
  if (auto gt = read_matrix(f.m, file, "gt", present)) {
    if (gt->cols != 3 || gt->rows != n)
      throw InputError(file, 0, "gt", "expected " + std::to_string(n) + " x 3, found " + std::to_string(gt->rows) +
                                          " x " + std::to_string(gt->cols));
    check_finite(*gt, file, "gt");
    t.gt_m.resize(n);
    for (std::size_t r = 0; r < n; ++r) t.gt_m[r] = Eigen::Vector3d(gt->at(r, 0), gt->at(r, 1), gt->at(r, 2));
  }
  if (auto e = read_matrix(f.m, file, "trial_error", present)) {
    const auto v = as_vector(*e, file, "trial_error");
    for (std::size_t i = 0; i < v.size() && i < std::size(kTrialErrorNames); ++i)
      t.trial_error_m.emplace_back(kTrialErrorNames[i], v[i]);
  }
  if (auto z = read_matrix(f.m, file, "zv_shoe_opt", present)) {
    const auto v = as_vector(*z, file, "zv_shoe_opt");
    if (v.size() != n)
      throw InputError(file, 0, "zv_shoe_opt", std::to_string(v.size()) + " labels but ts has " + std::to_string(n) + " samples");
    t.zv_shoe_opt.reserve(n);
    for (const double x : v) t.zv_shoe_opt.push_back(x != 0.0);
  }
  t.best_detector = read_text(f.m, "best_detector", present);
  if (auto b = read_matrix(f.m, file, "best_error", present); b && b->data.size() == 1) t.best_error_m = b->data[0];
  return t;
}

PyShoeMatSource::PyShoeMatSource(const std::filesystem::path& path, const SourceOptions& options)
    : trial_(read_pyshoe_mat(path, true)), time_(trial_.file, "ts", options.time) {
  const std::string& file = trial_.file;
  t_ns_.reserve(trial_.ts_s.size());
  for (std::size_t i = 0; i < trial_.ts_s.size(); ++i) t_ns_.push_back(time_.push_value(trial_.ts_s[i], 1e9, i + 1));
  time_.finish();
  // Mean specific force over the first 0.5 s (at least one sample): the trial starts at rest.
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  std::size_t k = 0;
  for (; k < t_ns_.size() && (k == 0 || t_ns_[k] - t_ns_[0] <= 500'000'000); ++k)
    f += Eigen::Vector3d(trial_.imu[k][0], trial_.imu[k][1], trial_.imu[k][2]);
  f /= static_cast<double>(k);
  const auto frd = frd_from_rest(f);
  if (!frd) {
    char b[160];
    std::snprintf(b, sizeof b, "the first 0.5 s average |f| = %.3g m/s^2, not about g: the trial does not start "
                               "at rest, so the sensor's axis convention cannot be read", f.norm());
    throw InputError(file, 0, "imu", b);
  }
  frd_ = *frd;
  for (const char* n : {"acc_x_mps2", "acc_y_mps2", "acc_z_mps2"}) layout_.channels.push_back({n, Unit::mps2});
  for (const char* n : {"gyro_x_radps", "gyro_y_radps", "gyro_z_radps"}) layout_.channels.push_back({n, Unit::radps});
  info_.file = file;
  info_.device = "replay:pyshoe:" + file;
  info_.time_source = "variable ts";
  // No nominal rate: the file has none (200 Hz per its publisher); consumers use the times.
  info_.extra.emplace_back("frame", "FRD = (" + frd_.text() + ") of the sensor");
  for (const auto& [name, v] : trial_.trial_error_m) {
    char b[40];
    std::snprintf(b, sizeof b, "%.6g", v);
    info_.extra.emplace_back("trial_error_" + name + "_m", b);
  }
}

bool PyShoeMatSource::next(Frame& out) {
  if (i_ >= t_ns_.size()) return false;
  const auto& r = trial_.imu[i_];
  const Eigen::Vector3d a = frd_.apply(Eigen::Vector3d(r[0], r[1], r[2]));
  const Eigen::Vector3d w = frd_.apply(Eigen::Vector3d(r[3], r[4], r[5]));
  out.t_ns = t_ns_[i_];
  out.saturated = 0;
  out.value.fill(0.0);
  for (int k = 0; k < 3; ++k) {
    out.value[static_cast<std::size_t>(k)] = a[k];
    out.value[static_cast<std::size_t>(k + 3)] = w[k];
  }
  ++i_;
  stamp(out);
  return true;
}

}  // namespace memsnav::io
