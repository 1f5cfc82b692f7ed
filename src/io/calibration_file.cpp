// Calibration records as YAML and the versioned, never-overwriting store (docs/calibration-basic.md).
#include "memsnav/io/calibration_file.hpp"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

#include "memsnav/core/error.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/parse.hpp"
#include "yaml_util.hpp"

namespace memsnav::io {
namespace fs = std::filesystem;

namespace {

bool valid_token(const std::string& s, bool allow_dot) {
  if (s.empty() || s == "." || s == ".." || s.front() == '.') return false;
  return std::all_of(s.begin(), s.end(), [&](char ch) {
    return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' ||
           ch == '-' || (allow_dot && ch == '.');
  });
}

bool valid_param_name(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char ch) {
    return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_' || ch == '.';
  });
}

std::string iso8601(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

/// "2026-12-13T12:34:56Z" -> "20261213T123456Z"; empty when malformed.
std::string compact_stamp(const std::string& iso) {
  if (iso.size() != 20 || iso[4] != '-' || iso[7] != '-' || iso[10] != 'T' || iso[13] != ':' || iso[16] != ':' ||
      iso[19] != 'Z')
    return {};
  std::string out;
  for (std::size_t i = 0; i < 19; ++i) {
    const char ch = iso[i];
    if (i == 4 || i == 7 || i == 13 || i == 16) continue;
    if (i == 10) {
      out += 'T';
      continue;
    }
    if (ch < '0' || ch > '9') return {};
    out += ch;
  }
  return out + "Z";
}

void validate_record(const CalibrationRecord& r, const std::string& where) {
  if (!valid_token(r.sensor_serial, true))
    throw InputError(where, 0, "sensor_serial", "must be non-empty [A-Za-z0-9._-], not starting with '.' (got '" + r.sensor_serial + "')");
  if (!valid_token(r.method, false))
    throw InputError(where, 0, "method", "must be non-empty [A-Za-z0-9_-] (got '" + r.method + "')");
  if (!r.created_utc.empty() && compact_stamp(r.created_utc).empty())
    throw InputError(where, 0, "created_utc", "must be ISO-8601 UTC 'YYYY-mm-ddTHH:MM:SSZ' (got '" + r.created_utc + "')");
  std::set<std::string> names;
  for (const auto& [k, v] : r.parameters) {
    if (!valid_param_name(k)) throw InputError(where, 0, "parameters." + k, "parameter names are [A-Za-z0-9_.]");
    if (!names.insert(k).second) throw InputError(where, 0, "parameters." + k, "duplicate parameter");
    if (!std::isfinite(v)) throw InputError(where, 0, "parameters." + k, "value is not finite");
  }
  for (const auto& [k, m] : r.matrices) {
    if (!valid_param_name(k)) throw InputError(where, 0, "matrices." + k, "matrix names are [A-Za-z0-9_.]");
    if (!m.allFinite()) throw InputError(where, 0, "matrices." + k, "matrix has non-finite entries");
  }
}

}  // namespace

std::optional<double> CalibrationRecord::parameter(const std::string& name) const {
  for (const auto& [k, v] : parameters)
    if (k == name) return v;
  return std::nullopt;
}

std::string now_utc_iso8601() { return iso8601(std::time(nullptr)); }

SourceRecording describe_source(const fs::path& path, const std::string& role) {
  std::error_code ec;
  SourceRecording s;
  s.role = role;
  // A folder (legacy layout) or a generated source ("sim:SCENARIO") is recorded by its name only.
  if (fs::is_directory(path, ec) || (!fs::exists(path, ec) && path.string().find(':') != std::string::npos)) {
    s.path = fs::is_directory(path, ec) ? fs::absolute(path, ec).string() : path.string();
    return s;
  }
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string(), 0, "", "source recording not found");
  s.path = fs::absolute(path, ec).string();
  if (ec) s.path = path.string();
  s.size_bytes = fs::file_size(path, ec);
  const auto ft = fs::last_write_time(path, ec);
  if (!ec) {
    const auto sys = std::chrono::file_clock::to_sys(ft);
    s.mtime_utc = iso8601(std::chrono::system_clock::to_time_t(
        std::chrono::time_point_cast<std::chrono::system_clock::duration>(sys)));
  }
  s.role = role;
  return s;
}

std::string to_yaml(const CalibrationRecord& rec) {
  validate_record(rec, "<calibration>");
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Comment("memsnav calibration record; format: docs/calibration-basic.md");
  e << YAML::BeginMap;
  e << YAML::Key << "format_version" << YAML::Value << rec.format_version;
  e << YAML::Key << "sensor_serial" << YAML::Value << rec.sensor_serial;
  e << YAML::Key << "profile" << YAML::Value << rec.profile;
  e << YAML::Key << "created_utc" << YAML::Value << rec.created_utc;
  e << YAML::Key << "method" << YAML::Value << rec.method;
  e << YAML::Key << "sources" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : rec.sources) {
    e << YAML::BeginMap << YAML::Key << "path" << YAML::Value << s.path << YAML::Key << "size_bytes" << YAML::Value
      << static_cast<unsigned long long>(s.size_bytes) << YAML::Key << "mtime_utc" << YAML::Value << s.mtime_utc
      << YAML::Key << "role" << YAML::Value << s.role << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "parameters" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, v] : rec.parameters) e << YAML::Key << k << YAML::Value << v;
  e << YAML::EndMap;
  e << YAML::Key << "matrices" << YAML::Value << YAML::BeginMap;
  for (const auto& [k, m] : rec.matrices) {
    e << YAML::Key << k << YAML::Value << YAML::BeginMap << YAML::Key << "rows" << YAML::Value
      << static_cast<long long>(m.rows()) << YAML::Key << "cols" << YAML::Value << static_cast<long long>(m.cols())
      << YAML::Key << "data" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) e << m(i, j);  // row-major
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndMap;
  e << YAML::Key << "notes" << YAML::Value << YAML::BeginSeq;
  for (const auto& n : rec.notes) e << n;
  e << YAML::EndSeq;
  e << YAML::EndMap;
  if (!e.good()) throw std::runtime_error("calibration YAML emitter: " + e.GetLastError());
  return std::string(e.c_str()) + "\n";
}

CalibrationRecord parse_calibration(const std::string& yaml_text, const std::string& file) {
  check_utf8(yaml_text, file);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& ex) {
    throw InputError(file, ex.mark.line >= 0 ? static_cast<std::size_t>(ex.mark.line) + 1 : 0, "",
                     "YAML syntax error: " + ex.msg);
  }
  const auto fail = [&](const YAML::Node& n, const std::string& key, const std::string& msg) {
    throw InputError(file, line_of(n), key, msg);
  };
  if (!root.IsMap()) fail(root, "", "a calibration record must be a YAML mapping");
  const auto scalar = [&](const YAML::Node& n, const std::string& key) -> std::string {
    if (!n.IsScalar()) fail(n, key, "expected a scalar");
    return n.Scalar();
  };
  CalibrationRecord r;
  std::set<std::string> seen;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string k = it->first.Scalar();
    const YAML::Node v = it->second;
    if (!seen.insert(k).second) fail(it->first, k, "duplicate key");
    if (k == "format_version") {
      const long long fv = parse_integer(scalar(v, k), file, line_of(v), k);
      if (fv != CalibrationRecord::kFormatVersion) fail(v, k, "unsupported format_version (this build reads 1)");
      r.format_version = static_cast<int>(fv);
    } else if (k == "sensor_serial") {
      r.sensor_serial = scalar(v, k);
    } else if (k == "profile") {
      r.profile = v.IsNull() ? "" : scalar(v, k);
    } else if (k == "created_utc") {
      r.created_utc = scalar(v, k);
      if (compact_stamp(r.created_utc).empty()) fail(v, k, "must be ISO-8601 UTC 'YYYY-mm-ddTHH:MM:SSZ'");
    } else if (k == "method") {
      r.method = scalar(v, k);
    } else if (k == "sources") {
      if (!v.IsSequence() && !v.IsNull()) fail(v, k, "expected a list");
      for (std::size_t i = 0; v.IsSequence() && i < v.size(); ++i) {
        const std::string p = k + "[" + std::to_string(i) + "]";
        const YAML::Node s = v[i];
        if (!s.IsMap()) fail(s, p, "expected {path, size_bytes, mtime_utc, role}");
        SourceRecording src;
        for (auto jt = s.begin(); jt != s.end(); ++jt) {
          const std::string sk = jt->first.Scalar();
          const std::string sp = p + "." + sk;
          if (sk == "path") src.path = scalar(jt->second, sp);
          else if (sk == "size_bytes") {
            const long long z = parse_integer(scalar(jt->second, sp), file, line_of(jt->second), sp);
            if (z < 0) fail(jt->second, sp, "must be >= 0");
            src.size_bytes = static_cast<std::uintmax_t>(z);
          } else if (sk == "mtime_utc") src.mtime_utc = jt->second.IsNull() ? "" : scalar(jt->second, sp);
          else if (sk == "role") src.role = jt->second.IsNull() ? "" : scalar(jt->second, sp);
          else fail(jt->second, sp, "unknown key (allowed: path, size_bytes, mtime_utc, role)");
        }
        if (src.path.empty()) fail(s, p + ".path", "missing required key");
        r.sources.push_back(src);
      }
    } else if (k == "parameters") {
      if (!v.IsMap() && !v.IsNull()) fail(v, k, "expected a mapping name: value");
      std::set<std::string> names;
      for (auto jt = v.begin(); v.IsMap() && jt != v.end(); ++jt) {
        const std::string pk = jt->first.Scalar();
        if (!names.insert(pk).second) fail(jt->first, k + "." + pk, "duplicate parameter");
        r.parameters.emplace_back(pk, parse_double(scalar(jt->second, k + "." + pk), file, line_of(jt->second), k + "." + pk));
      }
    } else if (k == "matrices") {
      if (!v.IsMap() && !v.IsNull()) fail(v, k, "expected a mapping name: {rows, cols, data}");
      for (auto jt = v.begin(); v.IsMap() && jt != v.end(); ++jt) {
        const std::string mk = k + "." + jt->first.Scalar();
        const YAML::Node m = jt->second;
        if (!m.IsMap() || !m["rows"] || !m["cols"] || !m["data"]) fail(m, mk, "expected {rows, cols, data}");
        const long long rows = parse_integer(scalar(m["rows"], mk + ".rows"), file, line_of(m["rows"]), mk + ".rows");
        const long long cols = parse_integer(scalar(m["cols"], mk + ".cols"), file, line_of(m["cols"]), mk + ".cols");
        if (rows < 0 || cols < 0 || rows > 100000 || cols > 100000) fail(m, mk, "bad matrix size");
        const YAML::Node d = m["data"];
        if (!d.IsSequence() || static_cast<long long>(d.size()) != rows * cols)
          fail(d, mk + ".data", "expected a list of rows*cols = " + std::to_string(rows * cols) + " numbers");
        Eigen::MatrixXd mat(rows, cols);
        std::size_t q = 0;
        for (Eigen::Index i = 0; i < rows; ++i)
          for (Eigen::Index j = 0; j < cols; ++j, ++q)
            mat(i, j) = parse_double(scalar(d[q], mk + ".data"), file, line_of(d[q]), mk + ".data");
        r.matrices[jt->first.Scalar()] = mat;
      }
    } else if (k == "notes") {
      if (!v.IsSequence() && !v.IsNull()) fail(v, k, "expected a list of strings");
      for (std::size_t i = 0; v.IsSequence() && i < v.size(); ++i) r.notes.push_back(scalar(v[i], k));
    } else {
      fail(it->first, k, "unknown key (see docs/calibration-basic.md)");
    }
  }
  for (const char* req : {"format_version", "sensor_serial", "created_utc", "method", "parameters"})
    if (!seen.count(req)) fail(root, req, "missing required key");
  validate_record(r, file);
  return r;
}

CalibrationRecord read_calibration(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "cannot open calibration file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_calibration(ss.str(), path.string());
}

void write_calibration(const fs::path& path, const CalibrationRecord& rec) { write_file_atomic(path, to_yaml(rec)); }

CalibrationStore::CalibrationStore(fs::path root) : root_(std::move(root)) {}

fs::path CalibrationStore::path_of(const std::string& id) const {
  const auto slash = id.find('/');
  if (slash == std::string::npos || id.find('/', slash + 1) != std::string::npos ||
      !valid_token(id.substr(0, slash), true) || !valid_token(id.substr(slash + 1), true))
    throw InputError(root_.string(), 0, "id", "bad calibration id '" + id + "' (expected <serial>/<stamp>_<method>)");
  return root_ / id.substr(0, slash) / (id.substr(slash + 1) + ".yaml");
}

std::string CalibrationStore::save(const CalibrationRecord& in) {
  CalibrationRecord rec = in;
  if (rec.created_utc.empty()) rec.created_utc = now_utc_iso8601();
  validate_record(rec, root_.string());
  const std::string text = to_yaml(rec);
  const fs::path dir = root_ / rec.sensor_serial;
  fs::create_directories(dir);
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = dir / (".part-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  write_file_atomic(tmp, text);  // complete and fsynced before it gets its final name
  const std::string base = compact_stamp(rec.created_utc) + "_" + rec.method;
  for (int n = 1; n < 10000; ++n) {
    const std::string stem = n == 1 ? base : base + "_" + std::to_string(n);
    std::error_code ec;
    // A hard link fails when the name exists: an atomic "create, never overwrite".
    fs::create_hard_link(tmp, dir / (stem + ".yaml"), ec);
    if (!ec) {
      fs::remove(tmp, ec);
      return rec.sensor_serial + "/" + stem;
    }
    if (ec != std::errc::file_exists) {
      fs::remove(tmp, ec);
      throw std::runtime_error("calibration store: cannot create " + (dir / (stem + ".yaml")).string() + ": " + ec.message());
    }
  }
  std::error_code ec;
  fs::remove(tmp, ec);
  throw std::runtime_error("calibration store: too many records in one second for " + base);
}

std::vector<std::string> CalibrationStore::list(const std::string& serial) const {
  std::vector<std::pair<std::string, std::string>> found;  // (stem, serial)
  std::error_code ec;
  if (!fs::is_directory(root_, ec)) return {};
  for (const auto& d : fs::directory_iterator(root_, ec)) {
    if (!d.is_directory()) continue;
    const std::string s = d.path().filename().string();
    if (!valid_token(s, true) || (!serial.empty() && s != serial)) continue;
    for (const auto& f : fs::directory_iterator(d.path(), ec)) {
      const std::string name = f.path().filename().string();
      if (f.is_regular_file() && name.front() != '.' && f.path().extension() == ".yaml")
        found.emplace_back(f.path().stem().string(), s);
    }
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> ids;
  for (const auto& [stem, s] : found) ids.push_back(s + "/" + stem);
  return ids;
}

std::optional<std::string> CalibrationStore::latest(const std::string& serial, const std::string& method) const {
  const auto ids = list(serial);
  for (auto it = ids.rbegin(); it != ids.rend(); ++it) {
    if (method.empty()) return *it;
    const std::string stem = it->substr(it->find('/') + 1);
    const auto us = stem.find('_');
    if (us == std::string::npos) continue;
    const std::string rest = stem.substr(us + 1);  // method or method_N
    if (rest == method) return *it;
    if (rest.size() > method.size() + 1 && rest.compare(0, method.size() + 1, method + "_") == 0 &&
        std::all_of(rest.begin() + static_cast<std::ptrdiff_t>(method.size()) + 1, rest.end(),
                    [](char ch) { return ch >= '0' && ch <= '9'; }))
      return *it;
  }
  return std::nullopt;
}

CalibrationRecord CalibrationStore::load(const std::string& id) const {
  const fs::path p = path_of(id);
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) throw InputError(p.string(), 0, "", "no calibration record '" + id + "'");
  return read_calibration(p);
}

}  // namespace memsnav::io
