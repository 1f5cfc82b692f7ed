// app::record: the request resolved into a source (paced unless fast), a control panel, a run store,
// then the loop of record.cpp. docs/record.md.
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <system_error>

#include <nlohmann/json.hpp>

#include "memsnav/app/record.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/time.hpp"
#include "memsnav/io/formats/sim.hpp"
#include "memsnav/io/paced_source.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/legacy/params.hpp"
#include "memsnav/nav/navigator.hpp"
#include "record_publish.hpp"

namespace memsnav::app {

namespace {

namespace fs = std::filesystem;

void check_request(const RecordRequest& q) {
  if (q.source_spec.empty()) throw RequestError("source_spec", "no source given");
  if (q.out.empty()) throw RequestError("out", "no run database given");
  std::error_code ec;
  if (fs::exists(q.out, ec))
    throw RequestError("out", q.out.string() + " exists (a run is never overwritten; choose a new name)");
  const fs::path parent = q.out.has_parent_path() ? q.out.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) throw RequestError("out", "folder " + parent.string() + " does not exist");
  if (q.mode != "tethered" && q.mode != "standalone")
    throw RequestError("mode", "must be tethered or standalone, got '" + q.mode + "'");
  if (!std::isfinite(q.duration_s) || q.duration_s < 0.0) throw RequestError("duration_s", "must be >= 0 s");
  if (!std::isfinite(q.rate_hz) || q.rate_hz < 0.0) throw RequestError("rate_hz", "must be >= 0 Hz");
  if (!std::isfinite(q.position_every_s) || q.position_every_s < 0.0)
    throw RequestError("position_every_s", "must be >= 0 s");
  if (!std::isfinite(q.state_every_s) || q.state_every_s < 0.0) throw RequestError("state_every_s", "must be >= 0 s");
  if (q.max_in_flight_ns <= 0) throw RequestError("max_in_flight_ns", "must be > 0 ns");
}

// "none": no panel at all (Start at once, no LEDs). A bad spec, a missing chip or line, or permission
// denied is make_control_panel's InputError naming the spec.
std::unique_ptr<io::ControlPanel> open_panel(const std::string& spec) {
  if (spec.empty() || spec == "none") return nullptr;
  return io::make_control_panel(spec);
}

// The source, paced as asked: sim: in real time unless fast; replay: (already paced) flat out when fast.
struct OpenedSource {
  std::unique_ptr<Source> source;
  std::string pacing;  // "real time", "fast", "as delivered"
  bool paced = false;
};

OpenedSource open_paced(const RecordRequest& q, const io::SourceOptions& so) {
  OpenedSource s;
  s.source = io::open_source(q.source_spec, so);
  if (auto* p = dynamic_cast<io::PacedSource*>(s.source.get())) {
    if (q.fast) p->set_speed(0.0);
    s.paced = !q.fast;
  } else if (dynamic_cast<io::SimSource*>(s.source.get()) && !q.fast) {
    s.source = std::make_unique<io::PacedSource>(std::move(s.source));
    s.paced = true;
  } else if (!dynamic_cast<io::SimSource*>(s.source.get())) {
    s.pacing = "as delivered";  // a device, or a file read as fast as it reads
  }
  if (s.pacing.empty()) s.pacing = s.paced ? "real time" : "fast";
  return s;
}

std::string units_json(const Layout& l) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& c : l.channels) j[c.name] = unit_info(c.unit).label;
  return j.dump();
}

}  // namespace

RecordResult record(const RecordRequest& q, const RecordHooks& hooks) {
  check_request(q);
  const bool navigate = q.method != "none";
  const auto tb = io::load_testbed(q.testbed);
  run::RunConfig cfg;
  try {
    cfg.params = legacy::params_from_testbed(tb);
  } catch (const std::invalid_argument& e) {
    throw InputError(tb.source_file, 0, "", e.what());
  }
  cfg.calibration_points = q.points > 0 ? q.points : static_cast<std::size_t>(tb.calibration_points);
  cfg.method = navigate ? q.method : "legacy";
  if (navigate && !nav::make_navigator(q.method, cfg.nav_config()))
    throw RequestError("method", "unknown method '" + q.method + "' (navigators: " + nav::navigator_list() + ", or none)");
  auto panel = open_panel(q.controls);

  io::SourceOptions so;
  so.seed = q.seed;
  so.adc_bits = cfg.params.adc_bits;
  so.testbed = q.testbed;
  so.rate_hz = q.rate_hz > 0.0 ? q.rate_hz : (tb.sample_interval_s > 0.0 ? 1.0 / tb.sample_interval_s : 0.0);
  if (q.duration_s > 0.0 && so.rate_hz > 0.0)  // a generated source lasts at least the duration
    so.frames_hint = static_cast<std::size_t>(std::ceil(q.duration_s * so.rate_hz)) + 2;
  OpenedSource src = open_paced(q, so);
  Source& source = *src.source;

  RecordOptions o;
  o.mode = q.mode;
  o.duration_ns = seconds_to_ns(q.duration_s);
  o.panel = panel.get();
  o.drain_before_start = src.paced || (!q.fast && source.info().file.empty());
  o.position_every_ns = seconds_to_ns(q.position_every_s);
  o.state_every_ns = seconds_to_ns(q.state_every_s);
  if (source.info().rate_hz > 0.0) o.timing.nominal_interval_ns = seconds_to_ns(1.0 / source.info().rate_hz);
  std::string nav_note;
  if (navigate) {
    try {
      (void)run::converter_for(source.layout(), cfg, q.source_spec);
      o.navigation = cfg;
    } catch (const InputError& e) {
      nav_note = std::string("navigator off: ") + e.what();
    }
  }
  const std::string method = o.navigation ? cfg.method : "none";
  // The run store itself writes schema_version, software_version, profile, rate_hz, device and the layout.
  o.meta = {{"source_spec", q.source_spec},
            {"testbed", tb.name.empty() ? q.testbed : tb.name},
            {"channel_units", units_json(source.layout())},
            {"record_mode", q.mode},
            {"method", method},
            {"pacing", src.pacing},
            {"controls", panel ? panel->describe() : "none"},
            {"seed", std::to_string(q.seed)},
            {"calibration_points", std::to_string(cfg.calibration_points)}};
  if (!nav_note.empty()) o.meta.emplace_back("navigation_note", nav_note);

  io::RunStoreOptions store_opt;
  store_opt.max_in_flight_ns = q.max_in_flight_ns;
  store_opt.on_commit = hooks.on_commit;
  io::RunStoreWriter store(q.out, store_opt);
  RecordHooks h = hooks;
  h.on_event = [&](const io::RunEvent& e) {
    store.add_event(e);
    if (hooks.on_event) hooks.on_event(e);
  };
  h.on_meta = [&](const std::string& k, const std::string& v) {
    store.set_meta(k, v);
    if (hooks.on_meta) hooks.on_meta(k, v);
  };
  // Telemetry after the store in every hook: a sample is in the run before it is on the wire.
  std::unique_ptr<io::UnitPublisher> publisher;
  if (q.publish) {
    publisher = detail::open_publisher(*q.publish, method, &store);
    detail::attach_publisher(h, *publisher, o.navigation.has_value());
    store.set_meta("publish", q.publish->broker_url + " unit " + q.publish->unit + " incident " + q.publish->incident);
  }

  RecordResult r;
  try {
    r = execute_record(source, store, o, h);
  } catch (const std::exception& e) {
    // Bad data or a failing device mid-run: what was committed stays, the run is marked incomplete.
    try {
      store.add_event(io::RunEvent{0, "error", nlohmann::json({{"message", e.what()}}).dump()});
      store.abort();
    } catch (const std::exception&) {
    }
    if (publisher) publisher->stop(std::chrono::milliseconds(500));
    throw;
  }
  store.set_timing(r.timing_json);
  if (r.aborted || r.frames == 0) {
    store.abort();  // committed data stays; the run is marked incomplete (a run without samples too)
    r.complete = false;
  } else {
    store.close();
    r.complete = true;
  }
  r.committed = store.committed();
  if (!nav_note.empty()) r.navigation_note = nav_note;
  if (publisher) r.published = detail::finish_publisher(*publisher, *q.publish);
  return r;
}

}  // namespace memsnav::app
