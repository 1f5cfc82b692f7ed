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
#include "memsnav/app/psd.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/plot.hpp"
#include "memsnav/spectral/welch.hpp"
#include "option_parse.hpp"
#include "request_errors.hpp"

namespace psd_command {
namespace {
using namespace memsnav;

struct Opts {
  std::string file, channel, band, profile, plot, csv, window = "hann", detrend = "mean", time_col, unit;
  std::optional<double> rate_hz, filter_fc_hz, max_gap_s;
  std::size_t segment = 0;
  double overlap = 0.5;
  std::optional<memsnav::TimeAxisOptions::Duplicates> time_policy;
  std::size_t skip_rows = 0;
  bool json = false, no_filter_correction = false;
};

const cli::OptionNames kOptions = {
    {"file", "file"},         {"channel", "--channel"},     {"time_column", "--time"},   {"unit", "--unit"},
    {"rate_hz", "--rate"},    {"max_gap_s", "--max-gap-s"}, {"profile", "--profile"},    {"filter_fc_hz", "--filter-fc"},
    {"segment", "--segment"}, {"overlap", "--overlap"},     {"band_hz", "--band"}};

// Log-log amplitude spectral density with the datasheet line, its filtered shape, the quantisation
// floor and the band.
void write_psd_plot(const std::string& path, const app::PsdResult& r) {
  const auto& psd = r.psd;
  const auto& nd = r.density;
  const double dk = r.display_factor, ds = r.datasheet_density, qfloor = r.quantisation_floor, fc_used = r.filter_fc_hz;
  const std::string& du = r.display_unit;
  const auto& sensor = r.sensor;
  const auto& wo = r.welch;
  io::PlotSpec p;
  // Titles are gnuplot enhanced text: escape '_' so channel names do not turn into subscripts.
  auto esc = [](const std::string& t) {
    std::string e;
    for (char c : t) {
      if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&') e += '\\';
      e += c;
    }
    return e;
  };
  p.title = esc(fmt::format("Amplitude spectral density of {} ({}; {:.4g} Hz, Welch {} x {}, {})",
                            r.channel, std::filesystem::path(r.file).filename().string(), r.rate_hz, psd.segments,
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
        f.y.push_back(ds * dk * std::sqrt(spectral::rc_lowpass_aliased_gain2(psd.freq_hz[i], fc_used, r.rate_hz)));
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
  io::write_plot(path, p);
}

app::PsdRequest request(const Opts& o) {
  app::PsdRequest q;
  q.file = o.file;
  q.channel = o.channel;
  q.time_column = o.time_col;
  q.unit = o.unit;
  q.rate_hz = o.rate_hz;
  q.max_gap_s = o.max_gap_s;
  q.time_policy = o.time_policy;
  q.skip_rows = o.skip_rows;
  q.profile = o.profile;
  q.filter_fc_hz = o.filter_fc_hz;
  q.filter_correction = !o.no_filter_correction;
  q.segment = o.segment;
  q.overlap = o.overlap;
  if (o.window == "hann") q.window = spectral::Window::hann;
  else if (o.window == "rect" || o.window == "rectangular") q.window = spectral::Window::rectangular;
  else throw CLI::ValidationError("--window", "expected hann or rect");
  if (o.detrend == "mean") q.detrend = spectral::Detrend::mean;
  else if (o.detrend == "linear") q.detrend = spectral::Detrend::linear;
  else if (o.detrend == "none") q.detrend = spectral::Detrend::none;
  else throw CLI::ValidationError("--detrend", "expected mean, linear or none");
  if (!o.band.empty()) q.band_hz = cli::parse_band_option(o.band, "--band");
  return q;
}

void run(const Opts& o) {
  const app::PsdResult r = cli::run_request(kOptions, [&] { return app::psd(request(o)); });
  const auto& psd = r.psd;
  const auto& nd = r.density;
  const auto& wo = r.welch;
  const bool si = r.si;
  const bool acc = r.quantity == Quantity::acceleration;
  const double dk = r.display_factor;
  const std::string& du = r.display_unit;
  const std::string& si_u = r.si_unit;
  const double ds = r.datasheet_density, qfloor = r.quantisation_floor, var_psd = r.psd_integral;
  const double fc_used = r.filter_fc_hz;
  const auto& sensor = r.sensor;
  std::cerr << "psd: " << r.samples << " samples of " << r.channel << ", " << r.rate_note << "\n";
  for (const auto& n : r.notes) std::cerr << "psd: note: " << n << "\n";
  if (o.json) {
    nlohmann::json j;
    j["file"] = r.file;
    j["channel"] = r.channel;
    j["conversion"] = r.conversion;
    j["rate_hz"] = r.rate_hz;
    j["rate_note"] = r.rate_note;
    j["samples"] = r.samples;
    j["clipped_samples"] = r.clipped;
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
    nlohmann::json gaps = nlohmann::json::array();
    for (const auto& g : r.gaps) gaps.push_back({{"t_s", g.t_s}, {"dt_s", g.dt_s}, {"line", g.line}});
    j["gaps"] = gaps;
    j["notes"] = r.notes;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("file: {}\nchannel: {} ({})\n{}\n", r.file, r.channel, r.conversion, r.rate_note);
    std::cout << fmt::format("Welch: {} samples, segment {} ({:.4g} Hz resolution), {} segments, {} window, {:.0f} % "
                             "overlap, detrend {}\n",
                             r.samples, psd.segment_length, psd.resolution_hz(), psd.segments, spectral::to_string(wo.window),
                             wo.overlap * 100.0, spectral::to_string(wo.detrend));
    std::cout << fmt::format("integral of the PSD: {:.6g} ({})^2 (variance, std {:.6g})\n", var_psd,
                             si ? (acc ? "m/s^2" : "rad/s") : "unit", std::sqrt(var_psd));
    std::cout << fmt::format("band: {:.4g}..{:.4g} Hz ({} bins)\n", nd.f1_hz, nd.f2_hz, nd.bins);
    std::cout << fmt::format("noise density (as measured): {:.6g} {} = {:.6g} {} (+-{:.1f} % 1-sigma)\n", nd.density, si_u,
                             nd.density * dk, du, 50.0 * nd.rel_sigma_psd);
    if (fc_used > 0.0)
      std::cout << fmt::format("{}: mean |H|^2 in band {:.3f} (images above Nyquist folded in); density with the filter "
                               "divided out: {:.6g} {} = {:.6g} {}\n",
                               r.filter_note, nd.mean_filter_gain2, nd.density_unfiltered, si_u, nd.density_unfiltered * dk, du);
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
    std::string t = "# memsnav psd of " + r.channel + " from " + r.file + "\nfreq_hz,psd\n";
    for (std::size_t i = 0; i < psd.psd.size(); ++i) t += fmt::format("{:.9g},{:.9g}\n", psd.freq_hz[i], psd.psd[i]);
    io::write_file_atomic(o.csv, t);
  }
  if (!o.plot.empty()) {
    write_psd_plot(o.plot, r);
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
  cmd->add_option("--rate", o->rate_hz, "Sample rate, Hz (default: from the mean interval of the time column, or "
                                       "'# rate_hz:'); no gap detection");
  cmd->add_option("--time", o->time_col, "Time column name (default: t_s, sec, time, time_s, timestamp, t, t_ns; _ns = ns)");
  cmd->add_option("--unit", o->unit, "Channel unit when the name has no suffix: dps radps g mg mps2 counts V mV");
  cmd->add_option("--max-gap-s", o->max_gap_s,
                  "Time step (s) above which the record is split; the spectrum pools the pieces (default 3 x median "
                  "dt; 100 x mean dt when timestamps come in bursts)");
  cmd->add_option("--skip-rows", o->skip_rows, "Lines to skip at the start of a table (a logger's truncated first line)");
  memsnav::cli::add_time_policy_option(*cmd, o->time_policy);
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
}  // namespace psd_command
