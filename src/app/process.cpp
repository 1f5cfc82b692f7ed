#include "memsnav/app/process.hpp"

#include <stdexcept>
#include <system_error>

#include "memsnav/core/error.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/io/trajectory_csv.hpp"
#include "memsnav/legacy/params.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/run/run_flow.hpp"

namespace memsnav::app {

namespace fs = std::filesystem;

namespace {

legacy::Params params_of(const ProcessRequest& r) {
  legacy::Params p;
  if (!r.testbed.empty()) {
    const auto tb = io::load_testbed(r.testbed);
    try {
      p = legacy::params_from_testbed(tb);
    } catch (const std::invalid_argument& e) {
      throw InputError(tb.source_file, 0, "", e.what());
    }
  }
  if (r.adc_bits) p.adc_bits = *r.adc_bits;
  if (r.vref_V) p.vref_V = *r.vref_V;
  if (r.acc_sf_V_per_g) p.acc_x_sf_V_per_g = p.acc_y_sf_V_per_g = *r.acc_sf_V_per_g;
  if (r.gyro_sf_V_per_dps) p.gyro_sf_V_per_dps = *r.gyro_sf_V_per_dps;
  p.threshold_mps2 = r.threshold_mps2;
  return p;
}

void check_params(const legacy::Params& p) {
  if (p.adc_bits < 1 || p.adc_bits > 31) throw RequestError("adc_bits", "must be 1..31");
  if (!(p.vref_V > 0.0)) throw RequestError("vref_V", "must be > 0");
  if (!(p.acc_x_sf_V_per_g > 0.0) || !(p.acc_y_sf_V_per_g > 0.0)) throw RequestError("acc_sf_V_per_g", "must be > 0");
  if (!(p.gyro_sf_V_per_dps > 0.0)) throw RequestError("gyro_sf_V_per_dps", "must be > 0");
  if (!(p.threshold_mps2 >= 0.0)) throw RequestError("threshold_mps2", "must be >= 0");
}

// A navigator other than legacy over the folder: each sample through the conversion stage.
// The navigator's final state into the result (m, deg clockwise) and the track file committed.
void finish(const nav::Navigator& navigator, std::optional<io::TrajectoryCsvWriter>& track, ProcessResult& res) {
  const nav::NavState st = navigator.state();
  res.x_m = st.p_nb_n.x();
  res.y_m = st.p_nb_n.y();
  res.heading_deg = navigator.heading_deg();
  res.samples = st.samples;
  if (track) {
    track->close();
    res.files.push_back(kTrajectoryFile);
  }
}

// The navigator configuration of the test bed with these constants: the run flow's (one definition).
nav::NavConfig testbed_nav_config(const legacy::Params& p) {
  run::RunConfig rc;
  rc.params = p;
  return rc.nav_config();
}

void run_navigator(const ProcessRequest& r, const legacy::Params& p, const fs::path& out_dir, ProcessResult& res) {
  const nav::NavConfig cfg = testbed_nav_config(p);
  const auto navigator = nav::make_navigator(r.method, cfg);
  io::LegacyProcessOptions lo;
  lo.params = p;
  lo.bias = r.bias;
  lo.calibrate_first = r.calibrate_first;
  res.bias = io::resolve_bias(r.dir, lo, &res.bias_source);
  nav::ImuConverter conv(io::legacy_layout(), cfg.front_end, r.dir.string());
  ClipCounter clips(io::legacy_layout());
  nav::NavInit init;
  init.calibration = nav::calibration_from(res.bias);
  conv.set_calibration(init.calibration);
  io::LegacyFolderReader reader(r.dir, p.adc_bits);
  std::optional<io::TrajectoryCsvWriter> track;
  if (r.write_outputs) {
    fs::create_directories(out_dir);
    track.emplace(out_dir / kTrajectoryFile);
  }
  io::LegacySample ls;
  Frame f;
  nav::ImuSample s;
  bool first = true;
  while (reader.next(ls)) {
    f.t_ns = ls.t_ns;
    f.value[0] = static_cast<double>(ls.acc_x_counts);
    f.value[1] = static_cast<double>(ls.acc_y_counts);
    f.value[2] = static_cast<double>(ls.gyro_counts);
    f.saturated = ls.saturated;
    clips.add(f);
    conv.convert(f, s);
    if (first) {
      init.t_ns = f.t_ns;
      navigator->reset(init);
      first = false;
    }
    navigator->push(s);
    if (track) track->push(f.t_ns, navigator->state_without_covariance().p_nb_n, navigator->heading_deg());
  }
  if (reader.samples() < 2)
    throw InputError((r.dir / io::legacy_files::kTiming).string(), reader.samples(), "t_s",
                     "only one sample: navigation needs at least 2 (one interval)");
  res.clipped = clips.summary();
  finish(*navigator, track, res);
}

// Any other source (CSV recording or table, MPU6050, sim:...): each frame through the conversion stage
// into the navigator. Without cal.txt the bias is, unless given: with calibrate_first N, the mean of the
// first N frames (all of them navigated); else as the test bed's Start does (memsnav run): the gyro over
// the first kStartPoints frames, the accelerometers over the next kStartPoints, navigation after them.
constexpr std::size_t kStartPoints = 50;  // the report's calibration points
void run_source(const ProcessRequest& r, const legacy::Params& p, const fs::path& out_dir, ProcessResult& res) {
  const nav::NavConfig cfg = testbed_nav_config(p);
  const auto navigator = nav::make_navigator(r.method, cfg);
  io::SourceOptions so;
  so.adc_bits = p.adc_bits;
  if (!r.testbed.empty()) so.testbed = r.testbed;
  so.time_policy = r.time_policy;
  const std::string spec = r.dir.string();
  auto src = io::open_source(spec, so);
  const Layout& layout = src->layout();
  nav::ImuConverter conv(layout, cfg.front_end, spec);
  conv.require(nav::kPlanarAxes, false);
  const bool start_flow = r.calibrate_first == 0 && !r.bias;
  const std::size_t n_cal = r.calibrate_first > 0 ? r.calibrate_first : kStartPoints;
  const std::size_t n_head = start_flow ? 2 * n_cal : n_cal;
  std::vector<Frame> head;
  Frame f;
  ClipCounter clips(layout);
  while (head.size() < n_head && src->next(f)) {
    clips.add(f);
    head.push_back(f);
  }
  nav::ImuCalibration cal;
  if (r.bias) {
    cal = nav::calibration_from(*r.bias);
    res.bias_source = io::BiasSource::given;
  } else {
    if (head.size() < n_head)
      throw InputError(spec, 0, "", "the bias needs the first " + std::to_string(n_head) + " samples still, recording has " +
                                        std::to_string(head.size()));
    for (std::size_t a = 0; a < 6; ++a) {
      const auto ch = conv.channel(a);
      if (!ch) continue;
      const Unit u = layout.channels[*ch].unit;
      // Start flow: gyro on the first n_cal frames, accelerometers on the next n_cal.
      const std::size_t first = start_flow && a < 3 ? n_cal : 0;
      double sum = 0.0;
      for (std::size_t i = first; i < first + n_cal; ++i) sum += head[i].value[*ch];
      const double mean = sum / static_cast<double>(n_cal);
      const auto k = static_cast<Eigen::Index>(a % 3);
      if (conv.analog() & (1U << a)) {
        (a < 3 ? cal.acc_zero_V : cal.gyro_zero_V)[k] = nav::to_volts(u, mean, cfg.front_end);
      } else if (const auto si = nav::to_si(u, mean)) {
        (a < 3 ? cal.acc_bias_mps2 : cal.gyro_bias_radps)[k] = *si;
      }
    }
    res.bias_source = io::BiasSource::first_samples;
  }
  if (start_flow) head.clear();  // the calibration frames are not navigated
  Frame first;
  const bool any = !head.empty() ? (first = head.front(), true) : src->next(first);
  if (!any) throw InputError(spec, 0, "", "no samples to navigate after the calibration frames");
  if (head.empty()) clips.add(first);
  if (start_flow) head.push_back(first);
  res.bias = nav::legacy_bias(cal);
  conv.set_calibration(cal);
  nav::NavInit init;
  init.calibration = cal;
  init.t_ns = first.t_ns;
  navigator->reset(init);
  std::optional<io::TrajectoryCsvWriter> track;
  if (r.write_outputs) {
    fs::create_directories(out_dir);
    track.emplace(out_dir / kTrajectoryFile);
  }
  nav::ImuSample s;
  const auto push = [&](const Frame& fr) {
    conv.convert(fr, s);
    try {
      navigator->push(s);
    } catch (const std::invalid_argument& e) {
      throw InputError(spec, src->position().line, "", e.what());
    }
    if (track) track->push(fr.t_ns, navigator->state_without_covariance().p_nb_n, navigator->heading_deg());
  };
  for (const Frame& h : head) push(h);
  while (src->next(f)) {
    clips.add(f);
    push(f);
  }
  if (navigator->state().samples < 2)
    throw InputError(spec, src->position().line, "t_s", "only one sample: navigation needs at least 2 (one interval)");
  res.clipped = clips.summary();
  finish(*navigator, track, res);
}

}  // namespace

ProcessResult process(const ProcessRequest& request) { return process(request, params_of(request)); }

ProcessResult process(const ProcessRequest& r, const legacy::Params& params) {
  check_params(params);
  nav::NavConfig cfg;
  cfg.front_end = nav::front_end(params);
  if (!nav::make_navigator(r.method, cfg))
    throw RequestError("method", "unknown method '" + r.method + "' (navigators: " + nav::navigator_list() + ")");
  ProcessResult res;
  res.method = r.method;
  std::error_code dir_ec;
  const bool folder = fs::is_directory(r.dir, dir_ec);
  if (!folder && r.write_outputs && !r.out)
    throw RequestError("out", "a recording that is not a legacy folder needs an output folder for trajectory.csv");
  res.out_dir = r.out ? *r.out : r.dir;
  if (folder && r.method == "legacy") {
    io::LegacyProcessOptions o;
    o.params = params;
    o.bias = r.bias;
    o.calibrate_first = r.calibrate_first;
    o.write_intermediates = r.write_outputs;
    const legacy::Result lr = io::process_legacy_folder(r.dir, res.out_dir, o, &res.bias, &res.bias_source, &res.clipped);
    res.x_m = lr.x_m;
    res.y_m = lr.y_m;
    res.heading_deg = lr.heading_deg;
    res.samples = lr.samples;
    if (r.write_outputs)
      for (const char* f : io::legacy_files::kOutputs) res.files.emplace_back(f);
    return res;
  }
  // The track is written under a temporary name and renamed on success: a failed run keeps an
  // earlier run's trajectory.csv as it was.
  if (folder) run_navigator(r, params, res.out_dir, res);
  else run_source(r, params, res.out_dir, res);
  return res;
}

}  // namespace memsnav::app
