#pragma once
// The body of every fuzz target (docs/fuzzing.md), shared by the libFuzzer executables (fuzz/fuzz_*.cpp)
// and by the regression test that replays the inputs the fuzzer found (tests/io/test_fuzz_regressions.cpp),
// so both go through exactly the same entry point.
//
// Each body takes the raw bytes, writes them to a scratch file when the API takes a path, calls the parser
// and consumes everything it returns. Bad input must end in memsnav::InputError naming the file; any other
// exception escapes (libFuzzer reports it as a crash, the test as a failure), and so do a crash, a hang
// or a sanitizer report. Multi-file formats take their files from one input split at NUL bytes
// (text files hold none): legacy = timing, accelx, accely, gyro, cal; imu_tk = acc, gyro; rtk_tag = the
// log up to the first NUL, the binary .tag file after it.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "memsnav/core/error.hpp"
#include "memsnav/core/source.hpp"
#include "memsnav/io/calib_readers.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/formats/rtk.hpp"
#include "memsnav/io/nav_config.hpp"
#include "memsnav/io/formats/pyshoe_mat.hpp"
#include "memsnav/io/reference.hpp"
#include "memsnav/io/rtklib_pos.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/telemetry.hpp"
#include "memsnav/io/users.hpp"
#include "memsnav/core/serial_protocol.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/scenario_yaml.hpp"
#include "memsnav/io/source_spec.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/io/speccheck_measurements.hpp"
#include "memsnav/io/table_reader.hpp"

namespace memsnav::fuzz {

/// What a parser made of one input.
struct Outcome {
  bool refused = false;  ///< an InputError was raised
  std::string what;      ///< its message when refused
};

/// A folder of this process for the scratch files (removed by scripts/fuzz.sh and the test).
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("memsnav-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Write bytes to `path` (replacing it).
inline void write_bytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("fuzz: cannot write " + path.string());
}

/// Write bytes to a scratch file named `name`; an xz stream (magic FD '7zXZ' 00) gets ".xz" appended
/// so the readers decompress it.
inline std::filesystem::path scratch_file(std::string_view bytes, const std::string& name) {
  static constexpr std::string_view kXzMagic("\xFD" "7zXZ\0", 6);
  auto path = scratch_dir() / (bytes.substr(0, kXzMagic.size()) == kXzMagic ? name + ".xz" : name);
  write_bytes(path, bytes);
  return path;
}

/// The input split at NUL bytes into at most `max_parts` parts (the last takes the rest).
inline std::vector<std::string_view> split_parts(std::string_view bytes, std::size_t max_parts) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const auto nul = bytes.find('\0');
    if (nul == std::string_view::npos) break;
    parts.push_back(bytes.substr(0, nul));
    bytes.remove_prefix(nul + 1);
  }
  parts.push_back(bytes);
  return parts;
}

/// Run a parser body: InputError is the documented refusal (it must name a file); everything else
/// escapes.
inline Outcome run(const std::function<void()>& body) {
  try {
    body();
    return {};
  } catch (const InputError& e) {
    if (e.file().empty()) throw std::logic_error(std::string("InputError without a file: ") + e.what());
    return {true, e.what()};
  }
}

/// Pull every frame of a source and ask it where it is, as the pipeline does.
inline void drain(Source& src) {
  Frame f;
  while (src.next(f)) (void)src.position_line();
  (void)src.position();
  (void)src.stats();
}

// ---- the targets ----

/// io::open_source("csv:FILE"): the project's recording or any numeric table (plain or xz).
inline Outcome csv_source(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "input.csv");
    drain(*io::open_source("csv:" + path.string()));
  });
}

/// io::TableReader, the fast bulk reader under every table format, with default and lenient options.
inline Outcome table_reader(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "table.csv");
    io::TableOptions lenient;
    lenient.allow_nonfinite = true;
    lenient.allow_short_rows = true;
    for (const auto& options : {io::TableOptions{}, lenient}) {
      io::TableReader t(path, options);
      (void)t.meta("rate_hz");
      const std::size_t n = t.columns().size();
      std::vector<double> block(n * 16), row;
      while (t.next_rows(block.data(), 16) > 0 && t.next(row)) {
      }
    }
  });
}

/// io::open_source("legacy:DIR") and io::read_cal_file: parts timing, accelx, accely, gyro, cal
/// (a missing part is a missing file).
inline Outcome legacy_folder(std::string_view bytes) {
  return run([&] {
    const auto dir = scratch_dir() / "legacy";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const char* names[] = {io::legacy_files::kTiming, io::legacy_files::kAccelX, io::legacy_files::kAccelY,
                           io::legacy_files::kGyro, io::legacy_files::kCal};
    const auto parts = split_parts(bytes, 5);
    for (std::size_t i = 0; i < parts.size(); ++i) write_bytes(dir / names[i], parts[i]);
    if (parts.size() == 5) {
      try {
        (void)io::read_cal_file(dir / io::legacy_files::kCal);
      } catch (const InputError& e) {
        if (e.file().empty()) throw;
      }
    }
    drain(*io::open_source("legacy:" + dir.string()));
  });
}

/// io::open_source("imu_tk:ACC,GYRO") and io::read_imu_tk (the calibration reader): parts acc, gyro.
inline Outcome imu_tk(std::string_view bytes) {
  return run([&] {
    const auto parts = split_parts(bytes, 2);
    const auto acc = scratch_file(parts[0], "acc.mat");
    const auto gyro = parts.size() > 1 ? scratch_file(parts[1], "gyro.mat") : std::filesystem::path();
    drain(*io::open_source("imu_tk:" + acc.string() + "," + gyro.string()));
    auto rec = io::read_imu_tk(acc, gyro);
    io::check_increasing(rec);
  });
}

/// io::open_source("mpu6050:FILE") and io::read_mpu6050 with the time clean-up of the calibrations.
inline Outcome mpu6050(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "mpu6050.csv");
    drain(*io::open_source("mpu6050:" + path.string()));
    auto rec = io::read_mpu6050(path);
    io::make_uniform_time(rec);
    io::check_increasing(rec);
  });
}

/// Profile YAML: a sensor profile or a test bed, by its `type:` (io::load_profile / io::load_testbed).
inline Outcome profile_yaml(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "profile.yaml").string();
    if (io::profile_type(path) == "testbed") (void)io::load_testbed(path);
    else (void)io::load_profile(path);
  });
}

/// Scenario YAML (io::parse_scenario), then the trajectory it makes, sampled over its duration.
inline Outcome scenario_yaml(std::string_view bytes) {
  return run([&] {
    const auto spec = io::parse_scenario(std::string(bytes), "scenario.yaml");
    const auto traj = spec.make();
    const double T = traj->duration_s();
    for (int i = 0; i <= 16; ++i) (void)traj->at(T * i / 16.0);
  });
}

/// Spec-measurement YAML (io::parse_spec_measurements), evaluated against the report's sensors and
/// formatted as table and JSON as `memsnav spec-check` does.
inline Outcome spec_measurements(std::string_view bytes) {
  static const auto accel = io::load_profile("adxl203");
  static const auto gyro = io::load_profile("adxrs150");
  return run([&] {
    const auto file = io::parse_spec_measurements(std::string(bytes), "spec.yaml");
    std::vector<speccheck::CheckLine> lines;
    try {
      lines = speccheck::evaluate(file.measurements, &accel, &gyro);
    } catch (const std::invalid_argument& e) {
      // evaluate's documented refusal (a pin the profile lacks, ...); app::spec_check maps it the same way
      throw InputError("spec.yaml", 0, "", e.what());
    }
    (void)io::format_spec_table(lines);
    (void)io::spec_to_json(lines).dump();
  });
}

/// Calibration files: the YAML record (io::parse_calibration; a record read must write and read back)
/// and imu_tk's .calib text (io::read_imu_tk_calib).
inline Outcome calibration(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "imu.calib");
    try {
      (void)io::read_imu_tk_calib(path);
    } catch (const InputError& e) {
      if (e.file().empty()) throw;
    }
    const auto rec = io::parse_calibration(std::string(bytes), "calibration.yaml");
    const auto again = io::parse_calibration(io::to_yaml(rec), "written.yaml");
    if (again.parameters.size() != rec.parameters.size() || again.matrices.size() != rec.matrices.size())
      throw std::logic_error("calibration record does not read back as written");
  });
}

/// PyShoe MATLAB v5 trial (libmatio): io::read_pyshoe_mat with and without the IMU, then the source.
inline Outcome pyshoe_mat(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "trial.mat");
    (void)io::read_pyshoe_mat(path, false);
    drain(*io::open_source("pyshoe:" + path.string()));
  });
}

/// x-io NGIMU CSV: io::open_source("xio:FILE").
inline Outcome xio(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "ngimu.csv");
    drain(*io::open_source("xio:" + path.string()));
  });
}

/// rtk-imu-walk IMU log (no .tag beside it): io::open_source("rtkimu:FILE").
inline Outcome rtkimu(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "imu_0000_sf.csv");
    drain(*io::open_source("rtkimu:" + path.string()));
  });
}

/// RTKLIB .pos: io::read_rtklib_pos, its fixes in local NED (every quality) and the reference track.
inline Outcome rtklib_pos(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "track.pos");
    const auto pos = io::read_rtklib_pos(path);
    io::PositionFixOptions all;
    all.max_q = 6;
    (void)io::position_fixes(pos, all);
    (void)io::reference_from_rtklib_pos(path, all);
  });
}

/// A run of the run store (SQLite): io::verify_run never throws for a damaged file; when it says ok,
/// the run is read through open_source like any recording.
inline Outcome run_store(std::string_view bytes) {
  return run([&] {
    const auto dir = scratch_dir();
    // A journal or WAL left by the previous input would be replayed into this one.
    for (const char* suffix : {"-wal", "-shm", "-journal"})
      std::filesystem::remove(dir / (std::string("input.db") + suffix));
    const auto path = scratch_file(bytes, "input.db");
    const auto summary = io::verify_run(path);
    if (summary.ok) drain(*io::open_source("rundb:" + path.string()));
  });
}

/// The serial line protocol's stream decoder (core/serial_protocol.hpp), fed in pieces whose sizes come
/// from the input itself: it must never throw, whatever the bytes, and it counts every byte it is given.
inline Outcome serial_stream(std::string_view bytes) {
  return run([&] {
    serial::StreamDecoder decoder;
    serial::Message m;
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data());
    std::size_t at = 0;
    while (at < bytes.size()) {
      const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1 + p[at] % 31);
      decoder.push(p + at, n);
      at += n;
      while (decoder.next(m)) {
      }
      if (at == bytes.size() / 2) decoder.reset_stream();
    }
    if (decoder.stats().bytes != bytes.size()) throw std::logic_error("serial decoder lost count of bytes");
  });
}

/// MQTT telemetry (io/telemetry.hpp): "TOPIC\0PAYLOAD". Decoding never throws; whatever it accepts, the
/// encoder must write again and the decoder accept again (a unit never sends what the server refuses).
inline Outcome telemetry(std::string_view bytes) {
  return run([&] {
    namespace tm = io::telemetry;
    const auto parts = split_parts(bytes, 2);
    const std::string_view topic = parts.empty() ? std::string_view{} : parts[0];
    const std::string_view payload = parts.size() > 1 ? parts[1] : std::string_view{};
    const auto in = tm::decode(topic, payload, "inc1");
    const auto again = [](bool ok, const char* what) {
      if (!ok) throw std::logic_error(std::string("telemetry: an accepted ") + what + " does not round-trip");
    };
    if (in.state) again(static_cast<bool>(tm::decode_state(tm::encode(*in.state), in.state->unit)), "state");
    if (in.status) again(static_cast<bool>(tm::decode_status(tm::encode(*in.status), in.status->unit)), "status");
    if (in.event && tm::known_event_kind(in.event->kind))
      again(static_cast<bool>(tm::decode_event(tm::encode(*in.event), in.event->unit)), "event");
  });
}

/// Navigation configuration YAML (io::parse_nav_config, with a channel_map: allowed); what reads must
/// write (io::format_nav_config) and read back to the same text.
inline Outcome nav_config(std::string_view bytes) {
  return run([&] {
    std::optional<io::ChannelMap> map;
    const auto config = io::parse_nav_config(std::string(bytes), "nav.yaml", {}, &map);
    const std::string written = io::format_nav_config(config);
    std::optional<io::ChannelMap> map_again;
    if (io::format_nav_config(io::parse_nav_config(written, "written.yaml", {}, &map_again)) != written)
      throw std::logic_error("navigation configuration does not read back as written");
  });
}

/// RTKLIB time-tag file beside a raw rtk-imu-walk log: "LOG\0TAG" (the log is text, the tag binary and
/// takes the rest). io::read_rtklib_tag, io::rtk_tick_to_gps, then the log through
/// io::open_source("rtkimu:FILE"), which finds the tag beside it.
inline Outcome rtk_tag(std::string_view bytes) {
  return run([&] {
    const auto parts = split_parts(bytes, 2);
    const auto log = scratch_dir() / "imu_0000.csv";
    const auto tag = scratch_dir() / "imu_0000.csv.tag";
    write_bytes(log, parts[0]);
    if (parts.size() > 1) write_bytes(tag, parts[1]);
    else std::filesystem::remove(tag);
    if (parts.size() > 1) (void)io::rtk_tick_to_gps(log, io::read_rtklib_tag(tag));
    drain(*io::open_source("rtkimu:" + log.string()));
  });
}

/// A reference track as trajectory CSV (t_s,x_m,y_m,z_m[,yaw_deg]) through io::read_reference_track,
/// as `memsnav evaluate` and `navigate --reference` read it; every row must have a time and a position.
inline Outcome reference_csv(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "reference.csv");
    const auto track = io::read_reference_track(path);
    if (track.p_m.size() != track.t_ns.size() || (!track.yaw_deg.empty() && track.yaw_deg.size() != track.size()))
      throw std::logic_error("reference track: positions, headings and times differ in number");
  });
}

/// The command post's users file (io::UsersFile::parse). An accepted file must take a new user through
/// io::store_user_line (appended, or its line replaced) and read back with that user's password right.
inline Outcome users_file(std::string_view bytes) {
  return run([&] {
    const auto path = scratch_file(bytes, "users");
    (void)io::UsersFile::load(path);
    (void)io::store_user_line(path, io::password_line("fz", "pw", io::kMinPasswordIterations), true);
    if (!io::UsersFile::load(path).check("fz", "pw"))
      throw std::logic_error("users file: the user just stored does not check");
  });
}

/// The option-carrying source specs (io/source_spec.hpp: sim:, iio:, i2c:, serial:, imu_tk:) parsed
/// without opening a device or a file. An input that does not start with one of the schemes gets one
/// chosen by its first byte. A refusal is an InputError with a message; an accepted spec must write
/// back (io::format_source_spec) as text that parses to the same spec and writes the same text.
inline Outcome source_spec(std::string_view bytes) {
  return run([&] {
    static constexpr std::string_view kSchemes[] = {"sim:", "iio:", "i2c:", "serial:", "imu_tk:"};
    std::string spec(bytes);
    if (!bytes.empty() && std::none_of(std::begin(kSchemes), std::end(kSchemes),
                                       [&](std::string_view s) { return bytes.substr(0, s.size()) == s; }))
      spec = std::string(kSchemes[static_cast<unsigned char>(bytes[0]) % std::size(kSchemes)]) +
             std::string(bytes.substr(1));
    std::optional<io::SourceSpec> parsed;
    try {
      parsed = io::parse_source_spec(spec);
    } catch (const InputError& e) {
      if (e.message().empty()) throw std::logic_error("source spec refused without a message");
      throw;
    }
    if (!parsed) {
      if (!bytes.empty()) throw std::logic_error("a spec of a known scheme was not parsed: " + spec);
      return;
    }
    const std::string text = io::format_source_spec(*parsed);
    std::optional<io::SourceSpec> again;
    try {
      again = io::parse_source_spec(text);
    } catch (const InputError& e) {
      throw std::logic_error("source spec written as '" + text + "' is refused: " + e.what());
    }
    if (!again || !(*again == *parsed)) throw std::logic_error("source spec written as '" + text + "' reads back different");
    if (io::format_source_spec(*again) != text) throw std::logic_error("source spec '" + text + "' writes differently");
  });
}

/// Every target by name (the fuzz executables are fuzz_<name>; regression inputs live in
/// tests/io/fuzz_regressions/<name>/).
inline const std::map<std::string, std::function<Outcome(std::string_view)>>& targets() {
  static const std::map<std::string, std::function<Outcome(std::string_view)>> t = {
      {"csv_source", csv_source},         {"table_reader", table_reader},
      {"legacy_folder", legacy_folder},   {"imu_tk", imu_tk},
      {"mpu6050", mpu6050},               {"profile_yaml", profile_yaml},
      {"scenario_yaml", scenario_yaml},   {"spec_measurements", spec_measurements},
      {"calibration", calibration},       {"pyshoe_mat", pyshoe_mat},
      {"xio", xio},                       {"rtkimu", rtkimu},
      {"rtklib_pos", rtklib_pos},         {"run_store", run_store},
      {"serial_stream", serial_stream},   {"telemetry", telemetry},
      {"nav_config", nav_config},         {"rtk_tag", rtk_tag},
      {"reference_csv", reference_csv},   {"users_file", users_file},
      {"source_spec", source_spec}};
  return t;
}

}  // namespace memsnav::fuzz
