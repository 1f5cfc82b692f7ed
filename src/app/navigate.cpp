#include "memsnav/app/navigate.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "memsnav/core/error.hpp"
#include "memsnav/core/time_axis.hpp"
#include "memsnav/io/nav_config.hpp"
#include "memsnav/io/retimed_source.hpp"
#include "memsnav/io/trajectory_csv.hpp"
#include "memsnav/nav/evaluation.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/nav/rts_smoother.hpp"
#include "memsnav/nav/zupt_tuning.hpp"
#include "navigate_plot.hpp"

namespace memsnav::app {

namespace fs = std::filesystem;

namespace {

constexpr std::uint64_t kProgressEvery = 1U << 16;  // samples between progress reports
constexpr double kMinSwing_s = 0.1;                 // shortest move counted as a step (a swing lasts 0.3 s or more)

const char* const kAxisNames[6] = {"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"};

// Name of an axis' channel in the recording ("acc_x_mps2"), or the axis when absent.
std::string channel_name(const Layout& layout, const nav::ImuConverter& conv, std::size_t axis) {
  const auto ch = conv.channel(axis);
  return ch ? layout.channels[*ch].name : std::string(kAxisNames[axis]);
}

// The calibration in force for a navigator that does not estimate its biases: the mean of the head
// frames per used axis (analog: zero-input volts; SI: bias, except acc z, which carries gravity).
nav::ImuCalibration head_calibration(const std::vector<Frame>& head, const Layout& layout,
                                     const nav::ImuConverter& conv, nav::AxisMask axes) {
  nav::ImuCalibration cal;
  if (head.empty()) return cal;
  for (std::size_t a = 0; a < 6; ++a) {
    const auto ch = conv.channel(a);
    if (!ch || !(axes & (1U << a)) || a == 2) continue;
    double sum = 0.0;
    for (const Frame& f : head) sum += f.value[*ch];
    const double mean = sum / static_cast<double>(head.size());
    const Unit u = layout.channels[*ch].unit;
    const auto k = static_cast<Eigen::Index>(a % 3);
    if (conv.analog() & (1U << a)) {
      (a < 3 ? cal.acc_zero_V : cal.gyro_zero_V)[k] = nav::to_volts(u, mean, conv.front_end());
    } else if (const auto si = nav::to_si(u, mean)) {
      (a < 3 ? cal.acc_bias_mps2 : cal.gyro_bias_radps)[k] = *si;
    }
  }
  return cal;
}

// A given rate against the source's clock (skipped when the times come from that rate).
void check_rate(const Source& src, const std::string& spec, double given_hz, double tolerance) {
  const TimeAxisCheck* ta = src.time_axis();
  if (!ta || ta->count() < 3 || src.info().time_source.rfind("rate ", 0) == 0) return;
  const double dt_ns = ta->nominal_dt_ns();
  if (!(dt_ns > 0.0)) return;
  const double measured_hz = 1e9 / dt_ns;
  const double rel = measured_hz / given_hz - 1.0;
  if (std::abs(rel) <= tolerance) return;
  throw InputError(ta->file().empty() ? spec : ta->file(), 0, ta->field(),
                   fmt::format("the timestamps say {:.4g} Hz ({} interval {:.4g} ms), the given rate is {:.6g} Hz "
                               "({:+.1f} %, tolerance {:.1f} %): drop the rate or fix it",
                               measured_hz, ta->bursty() ? "mean" : "median", dt_ns * 1e-6, given_hz, 100.0 * rel,
                               100.0 * tolerance));
}

// Per-sample bookkeeping of the run.
struct RunState {
  NavTrack track;
  std::array<std::size_t, 6> clipped_axis{};
  std::size_t clipped_samples = 0;
  std::size_t still_samples = 0;
  std::size_t swings = 0;  // moves of at least kMinSwing_s that followed a still period
  bool any_still = false, prev_still = false, have_detector = false;
  bool swing_pending = false;  // moving since swing_start_ns, after a still period
  std::int64_t swing_start_ns = 0;
  std::int64_t t_first = 0, t_last = 0;
  std::size_t n = 0;
  Eigen::Vector3d p_first = Eigen::Vector3d::Zero(), p_prev = Eigen::Vector3d::Zero();
  double distance_m = 0.0;
  /// The antenna of the fixes (p_nb_n + R_nb lever_arm_b) per track sample, for the outage errors: the
  /// fixes measure the antenna. Filled when outages are scheduled; p_nb_n for a navigator without a
  /// 3-D attitude.
  std::vector<Eigen::Vector3d> p_antenna;
};

struct Run {
  const NavigateRequest& q;
  nav::NavConfig cfg;
  std::unique_ptr<nav::Navigator> navigator;
  std::unique_ptr<Source> src;
  std::optional<nav::ImuConverter> conv;
  std::optional<io::TrajectoryCsvWriter> traj;
  bool keep = true;
  RunState st;
  bool rate_checked = false;
  std::size_t next_fix = 0;
  std::size_t fixes_used = 0, fixes_withheld = 0;
  bool smoothing = false;  // NavConfig::smoother "rts": the trajectory is written after the backward pass
  bool antenna = false;    // fill RunState::p_antenna (outages with fixes)

  Eigen::Vector3d antenna_of(const Eigen::Vector3d& p_nb_n, const std::optional<Eigen::Quaterniond>& q_nb) const {
    return q_nb ? Eigen::Vector3d(p_nb_n + *q_nb * q.fixes.front().lever_arm_b) : p_nb_n;
  }

  // Fixes up to the sample just pushed (Navigator::fix: no later than the last sample).
  void feed_fixes(std::int64_t t_ns) {
    for (; next_fix < q.fixes.size() && q.fixes[next_fix].t_ns <= t_ns; ++next_fix) {
      const nav::PositionFix& f = q.fixes[next_fix];
      if (st.n == 0 && f.t_ns < t_ns) continue;  // before the recording
      if (q.outages && !nav::gnss::fix_in_use(*q.outages, static_cast<double>(f.t_ns) * 1e-9)) {
        ++fixes_withheld;
        continue;
      }
      if (navigator->fix(f)) ++fixes_used;
    }
  }

  void push(const Frame& f, nav::ImuSample& s) {
    conv->convert(f, s);
    bool clipped = false;
    const nav::AxisMask axes = navigator->required_axes();
    for (std::size_t a = 0; a < 6; ++a) {
      if (!(axes & (1U << a))) continue;
      if ((a < 3 ? s.acc_clipped : s.gyro_clipped)[a % 3]) {
        ++st.clipped_axis[a];
        clipped = true;
      }
    }
    if (clipped) ++st.clipped_samples;
    try {
      navigator->push(s);
    } catch (const std::invalid_argument& e) {
      throw InputError(src->position().file, src->position_line(), "", e.what());
    }
    feed_fixes(s.t_ns);
    record(navigator->state_without_covariance(), s.t_ns);
    if (smoothing && st.n * nav::ins::RtsSmoother::kBytesPerNode > q.smoother_max_bytes)
      throw InputError(src->position().file, src->position_line(), "",
                       fmt::format("the smoother 'rts' keeps {} bytes per sample: {} samples exceed its {:.3g} GiB "
                                   "limit; split the recording, or use smoother: none",
                                   nav::ins::RtsSmoother::kBytesPerNode, st.n,
                                   static_cast<double>(q.smoother_max_bytes) / static_cast<double>(1U << 30)));
    if (q.progress && st.n % kProgressEvery == 0)
      q.progress("navigate " + q.source, st.n, q.source_options.frames_hint);
    if (!rate_checked && q.rate_hz) {
      const TimeAxisCheck* ta = src->time_axis();
      if (ta != nullptr && ta->settled()) {
        check_rate(*src, q.source, *q.rate_hz, q.rate_tolerance);
        rate_checked = true;
      }
    }
  }

  // A step of the instrumented foot: a move between still periods (or to the end of the record) that
  // lasts kMinSwing_s; shorter ones are the detector flickering at a stance edge.
  void end_swing(std::int64_t t_ns) {
    if (st.swing_pending && static_cast<double>(t_ns - st.swing_start_ns) * 1e-9 >= kMinSwing_s) ++st.swings;
    st.swing_pending = false;
  }

  void record(const nav::NavState& ns, std::int64_t t_ns) {
    const double yaw = navigator->heading_deg();
    if (st.n == 0) {
      st.t_first = t_ns;
      st.p_first = ns.p_nb_n;
    } else {
      st.distance_m += (ns.p_nb_n - st.p_prev).norm();
    }
    st.p_prev = ns.p_nb_n;
    st.t_last = t_ns;
    ++st.n;
    const bool still = ns.still;
    if (still) {
      ++st.still_samples;
      st.any_still = true;
      end_swing(t_ns);
    } else if (st.prev_still) {
      st.swing_pending = true;
      st.swing_start_ns = t_ns;
    }
    st.prev_still = still;
    const bool det = ns.zv_statistic.has_value();
    if (det) st.have_detector = true;
    if (traj && !smoothing) traj->push(t_ns, ns.p_nb_n, yaw);
    if (!keep) return;
    st.track.t_ns.push_back(t_ns);
    st.track.p_nb_n.push_back(ns.p_nb_n);
    st.track.yaw_deg.push_back(yaw);
    st.track.still.push_back(still);
    if (antenna) st.p_antenna.push_back(antenna_of(ns.p_nb_n, ns.q_nb));
    if (det || st.have_detector) {
      // Fill the samples before the first output so the vectors stay aligned with t_ns.
      st.track.detector_statistic.resize(st.track.t_ns.size() - 1, std::nan(""));
      st.track.detector_threshold.resize(st.track.t_ns.size() - 1, std::nan(""));
      st.track.detector_statistic.push_back(ns.zv_statistic.value_or(std::nan("")));
      st.track.detector_threshold.push_back(ns.zv_threshold.value_or(std::nan("")));
    }
  }
};

void check_request(const NavigateRequest& q, const nav::NavConfig& cfg) {
  if (q.source.empty()) throw RequestError("source", "no recording given");
  if (q.rate_hz && !(*q.rate_hz > 0.0 && std::isfinite(*q.rate_hz))) throw RequestError("rate_hz", "must be > 0 Hz");
  if (!(q.rate_tolerance > 0.0)) throw RequestError("rate_tolerance", "must be > 0");
  if (!nav::make_navigator(q.method, cfg))
    throw RequestError("method", "unknown method '" + q.method + "' (navigators: " + nav::navigator_list() + ")");
}

// The head of the record used for the start calibration: frames within align_s of the first.
std::vector<Frame> read_head(Source& src, double align_s) {
  std::vector<Frame> head;
  Frame f;
  while (src.next(f)) {
    head.push_back(f);
    if (static_cast<double>(f.t_ns - head.front().t_ns) * 1e-9 >= align_s) break;
  }
  return head;
}

void finish_checks(Run& r, NavigateResult& res) {
  const std::string& spec = r.q.source;
  if (r.st.n < 2)
    throw InputError(spec, r.src->position_line(), "",
                     "only " + std::to_string(r.st.n) + " sample(s): navigation needs at least 2 (one interval)");
  // The saturation policy (nav/saturation.hpp): a record with more clipped samples than
  // max_clipped_fraction is bad input. Counted on the axes the method uses: a clipped axis it ignores
  // costs nothing.
  const double clipped = static_cast<double>(r.st.clipped_samples) / static_cast<double>(r.st.n);
  if (r.st.clipped_samples == r.st.n || clipped > r.cfg.saturation.max_clipped_fraction) {
    const auto worst = static_cast<std::size_t>(std::max_element(r.st.clipped_axis.begin(), r.st.clipped_axis.end()) -
                                                r.st.clipped_axis.begin());
    throw InputError(spec, 0, channel_name(r.src->layout(), *r.conv, worst),
                     fmt::format("{} of the {} samples ({:.1f} %) are clipped (saturated) on an axis the method uses, "
                                 "more than saturation.max_clipped_fraction = {:.3g}: nothing trustworthy to navigate "
                                 "(sensor range too small, or a wrong unit or scale)",
                                 r.st.clipped_samples, r.st.n, 100.0 * clipped, r.cfg.saturation.max_clipped_fraction));
  }
  if (r.q.rate_hz && !r.rate_checked) check_rate(*r.src, spec, *r.q.rate_hz, r.q.rate_tolerance);
  if (r.st.clipped_samples > 0)
    res.notes.push_back(fmt::format("{} of {} samples ({:.2f} %) have a clipped axis", r.st.clipped_samples, r.st.n,
                                    100.0 * static_cast<double>(r.st.clipped_samples) / static_cast<double>(r.st.n)));
  if (const TimeAxisCheck* ta = r.src->time_axis()) {
    if (!ta->gaps().empty())
      res.notes.push_back(fmt::format(
          "{} time gap(s) in the record (the longest {:.3g} s)", ta->gaps().size(),
          static_cast<double>(std::max_element(ta->gaps().begin(), ta->gaps().end(),
                                               [](const TimeGap& a, const TimeGap& b) { return a.dt_ns < b.dt_ns; })
                                  ->dt_ns) *
              1e-9));
    if (ta->duplicates() > 0)
      res.notes.push_back(fmt::format("{} repeated timestamp(s) in the record", ta->duplicates()));
  }
  if (const io::RetimeInfo* rt = io::retime_info(*r.src)) {
    res.retime = *rt;
    res.notes.push_back(io::retime_note(*rt));
  }
}

void summarise(Run& r, NavigateResult& res) {
  r.end_swing(r.st.t_last);
  const nav::NavState ns = r.navigator->state();
  res.samples = r.st.n;
  res.duration_s = static_cast<double>(r.st.t_last - r.st.t_first) * 1e-9;
  res.first_t_ns = r.st.t_first;
  res.final_position_m = ns.p_nb_n;
  res.final_heading_deg = r.navigator->heading_deg();
  res.distance_travelled_m = r.st.distance_m;
  res.return_to_start_m = (ns.p_nb_n - r.st.p_first).norm();
  res.clipped_samples = r.st.clipped_samples;
  if (r.st.any_still || r.st.have_detector)
    res.stance_fraction = static_cast<double>(r.st.still_samples) / static_cast<double>(r.st.n);
  if (const auto k = r.navigator->steps())
    res.steps = *k;
  else if (res.stance_fraction)
    res.steps = r.st.swings;
  const TimeAxisCheck* ta = r.src->time_axis();
  if (ta && ta->nominal_dt_ns() > 0.0)
    res.rate_hz = 1e9 / ta->nominal_dt_ns();
  else if (res.duration_s > 0.0)
    res.rate_hz = static_cast<double>(r.st.n - 1) / res.duration_s;
}

struct ReferenceTrackZDown {
  std::string name;
  std::vector<std::int64_t> t_ns;
  std::vector<Eigen::Vector3d> p_n;  // m, a z-down frame
};

// Metrics against the reference, and the reference turned into the estimate's frame for the figure
// (the inverse of the alignment that turns the estimate onto the reference).
void compare_reference(const io::ReferenceTrack& ref_in, const NavTrack& tr, NavigateResult& res,
                       std::vector<Eigen::Vector3d>& ref_aligned) {
  if (ref_in.t_ns.size() != ref_in.p_m.size())
    throw std::invalid_argument("reference: times and positions differ in size");
  // z up (VICON): z negated so that heights compare; x and y as they are, the plane the publisher
  // compares in (PyShoe trial 2017-11-22-11-22-03 with zupt-ins: 2-D ARMSE 0.23 m so, 0.92 m with y
  // negated too, a mirrored track).
  const bool z_up = ref_in.frame.find("z up") != std::string::npos;
  ReferenceTrackZDown ref{ref_in.file, ref_in.t_ns, {}};
  for (const auto& p : ref_in.p_m) ref.p_n.push_back(z_up ? Eigen::Vector3d(p.x(), p.y(), -p.z()) : p);
  const nav::PairedTracks pr = nav::pair_tracks(tr.t_ns, tr.p_nb_n, ref.t_ns, ref.p_n);
  if (pr.est.empty()) throw InputError(ref.name, 0, "", "the reference track does not overlap the recording in time");
  ReferenceMetrics m;
  m.name = ref.name;
  m.armse = nav::armse_2d(pr.est, pr.ref);
  m.course_drift_deg_per_min = nav::course_drift_deg_per_min(pr.t_ns, pr.est, pr.ref);
  m.points = pr.est.size();
  const double c = std::cos(-m.armse.rotation_rad), s = std::sin(-m.armse.rotation_rad);
  const Eigen::Vector3d g0 = pr.ref.front(), e0 = pr.est.front();
  ref_aligned.clear();
  for (const auto& g : ref.p_n) {
    const Eigen::Vector3d d = g - g0;
    ref_aligned.emplace_back(e0.x() + c * d.x() - s * d.y(), e0.y() + s * d.x() + c * d.y(), e0.z() + d.z());
  }
  res.reference = std::move(m);
}

// NavConfig::smoother "rts": the kept track, from the end of the navigator's alignment on, is replaced
// by the smoothed states (matched by time; nav/rts_smoother.hpp), and the path length is measured on it.
// The final position is the filter's: smoothing does not change the last state.
void apply_smoother(Run& r, NavigateResult& res) {
  const std::vector<nav::NavState> sm = r.navigator->smoothed_track();
  NavTrack& tr = r.st.track;
  std::size_t j = 0;
  for (std::size_t i = 0; i < tr.size() && j < sm.size(); ++i) {
    while (j < sm.size() && sm[j].t_ns < tr.t_ns[i]) ++j;
    if (j == sm.size() || sm[j].t_ns != tr.t_ns[i]) continue;
    tr.p_nb_n[i] = sm[j].p_nb_n;
    ++res.smoothed_samples;
    tr.yaw_deg[i] = sm[j].psi_nb * 180.0 / std::numbers::pi;
    if (r.antenna) r.st.p_antenna[i] = r.antenna_of(sm[j].p_nb_n, sm[j].q_nb);
  }
  double distance = 0.0;
  for (std::size_t i = 1; i < tr.size(); ++i) distance += (tr.p_nb_n[i] - tr.p_nb_n[i - 1]).norm();
  res.distance_travelled_m = distance;
  if (r.traj)
    for (std::size_t i = 0; i < tr.size(); ++i) r.traj->push(tr.t_ns[i], tr.p_nb_n[i], tr.yaw_deg[i]);
}

// Offline steps (detector "auto", smoother "rts") need the whole recording: a device streams until stopped.
void require_recording(const Run& r, const std::string& what, const std::string& causal) {
  if (dynamic_cast<const PollingSource*>(r.src.get()) != nullptr)
    throw RequestError("source", what + " from a whole recording; '" + r.q.source +
                                     "' is a device that streams until stopped: record it first, or use " + causal);
}

// Detector "auto": the whole recording is read into head (so that the run after it pushes the same
// frames), converted, and every candidate threshold is run over it (nav/zupt_tuning.hpp).
nav::ThresholdChoice choose_threshold(Run& r, std::vector<Frame>& head, const nav::NavInit& init) {
  require_recording(r, "the detector 'auto' chooses its threshold", "the causal 'adaptive' detector");
  Frame f;
  while (r.src->next(f)) head.push_back(f);
  std::vector<nav::ImuSample> samples(head.size());
  for (std::size_t i = 0; i < head.size(); ++i) r.conv->convert(head[i], samples[i]);
  std::function<void(std::size_t, std::size_t)> progress;
  if (r.q.progress)
    progress = [&r](std::size_t done, std::size_t total) {
      r.q.progress("detector auto: threshold " + std::to_string(done) + " of " + std::to_string(total) + ", " +
                       r.q.source,
                   done, total);
    };
  try {
    return nav::choose_zupt_threshold(samples, r.cfg, init, progress);
  } catch (const std::invalid_argument& e) {
    throw InputError(r.q.source, 0, "", e.what());
  }
}

}  // namespace

nav::NavConfig effective_config(const NavigateRequest& q, std::optional<io::ChannelMap>* channel_map) {
  nav::NavConfig cfg = q.config;
  std::optional<io::ChannelMap> map;
  for (const auto& f : q.config_files) cfg = io::load_nav_config(f, cfg, &map);
  if (channel_map) *channel_map = map;
  if (q.rate_hz) cfg.rate_hz = *q.rate_hz;
  return cfg;
}

NavigateResult navigate(const NavigateRequest& q) {
  std::optional<io::ChannelMap> config_map;
  nav::NavConfig cfg = effective_config(q, &config_map);
  // detector "auto": the zupt-ins filter with a SHOE threshold chosen from this recording (below).
  const bool auto_detector = cfg.detector.kind == nav::kAutoDetector;
  if (auto_detector) {
    if (q.method != "zupt-ins")
      throw RequestError("method", "the detector 'auto' (detector kind in the configuration) needs method zupt-ins, not '" +
                                       q.method + "'");
    if (cfg.detector.threshold != 0.0)
      throw InputError(q.config_files.empty() ? "<config>" : q.config_files.back().string(), 0, "detector.threshold",
                       "the detector 'auto' chooses the threshold itself: leave it 0 (threshold_floor and "
                       "threshold_ceiling bound the search)");
    cfg.detector.kind = "shoe";
  }
  NavigateRequest req = q;
  if (!req.rate_hz && cfg.rate_hz > 0.0) req.rate_hz = cfg.rate_hz;  // a rate in the config is checked too
  check_request(req, cfg);
  try {
    cfg.front_end.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(q.config_files.empty() ? "<config>" : q.config_files.back().string(), 0, "front_end", e.what());
  }
  Run r{req,
        cfg,
        nav::make_navigator(req.method, cfg),
        nullptr,
        std::nullopt,
        std::nullopt,
        req.keep_track || req.plot_out.has_value() || req.reference.has_value() || req.outages.has_value(),
        {},
        false,
        0,
        0,
        0};
  r.smoothing = cfg.smoother == "rts";
  if (r.smoothing && !r.navigator->smooths())
    throw RequestError("method", "the smoother 'rts' (smoother in the configuration) needs method ins or zupt-ins, not '" +
                                     req.method + "'");
  if (r.smoothing) r.keep = true;
  r.antenna = req.outages.has_value() && !req.fixes.empty();
  io::SourceOptions so = req.source_options;
  if (req.rate_hz && !so.table_rate_hz) so.table_rate_hz = req.rate_hz;
  if (!so.channel_map) so.channel_map = config_map;
  so.adc_bits = cfg.front_end.adc_bits;  // counts are range-checked against the front end in use
  r.src = io::open_source(req.source, so);
  const Layout& layout = r.src->layout();
  r.conv.emplace(layout, cfg.front_end, req.source);
  r.conv->require(r.navigator->required_axes(), r.navigator->needs_counts());
  if (r.smoothing) require_recording(r, "the smoother 'rts' smooths a track", "smoother: none");

  std::vector<Frame> head = read_head(*r.src, cfg.align_s);
  if (head.empty()) throw InputError(req.source, 0, "", "no samples");
  nav::NavInit init;
  init.t_ns = head.front().t_ns;
  r.navigator->reset(init);
  // A navigator that cannot re-estimate its biases gets the start calibration (report 5.3).
  if (!r.navigator->recalibrate())
    init.calibration = head_calibration(head, layout, *r.conv, r.navigator->required_axes());
  r.navigator->reset(init);
  r.conv->set_calibration(init.calibration);

  NavigateResult res;
  res.method = req.method;
  res.source = req.source;
  res.calibration = init.calibration;
  if (req.trajectory_out) r.traj.emplace(*req.trajectory_out);
  nav::ImuSample s;
  if (auto_detector) {
    res.detector_choice = choose_threshold(r, head, init);
    r.cfg.detector.threshold = res.detector_choice->threshold;
    r.navigator = nav::make_navigator(req.method, r.cfg);
    r.navigator->reset(init);
    for (const Frame& f : head) r.push(f, s);
  } else {
    for (const Frame& f : head) r.push(f, s);
    Frame f;
    while (r.src->next(f)) r.push(f, s);
  }
  finish_checks(r, res);
  summarise(r, res);
  if (r.smoothing) apply_smoother(r, res);
  res.fixes_used = r.fixes_used;
  res.fixes_withheld = r.fixes_withheld;
  if (req.outages && !req.fixes.empty() && r.keep)
    res.outage_report = nav::gnss::outage_end_errors(*req.outages, r.st.track.t_ns, r.st.p_antenna, req.fixes);
  if (r.smoothing && res.outage_report)
    res.notes.push_back("smoother rts: the outage errors are those of the smoothed track, which uses the fixes after "
                        "each outage (a post-processed bridge, not a coast)");
  std::vector<Eigen::Vector3d> ref_aligned;
  if (req.reference) compare_reference(*req.reference, r.st.track, res, ref_aligned);
  if (r.keep && res.samples > 1)
    res.still_heading_drift_deg_per_min =
        nav::still_heading_drift_deg_per_min(r.st.track.t_ns, r.st.track.yaw_deg, r.st.track.still);
  // The figure first: a failure to draw leaves no trajectory file either.
  if (req.plot_out) {
    detail::write_navigate_plot(*req.plot_out, res, r.st.track, req.reference ? req.reference->file : "",
                                req.reference ? req.reference->t_ns : std::vector<std::int64_t>{}, ref_aligned);
    res.files.push_back(*req.plot_out);
  }
  if (r.traj) {
    r.traj->close();
    res.files.push_back(*req.trajectory_out);
  }
  if (req.keep_track) res.track = std::move(r.st.track);
  return res;
}

}  // namespace memsnav::app
