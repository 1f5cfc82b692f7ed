#pragma once
// Output side of `memsnav calib`: JSON summaries, gnuplot figures and CalibrationRecord conversion for
// the multi-position / tumble / rate-table / thermal results (core results in memsnav/calib/*).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "memsnav/calib/multi_position.hpp"
#include "memsnav/calib/rate_table.hpp"
#include "memsnav/calib/thermal.hpp"
#include "memsnav/io/calibration_file.hpp"

namespace memsnav::io {

/// Escape text for a gnuplot enhanced-mode title (file names with '_' would turn into subscripts).
std::string plot_text(const std::string& s);

nlohmann::json to_json(const calib::TriadModel& m);
nlohmann::json to_json(const calib::FitDiagnostics& d);
nlohmann::json multi_position_json(const calib::MultiPositionResult& r, const calib::MultiPositionOptions& o);

/// Figures: <dir>/mp_pose_norms.png (|a| - g per pose, before/after), mp_coverage.png (gravity
/// directions, both hemispheres), mp_static_detection.png (variance measure vs threshold), and
/// mp_gyro_residual.png when the gyro was fitted. Returns the files written.
std::vector<std::filesystem::path> multi_position_plots(const std::filesystem::path& dir,
                                                        const calib::MultiPositionResult& r,
                                                        const std::vector<double>& t_s, double gravity_mps2,
                                                        const std::string& subtitle);

/// Record of a multi-position result: parameters acc_bias_{x,y,z}_counts, acc_scale_{x,y,z}_per_count
/// (m/s^2 per count), acc_misalign_{yz,zy,zx}_rad, gyro_bias_*_counts, gyro_scale_*_per_count (rad/s
/// per count), gyro_misalign_*_rad, fit residuals; matrices acc_T, acc_K, acc_b, gyro_T, gyro_K, gyro_b.
CalibrationRecord multi_position_record(const calib::MultiPositionResult& r, const std::string& serial,
                                        const std::string& profile, std::vector<SourceRecording> sources);
/// TriadModel "acc" or "gyro" from a record's matrices (<prefix>_T, _K, _b); InputError if absent.
calib::TriadModel triad_from_record(const CalibrationRecord& rec, const std::string& prefix, const std::string& where);

}  // namespace memsnav::io
