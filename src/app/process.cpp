#include "memsnav/app/process.hpp"

#include <stdexcept>
#include <system_error>

#include "memsnav/core/error.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/trajectory_csv.hpp"
#include "memsnav/legacy/params.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/navigator.hpp"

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
void run_navigator(const ProcessRequest& r, const legacy::Params& p, const fs::path& out_dir, ProcessResult& res) {
  nav::NavConfig cfg;
  cfg.front_end = nav::front_end(p);
  cfg.threshold_mps2 = p.threshold_mps2;
  const auto navigator = nav::make_navigator(r.method, cfg);
  io::LegacyProcessOptions lo;
  lo.params = p;
  lo.bias = r.bias;
  lo.calibrate_first = r.calibrate_first;
  res.bias = io::resolve_bias(r.dir, lo, &res.bias_source);
  static const Layout layout{{{"acc_x_counts", Unit::counts}, {"acc_y_counts", Unit::counts}, {"gyro_z_counts", Unit::counts}}};
  nav::ImuConverter conv(layout, cfg.front_end, r.dir.string());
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
    conv.convert(f, s);
    if (first) {
      init.t_ns = f.t_ns;
      navigator->reset(init);
      first = false;
    }
    navigator->push(s);
    if (track) track->push(f.t_ns, navigator->state().p_nb_n, navigator->heading_deg());
  }
  if (reader.samples() < 2)
    throw InputError((r.dir / io::legacy_files::kTiming).string(), reader.samples(), "t_s",
                     "only one sample: navigation needs at least 2 (one interval)");
  const nav::NavState st = navigator->state();
  res.x_m = st.p_nb_n.x();
  res.y_m = st.p_nb_n.y();
  res.heading_deg = navigator->heading_deg();
  res.samples = st.samples;
  if (track) {
    track->close();
    res.files.push_back(kTrajectoryFile);
  }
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
  res.out_dir = r.out ? *r.out : r.dir;
  if (r.method == "legacy") {
    io::LegacyProcessOptions o;
    o.params = params;
    o.bias = r.bias;
    o.calibrate_first = r.calibrate_first;
    o.write_intermediates = r.write_outputs;
    const legacy::Result lr = io::process_legacy_folder(r.dir, res.out_dir, o, &res.bias, &res.bias_source);
    res.x_m = lr.x_m;
    res.y_m = lr.y_m;
    res.heading_deg = lr.heading_deg;
    res.samples = lr.samples;
    if (r.write_outputs)
      for (const char* f : io::legacy_files::kOutputs) res.files.emplace_back(f);
    return res;
  }
  try {
    run_navigator(r, params, res.out_dir, res);
  } catch (...) {
    // A track of an earlier run would look like this run's result.
    if (r.write_outputs) {
      std::error_code ec;
      fs::remove(res.out_dir / kTrajectoryFile, ec);
    }
    throw;
  }
  return res;
}

}  // namespace memsnav::app
