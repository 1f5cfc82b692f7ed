#pragma once
// The `navigate` job: one recording through one navigator, by name (nav::navigators(): legacy, planar,
// and every method registered later: planar-ekf, pdr, zupt-ins, ins). Reads through the one reading path
// (io::open_source), converts each frame with nav::ImuConverter, and returns the summary and the track.
//
// Checks before a number is trusted (InputError naming the file and the field, exit 2 from the CLI):
//  * the method's axes are present (ImuConverter::require: the missing channel is the field);
//  * a given rate (rate_hz, or NavConfig::rate_hz) agrees with the timestamps within rate_tolerance
//    (field: the time column);
//  * no more than SaturationConfig::max_clipped_fraction of the samples are clipped on an axis the
//    method uses (field: the channel clipped most).
// Calibration at the start: a navigator that does not estimate its biases itself (recalibrate() returns
// false: legacy, planar) is reset with the mean of the first NavConfig::align_s of the record as the
// calibration in force (analog axes: zero-input volts; SI axes: acc x, y and the gyros), the report's
// "average the first points" (5.3); every sample is navigated.
// Outputs (trajectory CSV, figure) are written only when the whole run succeeded.
// NavConfig::smoother "rts" (ins, zupt-ins; a recorded file, not a device): after the forward pass the
// track is replaced by the smoothed one (nav/rts_smoother.hpp), and the path length, the reference
// metrics, the outage errors, the trajectory CSV and the figure are those of the smoothed track; the
// final position is the filter's (the two agree at the last sample).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/app/request.hpp"
#include "memsnav/io/reference.hpp"
#include "memsnav/io/retimed_source.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/nav/evaluation.hpp"
#include "memsnav/nav/gnss_outage.hpp"
#include "memsnav/nav/navigator.hpp"
#include "memsnav/nav/zupt_tuning.hpp"

namespace memsnav::app {

/// A navigated track, one entry per sample (n frame, docs/conventions.md).
struct NavTrack {
  std::vector<std::int64_t> t_ns;
  std::vector<Eigen::Vector3d> p_nb_n;  ///< m
  std::vector<double> yaw_deg;          ///< heading, deg, clockwise positive
  std::vector<bool> still;              ///< the navigator's still flag (NavState::still)
  /// The navigator's stance-detector statistic and threshold per sample (dimensionless,
  /// nav/zero_velocity.hpp); empty when the navigator has no detector.
  std::vector<double> detector_statistic;
  std::vector<double> detector_threshold;
  std::size_t size() const { return t_ns.size(); }
};

struct NavigateRequest {
  std::string source;                               ///< io::open_source spec (FILE, csv:FILE, pyshoe:FILE.mat, ...)
  io::SourceOptions source_options;                 ///< table options (column units, time column, ...)
  std::string method = "zupt-ins";                  ///< navigator name
  nav::NavConfig config;                            ///< base configuration (built-in defaults)
  std::vector<std::filesystem::path> config_files;  ///< YAML (io/nav_config.hpp), applied in order on top
  /// Sample rate, Hz (> 0): the times of a table without a time column, else checked against the
  /// timestamps. Overrides NavConfig::rate_hz.
  std::optional<double> rate_hz;
  double rate_tolerance = 0.05;  ///< allowed |median-interval rate / given rate - 1|
  /// A known answer (io/reference.hpp: PyShoe gt, RTK fixes, a trajectory CSV) for the metrics and the
  /// figure. A reference in a z-up frame (VICON) has its z negated (heights compare); x and y are
  /// compared as they are, in the plane, as the publisher does.
  std::optional<io::ReferenceTrack> reference;
  /// Position fixes in n (e.g. io::position_fixes of an RTKLIB .pos), sorted by time: each is given to
  /// the navigator (Navigator::fix) after the first sample at or after its time, unless an outage of
  /// `outages` covers it.
  std::vector<nav::PositionFix> fixes;
  std::optional<nav::gnss::OutageSchedule> outages;     ///< GNSS removed on a schedule (nav/gnss_outage.hpp)
  std::optional<std::filesystem::path> trajectory_out;  ///< t_s,x_m,y_m,z_m,yaw_deg
  std::optional<std::filesystem::path> plot_out;        ///< .png or .svg (gnuplot)
  /// false: only the summary; the track is then not returned, and kept in memory only when a figure or
  /// a reference needs it (metrics that need it are left out: still_heading_drift_deg_per_min).
  bool keep_track = true;
  ProgressFn progress;  ///< ("navigate FILE", samples so far, frames expected or 0)
  /// NavConfig::smoother "rts" keeps about nav::ins::RtsSmoother::kBytesPerNode bytes per sample: a
  /// recording that would need more than this is refused (InputError naming the source) when it gets
  /// there, instead of exhausting memory. Bytes; default 2 GiB (about 1e6 samples: 87 min at 200 Hz).
  std::size_t smoother_max_bytes = std::size_t{2} << 30;
};

/// The track against a reference (nav/evaluation.hpp), on the reference's samples inside the track.
struct ReferenceMetrics {
  std::string name;                                ///< the reference's file
  nav::Armse2d armse;                              ///< PyShoe-aligned 2-D ARMSE, m
  std::optional<double> course_drift_deg_per_min;  ///< slope of the course error, deg/min
  std::size_t points = 0;                          ///< reference samples used
};

struct NavigateResult {
  std::string method;
  std::string source;
  std::size_t samples = 0;
  double duration_s = 0.0;                                     ///< last minus first sample time, s
  std::int64_t first_t_ns = 0;                                 ///< time of the first sample (record clock), ns
  Eigen::Vector3d final_position_m = Eigen::Vector3d::Zero();  ///< n frame, m
  double final_heading_deg = 0.0;                              ///< clockwise positive, deg
  double distance_travelled_m = 0.0;                           ///< 3-D path length, m
  double return_to_start_m = 0.0;                              ///< |p_end - p_start|, m
  /// Fraction of samples flagged still (0..1); nullopt when the navigator never flags stillness and
  /// has no detector.
  std::optional<double> stance_fraction;
  /// Steps: the navigator's own count (pdr), else the number of moves of at least 0.1 s that follow a
  /// still period (a foot-mounted unit: the strides of that foot); nullopt when there are no still flags.
  std::optional<std::size_t> steps;
  double rate_hz = 0.0;             ///< measured from the timestamps (median interval), Hz
  std::size_t clipped_samples = 0;  ///< samples with a clipped axis the method uses
  /// Set when the times were rebuilt from the rate (time policy rate, io/retimed_source.hpp).
  std::optional<io::RetimeInfo> retime;
  /// Heading change while still, deg/min (nav::still_heading_drift_deg_per_min); nullopt without
  /// 1 s of still time or when the track is not kept.
  std::optional<double> still_heading_drift_deg_per_min;
  std::optional<ReferenceMetrics> reference;  ///< when the request has a reference
  std::size_t fixes_used = 0;                 ///< fixes the navigator accepted (Navigator::fix true)
  std::size_t fixes_withheld = 0;             ///< fixes inside an outage
  /// Horizontal error at the end of each outage against all the fixes (with outages and a kept track),
  /// of the antenna the fixes measure (the track plus R_nb times the first fix's lever_arm_b).
  std::optional<nav::gnss::OutageReport> outage_report;
  /// Detector "auto": the threshold chosen and every candidate's residual (nav/zupt_tuning.hpp).
  std::optional<nav::ThresholdChoice> detector_choice;
  /// NavConfig::smoother "rts": track samples replaced by smoothed states (those after the navigator's
  /// alignment); 0 without smoothing.
  std::size_t smoothed_samples = 0;
  nav::ImuCalibration calibration;           ///< calibration in force at reset
  NavTrack track;                            ///< empty when !keep_track
  std::vector<std::string> notes;            ///< things a user should know (clipped samples, time gaps)
  std::vector<std::filesystem::path> files;  ///< outputs written
};

/// Run the job. RequestError (field "method", "rate_hz", "source", "config_files[i]") for a bad request;
/// InputError (file, line, field) for bad data or configuration.
NavigateResult navigate(const NavigateRequest& request);

/// The configuration a request runs with: request.config with request.config_files applied in order
/// (InputError naming the file, line and key for a bad file). channel_map, when given, receives the
/// last `channel_map:` of the files (used when request.source_options has none).
nav::NavConfig effective_config(const NavigateRequest& request, std::optional<io::ChannelMap>* channel_map = nullptr);

}  // namespace memsnav::app
