#include "memsnav/app/run_session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <system_error>
#include <vector>

#include "memsnav/app/record.hpp"
#include "run_json.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/core/timing_stats.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/clip_json.hpp"
#include "memsnav/io/formats/csv.hpp"
#include "memsnav/io/formats/legacy.hpp"
#include "memsnav/app/process.hpp"
#include "memsnav/io/legacy_folder.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/run_store.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/legacy/params.hpp"
#include "record_publish.hpp"

namespace memsnav::app {

// How long one poll of the source may wait before the loop looks at the interrupt counter again.
constexpr std::chrono::milliseconds kPollTimeout{50};

namespace fs = std::filesystem;

std::string utc_timestamp_compact() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

namespace {

std::string utc_iso_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

nlohmann::json led_json(run::State s) {
  const auto p = run::led_pattern(s);
  return {{"red", run::led_mode_name(p.red)}, {"blue", run::led_mode_name(p.blue)},
          {"yellow", run::led_mode_name(p.yellow)}};
}

nlohmann::json bias_json(const legacy::Bias& b) {
  return {{"acc_x_bias_V", b.acc_x_V}, {"acc_y_bias_V", b.acc_y_V}, {"gyro_bias_V", b.gyro_V}};
}

// Removes the partial folder unless released (every failure path, including exceptions).
struct PartialGuard {
  fs::path dir;
  bool armed = true;
  ~PartialGuard() {
    if (!armed || dir.empty()) return;
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

struct Folders {
  fs::path final_dir;
  fs::path partial;
};

Folders make_folders(const RunSessionOptions& o) {
  Folders f;
  std::error_code ec;
  if (o.out) {
    f.final_dir = *o.out;
    if (fs::exists(f.final_dir, ec) && !(fs::is_directory(f.final_dir, ec) && fs::is_empty(f.final_dir, ec)))
      throw RequestError("out", f.final_dir.string() + " exists and is not an empty folder");
    f.partial = f.final_dir;
    f.partial += ".partial";
    fs::remove_all(f.partial, ec);  // leftover of a crashed run with the same --out
    if (f.final_dir.has_parent_path()) fs::create_directories(f.final_dir.parent_path());
    if (!fs::create_directory(f.partial, ec))
      throw std::runtime_error("cannot create run folder " + f.partial.string() + ": " + ec.message());
    return f;
  }
  fs::create_directories(o.runs_dir, ec);
  if (ec) throw std::runtime_error("cannot create " + o.runs_dir.string() + ": " + ec.message());
  const std::string stamp = utc_timestamp_compact();
  for (int k = 1; k < 1000; ++k) {
    const std::string name = k == 1 ? stamp : stamp + "_" + std::to_string(k);
    f.final_dir = o.runs_dir / name;
    f.partial = o.runs_dir / (name + ".partial");
    if (fs::exists(f.final_dir, ec)) continue;
    if (fs::create_directory(f.partial, ec)) return f;
  }
  throw std::runtime_error("cannot create a run folder under " + o.runs_dir.string());
}

std::int64_t to_count(double v) { return static_cast<std::int64_t>(std::llround(v)); }

// The three counts channels of the report's layout: what the legacy sinks store for gathered samples.
const Layout& counts_layout() {
  static const Layout l{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
  return l;
}

// The run's files other than run.db, run.json and trajectory.csv: kept only with legacy_files.
void remove_legacy_files(const fs::path& dir) {
  std::vector<fs::path> doomed;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name != "run.db" && name != "trajectory.csv") doomed.push_back(e.path());
  }
  for (const auto& p : doomed) fs::remove_all(p);
}

// Writes the run folder through recording sinks: run.db (the run store: every frame after Start, the
// state log, calibrations, result, timing), raw.csv (the same frames, the source's own layout), the
// top-level legacy folder and one legacy folder per segment (gathered samples as counts).
class Recorder : public run::RunObserver {
 public:
  Recorder(const fs::path& dir, const Source& src, const RunSessionOptions& o, const RunSessionHooks& h)
      : dir_(dir), opt_(o), hooks_(h), t0_(std::chrono::steady_clock::now()) {
    info_ = src.info();
    info_.extra.emplace_back("run_calibration_points", std::to_string(o.config.calibration_points));
    if (info_.profile.empty()) info_.profile = o.testbed;
    raw_ = std::make_unique<io::CsvRecordingWriter>(dir / "raw.csv", o.config.params.adc_bits);
    raw_->open(src.layout(), info_);
    db_ = std::make_unique<io::RunStoreWriter>(dir / "run.db");
    db_->open(src.layout(), info_);
    const std::vector<std::pair<std::string, std::string>> meta{
        {"source_spec", o.source_spec}, {"testbed", o.testbed},     {"method", o.config.method},
        {"record_mode", o.mode},
        {"calibration_points", std::to_string(o.config.calibration_points)}};
    for (const auto& [k, v] : meta) db_->set_meta(k, v);
    legacy_ = std::make_unique<io::LegacyFolderSink>(dir, o.config.params.adc_bits);
    legacy_->open(counts_layout(), info_);
  }

  void on_transition(const run::Transition& t) override {
    nlohmann::json e = {{"from", run::state_name(t.from)}, {"to", run::state_name(t.to)},
                        {"event", run::event_name(t.event)}, {"frames", t.frames},
                        {"elapsed_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count()},
                        {"led", led_json(t.to)}, {"led_description", run::led_description(t.to)}};
    e["t_s"] = t.t_ns ? nlohmann::json(ns_to_seconds(*t.t_ns)) : nlohmann::json(nullptr);
    if (!t.reason.empty()) e["reason"] = t.reason;
    db_->add_event(io::RunEvent{t.t_ns.value_or(0), "state", e.dump()});
    log_.push_back(std::move(e));
    if (hooks_.transition) hooks_.transition(t);
  }
  void on_frame(const Frame& f, run::State phase) override {
    raw_->write(f);
    db_->write(f);
    timing_.add(f.t_ns, f.seq);
    if (!first_t_) first_t_ = f.t_ns;
    ++frames_;
    // While gathering, on_sample follows with the position.
    if (hooks_.state && phase != run::State::Gathering) hooks_.state(record_state(f.t_ns, phase, std::nullopt));
  }
  void on_calibrated(const run::Calibration& c) override {
    db_->add_event(io::RunEvent{c.accel_t1_ns, "calibration", bias_json(c.bias).dump()});
    if (calibrations_ == 0) legacy_->writer().set_bias(c.bias);
    ++calibrations_;
    // Segment folders are cheap and only kept when a recalibration happened.
    auto w = std::make_unique<io::LegacyFolderSink>(dir_ / ("segment-" + std::to_string(calibrations_)),
                                                    opt_.config.params.adc_bits);
    w->open(counts_layout(), info_);
    w->writer().set_bias(c.bias);
    segments_.push_back(std::move(w));
  }
  void on_sample(const run::GatheredSample& s) override {
    exact_ = exact_ && s.acc_x_counts == std::floor(s.acc_x_counts) && s.acc_y_counts == std::floor(s.acc_y_counts) &&
             s.gyro_counts == std::floor(s.gyro_counts);
    Frame f;
    f.t_ns = s.t_ns;
    f.seq = s.index;
    f.value[0] = static_cast<double>(to_count(s.acc_x_counts));
    f.value[1] = static_cast<double>(to_count(s.acc_y_counts));
    f.value[2] = static_cast<double>(to_count(s.gyro_counts));
    legacy_->write(f);
    segments_.at(s.segment)->write(f);
    if (hooks_.progress && opt_.progress_every > 0 && (s.index + 1) % opt_.progress_every == 0) hooks_.progress(s);
    if (hooks_.state) hooks_.state(record_state(s.t_ns, run::State::Gathering, s.position));
  }

  // The run store's end: result event and meta, timing statistics, close (marks the run complete).
  nlohmann::json finish_db(const run::Position& pos, const std::string& method, const SourceStats& ss) {
    nlohmann::json r = position_json(pos);
    r["method"] = method;
    db_->add_event(io::RunEvent{last_t(), "result", r.dump()});
    db_->set_meta("result", r.dump());
    const std::string timing = timing_json(timing_.summary(), ss);
    db_->set_timing(timing);
    db_->close();
    return {{"file", "run.db"}, {"samples", db_->committed()}, {"timing", nlohmann::json::parse(timing)}};
  }
  std::int64_t last_t() const { return timing_.summary().last_t_ns; }

  io::RecordingSink& raw() { return *raw_; }
  io::RecordingSink& legacy_sink() { return *legacy_; }
  std::vector<std::unique_ptr<io::LegacyFolderSink>>& segment_sinks() { return segments_; }
  nlohmann::json& log() { return log_; }
  bool exact_counts() const { return exact_; }

 private:
  RecordState record_state(std::int64_t t_ns, run::State phase, std::optional<run::Position> position) const {
    return RecordState{t_ns, phase, position, frames_, ns_to_seconds(t_ns - first_t_.value_or(t_ns))};
  }

  fs::path dir_;
  const RunSessionOptions& opt_;
  const RunSessionHooks& hooks_;
  std::chrono::steady_clock::time_point t0_;
  RecordingInfo info_;
  std::unique_ptr<io::RecordingSink> raw_;
  std::unique_ptr<io::RunStoreWriter> db_;
  TimingStats timing_;
  std::unique_ptr<io::LegacyFolderSink> legacy_;
  std::vector<std::unique_ptr<io::LegacyFolderSink>> segments_;
  nlohmann::json log_ = nlohmann::json::array();
  std::size_t calibrations_ = 0;
  bool exact_ = true;
  std::optional<std::int64_t> first_t_;
  std::uint64_t frames_ = 0;
};

bool close_enough(double a, double b) { return std::fabs(a - b) <= 1e-9 * (1.0 + std::fabs(a) + std::fabs(b)); }

// Feeds the flow from the source until it stops wanting frames: Start (at once or after the delay),
// scripted Recalibrate, Stop on the first interrupt, abort on the second. Throws when the run failed.
void drive(run::RunFlow& flow, Source& source, const RunSessionOptions& o, const RunSessionHooks& hooks,
           const std::string& where, ClipCounter& clips) {
  flow.source_ready();
  const bool delayed = o.start_delay_s > 0.0;
  if (!delayed) flow.start();  // replay: no button, the app presses Start (docs/run.md)
  std::optional<std::int64_t> first_t;
  const std::int64_t delay_ns = delayed ? seconds_to_ns(o.start_delay_s) : 0;
  std::size_t next_recal = o.recalibrate_every;
  int seen_interrupts = 0;

  Frame f;
  while (flow.wants_frames()) {
    if (hooks.interrupts) {
      const int n = hooks.interrupts();
      if (n >= 2) {
        flow.fail("aborted by a second interrupt");
        throw RunAborted("run aborted by a second interrupt; nothing stored");
      }
      if (n == 1 && seen_interrupts == 0) {
        seen_interrupts = 1;
        flow.stop("stop requested");  // Ctrl-C, not the stop button
        if (!flow.wants_frames()) break;
      }
    }
    // A short wait, so that Ctrl-C is noticed while a device has nothing to deliver.
    const PollStatus st = source.poll(f, kPollTimeout);
    if (st == PollStatus::timeout) continue;
    if (st == PollStatus::end) {
      flow.source_exhausted();
      break;
    }
    clips.add(f);
    if (!first_t) first_t = f.t_ns;
    if (flow.state() == run::State::Communicating && f.t_ns - *first_t >= delay_ns) flow.start();
    try {
      flow.sample(f);
    } catch (const std::invalid_argument& e) {
      throw InputError(where, 0, "t_s", e.what());
    }
    if (o.recalibrate_every > 0 && flow.state() == run::State::Gathering && flow.samples_gathered() >= next_recal) {
      next_recal = flow.samples_gathered() + o.recalibrate_every;
      flow.recalibrate();
    }
  }
  if (flow.state() == run::State::Failed) {
    if (!flow.log().empty() && flow.log().back().event == run::Event::Stop)  // Ctrl-C before any data
      throw RunAborted("run stopped: " + flow.failure() + "; nothing stored");
    throw InputError(where, 0, "", "run failed: " + flow.failure());
  }
  if (flow.state() != run::State::Processing) throw std::logic_error("run ended in state " + std::string(run::state_name(flow.state())));
  if (flow.samples_gathered() < 2) {
    flow.fail("fewer than 2 samples gathered");
    throw InputError(where, 0, "", "run failed: fewer than 2 samples gathered, no interval to integrate");
  }
}

}  // namespace

RunOutcome execute_run(Source& source, const RunSessionOptions& o, const RunSessionHooks& hooks) {
  const std::string where = source.info().device.empty() ? o.source_spec : source.info().device;
  try {
    o.config.params.validate();
  } catch (const std::invalid_argument& e) {
    throw RequestError("config.params", e.what());
  }
  if (!nav::make_navigator(o.config.method, o.config.nav_config()))
    throw RequestError("method", "unknown method '" + o.config.method + "' (navigators: " + nav::navigator_list() + ")");
  if (o.config.calibration_points == 0) throw RequestError("config.calibration_points", "must be > 0");
  nav::ImuConverter conv = run::converter_for(source.layout(), o.config, where);
  const Folders folders = make_folders(o);
  PartialGuard guard{folders.partial};

  Recorder rec(folders.partial, source, o, hooks);
  run::RunFlow flow(o.config, std::move(conv), &rec);
  ClipCounter clips(source.layout());
  drive(flow, source, o, hooks, where, clips);

  // Processing: close the raw files, run the pipeline on the stored legacy folder(s).
  rec.raw().close();
  rec.legacy_sink().close();
  const run::Position pos = flow.position();
  const auto& segs = flow.segments();
  nlohmann::json legacy_json;
  // The stored folder, processed again by the same navigator, must reproduce the streaming result.
  const auto reprocess = [&](const fs::path& dir, const legacy::Bias& bias) {
    ProcessRequest pr;
    pr.dir = dir;
    pr.out = dir;
    pr.method = o.config.method;
    pr.bias = bias;
    return process(pr, o.config.params);
  };
  bool matches = true;
  if (segs.size() == 1) {
    const ProcessResult r = reprocess(folders.partial, segs[0].calibration.bias);
    matches = close_enough(r.x_m, pos.x_m) && close_enough(r.y_m, pos.y_m) && close_enough(r.heading_deg, pos.heading_deg);
    legacy_json = {{"folder", "."}, {"x_m", r.x_m}, {"y_m", r.y_m}, {"heading_deg", r.heading_deg}, {"samples", r.samples}};
    rec.segment_sinks().clear();
    std::error_code ec;
    fs::remove_all(folders.partial / "segment-1", ec);
  } else {
    legacy_json = nlohmann::json::array();
    auto& writers = rec.segment_sinks();
    for (std::size_t k = 0; k < segs.size(); ++k) {
      const fs::path sd = folders.partial / ("segment-" + std::to_string(k + 1));
      nlohmann::json sj = {{"folder", sd.filename().string()}, {"samples", segs[k].samples}};
      if (segs[k].samples >= 2) {
        writers[k]->close();
        const ProcessResult r = reprocess(sd, segs[k].calibration.bias);
        matches = matches && close_enough(r.x_m, segs[k].local.x_m) && close_enough(r.y_m, segs[k].local.y_m) &&
                  close_enough(r.heading_deg, segs[k].local.heading_deg);
        sj["x_m"] = r.x_m;
        sj["y_m"] = r.y_m;
        sj["heading_deg"] = r.heading_deg;
      } else {
        writers[k]->abort();  // too short for the pipeline: no folder
        writers[k].reset();
        std::error_code ec;
        fs::remove_all(sd, ec);
        sj["folder"] = nullptr;
      }
      legacy_json.push_back(sj);
    }
    // Top-level intermediates would apply one bias to all segments: not written for recalibrated runs.
  }
  if (rec.exact_counts() && !matches)
    throw std::runtime_error("internal: the stored legacy folder does not reproduce the streaming result");
  flow.processing_done();
  const nlohmann::json run_db = rec.finish_db(pos, o.config.method, source.stats());  // after the last transition
  if (!o.legacy_files) remove_legacy_files(folders.partial);  // checked above; run.db holds the frames

  nlohmann::json m;
  m["format"] = "memsnav-run";
  m["format_version"] = 1;
  m["memsnav_version"] = o.version;
  m["created_utc"] = utc_iso_now();
  m["source"] = {{"spec", o.source_spec}, {"device", source.info().device}, {"profile", source.info().profile},
                 {"rate_hz", source.info().rate_hz}};
  nlohmann::json chans = nlohmann::json::array();
  for (const auto& c : source.layout().channels) chans.push_back(c.name);
  m["source"]["channels"] = chans;
  m["testbed"] = o.testbed;
  m["method"] = o.config.method;
  m["mode"] = o.mode;
  m["seed"] = o.seed;
  m["points"] = o.config.calibration_points;
  m["samples_requested"] = o.config.samples;
  m["samples_gathered"] = flow.samples_gathered();
  m["frames"] = {{"received", flow.frames_received()}, {"before_start", flow.frames_before_start()},
                 {"stored_raw_csv", rec.raw().frames()}};
  const SourceStats ss = source.stats();
  m["source"]["stats"] = {{"frames", ss.frames}, {"sequence_gaps", ss.sequence_gaps},
                          {"dropped_frames", ss.dropped_frames}, {"timeouts", ss.timeouts}, {"time_gaps", ss.time_gaps}};
  const auto& p = o.config.params;
  m["params"] = {{"adc_bits", p.adc_bits}, {"vref_V", p.vref_V}, {"acc_x_sf_V_per_g", p.acc_x_sf_V_per_g},
                 {"acc_y_sf_V_per_g", p.acc_y_sf_V_per_g}, {"gyro_sf_V_per_dps", p.gyro_sf_V_per_dps},
                 {"threshold_mps2", p.threshold_mps2}};
  m["start_delay_s"] = o.start_delay_s;
  m["recalibrate_every"] = o.recalibrate_every;
  m["state_log"] = rec.log();
  nlohmann::json cals = nlohmann::json::array();
  for (const auto& c : flow.calibrations()) {
    nlohmann::json cj = bias_json(c.bias);
    cj["points"] = c.points;
    cj["first_frame"] = c.first_frame;
    cj["gyro_t_s"] = {ns_to_seconds(c.gyro_t0_ns), ns_to_seconds(c.gyro_t1_ns)};
    cj["accel_t_s"] = {ns_to_seconds(c.accel_t0_ns), ns_to_seconds(c.accel_t1_ns)};
    cj["saturated_points"] = c.saturated_points;
    cals.push_back(cj);
  }
  m["calibrations"] = cals;
  m["clipped"] = io::clip_json(clips.summary());
  nlohmann::json sj = nlohmann::json::array();
  for (const auto& s : segs)
    sj.push_back({{"first_sample", s.first_sample}, {"samples", s.samples}, {"start", position_json(s.start)},
                  {"local", {{"x_m", s.local.x_m}, {"y_m", s.local.y_m}, {"heading_deg", s.local.heading_deg}}}});
  m["segments"] = sj;
  m["result"] = position_json(pos);
  m["legacy_processing"] = {{"method", o.config.method}, {"results", legacy_json}, {"matches_streaming", matches},
                            {"exact_counts", rec.exact_counts()}};
  m["run_db"] = run_db;
  m["legacy_files"] = o.legacy_files;
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(folders.partial)) files.push_back(e.path().filename().string());
  files.push_back("run.json");
  std::sort(files.begin(), files.end());
  m["files"] = files;
  io::write_file_atomic(folders.partial / "run.json", m.dump(2) + "\n");

  std::error_code ec;
  if (fs::exists(folders.final_dir, ec)) fs::remove(folders.final_dir, ec);  // an empty --out folder
  fs::rename(folders.partial, folders.final_dir, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + folders.partial.string() + " to " + folders.final_dir.string() + ": " +
                             ec.message());
  guard.armed = false;
  return RunOutcome{pos, folders.final_dir, std::move(m), clips.summary(), std::nullopt};
}

RunOutcome run_session(const RunSessionRequest& q, const RunSessionHooks& hooks) {
  if (q.mode != "tethered" && q.mode != "standalone") throw RequestError("mode", "must be tethered or standalone, got '" + q.mode + "'");
  if (!(q.start_delay_s >= 0.0)) throw RequestError("start_delay_s", "must be >= 0");
  if (!(q.threshold_mps2 >= 0.0)) throw RequestError("threshold_mps2", "must be >= 0");
  if (q.source_spec.empty()) throw RequestError("source_spec", "no source given");
  const auto tb = io::load_testbed(q.testbed);
  RunSessionOptions o;
  try {
    o.config.params = legacy::params_from_testbed(tb);
  } catch (const std::invalid_argument& e) {
    throw InputError(tb.source_file, 0, "", e.what());
  }
  o.config.params.threshold_mps2 = q.threshold_mps2;
  o.config.calibration_points = q.points > 0 ? q.points : static_cast<std::size_t>(tb.calibration_points);
  o.config.samples = q.samples;
  o.config.method = q.method;
  if (!nav::make_navigator(q.method, o.config.nav_config()))
    throw RequestError("method", "unknown method '" + q.method + "' (navigators: " + nav::navigator_list() + ")");
  o.source_spec = q.source_spec;
  o.testbed = tb.name.empty() ? q.testbed : tb.name;
  o.runs_dir = q.runs_dir;
  o.out = q.out;
  o.mode = q.mode;
  o.progress_every = q.progress_every;
  o.start_delay_s = q.start_delay_s;
  o.recalibrate_every = q.recalibrate_every;
  o.seed = q.seed;
  o.legacy_files = q.legacy_files;
  o.version = MEMSNAV_VERSION;

  io::SourceOptions so;
  so.seed = q.seed;
  so.adc_bits = o.config.params.adc_bits;
  so.testbed = q.testbed;
  so.frames_hint = q.samples > 0 ? 2 * o.config.calibration_points + q.samples : 0;
  if (tb.sample_interval_s > 0) so.rate_hz = 1.0 / tb.sample_interval_s;
  auto source = io::open_source(o.source_spec, so);
  if (!q.publish) return execute_run(*source, o, hooks);
  // Telemetry after the run folder in every hook (as record: a sample is stored before it is sent).
  RunSessionHooks h = hooks;
  const auto publisher = detail::open_publisher(*q.publish, q.method);
  detail::attach_publisher(h, *publisher);
  RunOutcome out;
  try {
    out = execute_run(*source, o, h);
  } catch (...) {
    publisher->stop(std::chrono::milliseconds(500));  // offline (stop), not a will: the unit ended the run
    throw;
  }
  out.published = detail::finish_publisher(*publisher, *q.publish);
  return out;
}

}  // namespace memsnav::app
