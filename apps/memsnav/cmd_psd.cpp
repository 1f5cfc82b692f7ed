// `memsnav psd`: Welch power spectral density of one channel and its noise density in a band, compared
// with the datasheet (docs/spectral.md).
#include <fmt/core.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "command.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/io/profile_yaml.hpp"
#include "memsnav/io/speccheck_recordings.hpp"
#include "memsnav/io/speccheck_series.hpp"
#include "memsnav/spectral/welch.hpp"

namespace {
using namespace memsnav;

struct Opts {
  std::string file, channel, band, profile, plot, csv, window = "hann", detrend = "mean";
  std::optional<double> rate_hz, filter_fc_hz;
  std::size_t segment = 0;
  double overlap = 0.5;
  bool json = false, no_filter_correction = false;
};

void run(const Opts& o) {
  io::SeriesReadOptions so;
  so.channel = o.channel;
  so.rate_hz = o.rate_hz;
  std::optional<sensor::AnalogSensorProfile> sensor;
  std::optional<sensor::AdcConfig> adc;
  double fc = 0.0;
  std::string fc_why;
  if (!o.profile.empty()) {
    const std::string type = io::profile_type(o.profile);
    if (type == "testbed") {
      const auto tb = io::load_testbed(o.profile);
      const auto q = io::quantity_of(o.channel);
      if (q != io::Quantity::acceleration && q != io::Quantity::angular_rate)
        throw InputError("<command line>", 0, "--channel",
                         "with a test bed, name an acc_* or gyro_* channel so its sensor is known (got '" + o.channel + "')");
      const bool acc = q == io::Quantity::acceleration;
      sensor = acc ? tb.accelerometer : tb.gyroscope;
      adc = tb.adc;
      so.adc_bits = tb.adc.bits;
      const double C = acc ? tb.accel_C_F : tb.gyro_C_F;
      const double R = sensor->filter_R_ohm.nominal();
      if (C > 0.0 && R > 0.0) {
        fc = 1.0 / (2.0 * units::kPi * R * C);
        fc_why = fmt::format("RC filter R {:.0f} kOhm x C {:.3g} uF -> fc {:.3f} Hz ({})", R * 1e-3, C * 1e6, fc, tb.name);
      }
    } else {
      sensor = io::load_profile(o.profile);
    }
  }
  if (o.filter_fc_hz) {
    fc = *o.filter_fc_hz;
    fc_why = fmt::format("RC filter fc {:.3f} Hz as given", fc);
  }
  const io::Series s = io::read_series(o.file, so);
  std::string conv;
  const std::optional<double> k = io::si_scale(s, sensor ? &*sensor : nullptr, adc, conv);
  const bool acc = s.quantity == io::Quantity::acceleration;
  const bool gyro = s.quantity == io::Quantity::angular_rate;
  std::vector<double> x(s.values.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = s.values[i] * k.value_or(1.0);

  spectral::WelchOptions wo;
  wo.overlap = o.overlap;
  if (o.window == "hann") wo.window = spectral::Window::hann;
  else if (o.window == "rect" || o.window == "rectangular") wo.window = spectral::Window::rectangular;
  else throw InputError("<command line>", 0, "--window", "expected hann or rect");
  if (o.detrend == "mean") wo.detrend = spectral::Detrend::mean;
  else if (o.detrend == "linear") wo.detrend = spectral::Detrend::linear;
  else if (o.detrend == "none") wo.detrend = spectral::Detrend::none;
  else throw InputError("<command line>", 0, "--detrend", "expected mean, linear or none");
  if (o.segment > 0) {
    wo.segment_length = o.segment;
  } else {
    std::size_t seg = 8;
    while (seg * 2 <= x.size() / 8 && seg < 4096) seg *= 2;
    wo.segment_length = seg;
  }
  if (x.size() < 16) throw InputError(s.file, 0, s.channel, "too few samples for a spectrum (need >= 16)");
  if (wo.segment_length < 8 || wo.segment_length > x.size())
    throw InputError("<command line>", 0, "--segment", fmt::format("segment must be 8..{} samples", x.size()));
  if (!(o.overlap >= 0.0 && o.overlap < 1.0)) throw InputError("<command line>", 0, "--overlap", "must be in [0, 1)");
  std::cerr << "psd: " << x.size() << " samples of " << s.channel << ", " << s.rate_note << "\n";
  const spectral::PsdResult psd = spectral::welch_psd(x, s.rate_hz, wo);

  // Default band: one decade, 1-10 % of the rate: above the drift, below anti-alias filters and resonances.
  std::pair<double, double> band{0.01 * s.rate_hz, 0.1 * s.rate_hz};
  if (!o.band.empty()) band = io::parse_band(o.band, "--band");
  spectral::NoiseDensity nd;
  const double fc_used = o.no_filter_correction ? 0.0 : fc;
  try {
    nd = spectral::noise_density(psd, band.first, band.second, fc_used, true);
  } catch (const std::invalid_argument&) {
    throw InputError("<command line>", 0, "--band",
                     fmt::format("no frequency bin in {:.4g}..{:.4g} Hz (resolution {:.4g} Hz, Nyquist {:.4g} Hz)",
                                 band.first, band.second, psd.resolution_hz(), 0.5 * s.rate_hz));
  }
  // Display units of the density.
  const bool si = k.has_value() && (acc || gyro);
  const double dk = si ? (acc ? units::mps2_to_ug(1.0) : units::radps_to_dps(1.0)) : 1.0;
  const std::string du = si ? (acc ? "ug/sqrt(Hz)" : "deg/s/sqrt(Hz)") : ("(" + (s.unit_suffix.empty() ? std::string("unit") : s.unit_suffix) + ")/sqrt(Hz)");
  const std::string si_u = si ? (acc ? "m/s^2/sqrt(Hz)" : "rad/s/sqrt(Hz)") : du;
  const double ds = sensor && si ? sensor->noise_density_si_per_sqrt_hz : sensor::kNaN;
  double qfloor = sensor::kNaN;
  if (adc && si && s.unit_suffix == "counts") {
    const double q_si = *k;  // SI per count
    qfloor = q_si / std::sqrt(6.0 * s.rate_hz);
  }
  const double var_psd = spectral::band_power(psd, 0.0, 0.5 * s.rate_hz);

  if (o.json) {
    nlohmann::json j;
    j["file"] = s.file;
    j["channel"] = s.channel;
    j["conversion"] = conv;
    j["rate_hz"] = s.rate_hz;
    j["rate_note"] = s.rate_note;
    j["samples"] = x.size();
    j["segment_length"] = psd.segment_length;
    j["segments"] = psd.segments;
    j["resolution_hz"] = psd.resolution_hz();
    j["window"] = spectral::to_string(wo.window);
    j["detrend"] = spectral::to_string(wo.detrend);
    j["overlap"] = wo.overlap;
    j["band_hz"] = {nd.f1_hz, nd.f2_hz};
    j["band_bins"] = nd.bins;
    j["density_unit"] = si_u;
    j["density"] = nd.density;
    j["density_filter_corrected"] = nd.density_unfiltered;
    j["density_display_unit"] = du;
    j["density_display"] = nd.density * dk;
    j["density_filter_corrected_display"] = nd.density_unfiltered * dk;
    j["density_rel_sigma"] = 0.5 * nd.rel_sigma_psd;
    j["filter_fc_hz"] = fc_used;
    j["filter_mean_gain2"] = nd.mean_filter_gain2;
    j["datasheet_density"] = std::isnan(ds) ? nlohmann::json(nullptr) : nlohmann::json(ds);
    j["quantisation_floor"] = std::isnan(qfloor) ? nlohmann::json(nullptr) : nlohmann::json(qfloor);
    j["psd_integral"] = var_psd;
    j["freq_hz"] = psd.freq_hz;
    j["psd"] = psd.psd;
    j["psd_unit"] = si ? (acc ? "(m/s^2)^2/Hz" : "(rad/s)^2/Hz") : "(file unit)^2/Hz";
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("file: {}\nchannel: {} ({})\n{}\n", s.file, s.channel, conv, s.rate_note);
    std::cout << fmt::format("Welch: {} samples, segment {} ({:.4g} Hz resolution), {} segments, {} window, {:.0f} % "
                             "overlap, detrend {}\n",
                             x.size(), psd.segment_length, psd.resolution_hz(), psd.segments, spectral::to_string(wo.window),
                             wo.overlap * 100.0, spectral::to_string(wo.detrend));
    std::cout << fmt::format("integral of the PSD: {:.6g} ({})^2 (variance, std {:.6g})\n", var_psd,
                             si ? (acc ? "m/s^2" : "rad/s") : "unit", std::sqrt(var_psd));
    std::cout << fmt::format("band: {:.4g}..{:.4g} Hz ({} bins)\n", nd.f1_hz, nd.f2_hz, nd.bins);
    std::cout << fmt::format("noise density (as measured): {:.6g} {} = {:.6g} {} (+-{:.1f} % 1-sigma)\n", nd.density, si_u,
                             nd.density * dk, du, 50.0 * nd.rel_sigma_psd);
    if (fc_used > 0.0)
      std::cout << fmt::format("{}: mean |H|^2 in band {:.3f} (images above Nyquist folded in); density with the filter "
                               "divided out: {:.6g} {} = {:.6g} {}\n",
                               fc_why, nd.mean_filter_gain2, nd.density_unfiltered, si_u, nd.density_unfiltered * dk, du);
    if (!std::isnan(ds))
      std::cout << fmt::format("datasheet ({}): {:.6g} {} (typ); measured / datasheet = {:.2f}\n", sensor->name, ds * dk, du,
                               nd.density_unfiltered / ds);
    if (!std::isnan(qfloor)) {
      std::cout << fmt::format("ADC quantisation floor (LSB/sqrt(12), white): {:.6g} {}", qfloor * dk, du);
      if (!std::isnan(ds) && qfloor > ds * std::sqrt(nd.mean_filter_gain2))
        std::cout << " -- above the filtered datasheet density: this set-up cannot resolve the sensor's own noise";
      std::cout << "\n";
    }
  }

  if (!o.csv.empty()) {
    std::string t = "# memsnav psd of " + s.channel + " from " + s.file + "\nfreq_hz,psd\n";
    for (std::size_t i = 0; i < psd.psd.size(); ++i) t += fmt::format("{:.9g},{:.9g}\n", psd.freq_hz[i], psd.psd[i]);
    io::write_file_atomic(o.csv, t);
  }
  if (!o.plot.empty()) {
    io::PlotSpec p;
    // Titles are gnuplot enhanced text: escape '_' so channel names do not turn into subscripts.
    auto esc = [](const std::string& t) {
      std::string r;
      for (char c : t) {
        if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&') r += '\\';
        r += c;
      }
      return r;
    };
    p.title = esc(fmt::format("Amplitude spectral density of {} ({}; {:.4g} Hz, Welch {} x {}, {})",
                              s.channel, std::filesystem::path(s.file).filename().string(), s.rate_hz, psd.segments,
                              psd.segment_length, spectral::to_string(wo.window)));
    p.xlabel = "frequency (Hz)";
    p.ylabel = "noise density (" + du + ")";
    p.logx = p.logy = true;
    p.key = "bottom left";
    io::PlotSeries meas{"measured (Welch)", {}, {}, "lines", {}, {}, "lw 1.5 lc rgb '#1f77b4'"};
    double ymin = 1e300, ymax = 0.0;
    for (std::size_t i = 1; i < psd.psd.size(); ++i) {
      if (!(psd.psd[i] > 0.0)) continue;
      const double y = std::sqrt(psd.psd[i]) * dk;
      meas.x.push_back(psd.freq_hz[i]);
      meas.y.push_back(y);
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
    }
    p.series.push_back(meas);
    const double f_lo = psd.freq_hz[1], f_hi = psd.freq_hz.back();
    if (!std::isnan(ds)) {
      p.series.push_back({fmt::format("{} datasheet typ {:.4g} {}", sensor->name, ds * dk, du), {f_lo, f_hi}, {ds * dk, ds * dk}, "lines", {}, {},
                          "lw 2 dt 2 lc rgb '#d62728'"});
      ymin = std::min(ymin, ds * dk);
      ymax = std::max(ymax, ds * dk);
      if (fc_used > 0.0) {
        io::PlotSeries f{fmt::format("datasheet x |H(f)| (RC {:.2f} Hz, aliased)", fc_used), {}, {}, "lines", {}, {},
                         "lw 2 lc rgb '#ff7f0e'"};
        for (std::size_t i = 1; i < psd.freq_hz.size(); ++i) {
          f.x.push_back(psd.freq_hz[i]);
          f.y.push_back(ds * dk * std::sqrt(spectral::rc_lowpass_aliased_gain2(psd.freq_hz[i], fc_used, s.rate_hz)));
          ymin = std::min(ymin, f.y.back());
        }
        p.series.push_back(f);
      }
    }
    if (!std::isnan(qfloor)) {
      p.series.push_back({"ADC quantisation floor", {f_lo, f_hi}, {qfloor * dk, qfloor * dk}, "lines", {}, {},
                          "lw 1.5 dt 3 lc rgb '#7f7f7f'"});
      ymin = std::min(ymin, qfloor * dk);
      ymax = std::max(ymax, qfloor * dk);
    }
    p.series.push_back({fmt::format("band {:.3g}..{:.3g} Hz: {:.4g} {}{}", nd.f1_hz, nd.f2_hz, nd.density_unfiltered * dk, du,
                                    fc_used > 0.0 ? " (filter divided out)" : ""),
                        {nd.f1_hz, nd.f1_hz}, {ymax * 1.5, ymin / 1.5}, "lines", {}, {}, "lw 1.5 lc rgb '#2ca02c'"});
    p.series.push_back({"", {nd.f2_hz, nd.f2_hz}, {ymax * 1.5, ymin / 1.5}, "lines", {}, {}, "lw 1.5 lc rgb '#2ca02c'"});
    io::write_plot(o.plot, p);
    std::cerr << "psd: wrote " << o.plot << "\n";
  }
}

const cli::Registrar reg{"psd", [](CLI::App& root) {
  auto o = std::make_shared<Opts>();
  auto* cmd = root.add_subcommand("psd", "Welch power spectral density of one channel and its noise density in a band, "
                                         "compared with the profile's datasheet density");
  cmd->add_option("file", o->file, "Recording: CSV/whitespace table (named columns, .xz ok), one number per line, or a "
                                   "project recording with t_s")->required();
  cmd->add_option("--channel", o->channel, "Column to analyse (e.g. gyro_z_dps, acc_x_counts); default: the only one");
  cmd->add_option("--rate", o->rate_hz, "Sample rate, Hz (default: from the mean interval of t_s/sec, or '# rate_hz:')");
  cmd->add_option("--segment", o->segment, "Welch segment length N, samples (default: largest power of 2 <= n/8, max 4096)");
  cmd->add_option("--overlap", o->overlap, "Segment overlap fraction [0,1) (default 0.5)");
  cmd->add_option("--window", o->window, "hann (default) or rect");
  cmd->add_option("--detrend", o->detrend, "Per segment: mean (default), linear or none");
  cmd->add_option("--band", o->band, "Noise-density band F1,F2 in Hz (default 0.01..0.1 x rate)");
  cmd->add_option("--profile", o->profile, "Sensor profile (datasheet density) or test bed (adds ADC counts->V->SI and "
                                          "the RC filter), name in profiles/ or path");
  cmd->add_option("--filter-fc", o->filter_fc_hz, "Single-pole RC corner to divide out, Hz (default: from the test bed)");
  cmd->add_flag("--no-filter-correction", o->no_filter_correction, "Do not divide the filter response out");
  cmd->add_flag("--json", o->json, "JSON output (includes the spectrum)");
  cmd->add_option("--plot", o->plot, "Write a log-log figure (.png/.svg)");
  cmd->add_option("--csv", o->csv, "Write the spectrum as freq_hz,psd (unit^2/Hz)");
  cmd->callback([o] { run(*o); });
}};

}  // namespace
