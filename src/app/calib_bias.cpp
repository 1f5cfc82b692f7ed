#include "memsnav/app/calib_bias.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <stdexcept>

#include "memsnav/app/calib_input.hpp"
#include "memsnav/nav/imu_sample.hpp"
#include "memsnav/app/request.hpp"
#include "memsnav/calib/tumble.hpp"
#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/io/calibration_file.hpp"
#include "memsnav/io/profile_yaml.hpp"

namespace memsnav::app {
namespace {

std::string resolve_format(const BiasRequest& q) {
  if (q.format != "auto") return q.format;
  if (!q.acc_cols.empty()) return "csv";
  if (std::filesystem::path(q.file).extension() == ".mat") return "imu_tk";
  if (is_source_spec(q.file)) return "testbed";  // legacy folder, sim:..., legacy:DIR, csv:FILE
  return is_mpu6050_file(q.file) ? "mpu6050" : "testbed";
}

std::string save(io::CalibrationRecord cr, const BiasRequest& q) {
  if (q.store.empty()) return "";
  if (q.serial.empty()) throw RequestError("serial", "required when storing the result");
  cr.sensor_serial = q.serial;
  return io::CalibrationStore(q.store).save(cr);
}

void testbed_bias(const BiasRequest& q, BiasResult& r) {
  const auto tb = io::load_testbed(q.testbed);
  const ChannelRecording rec = read_channel_recording(q.file, tb, q.legacy_channel);
  const int n = q.points > 0 ? q.points : tb.calibration_points;
  std::vector<calib::ChannelBias> out;
  if (rec.layout.size() == 1) {
    out.push_back(channel_mean(rec, rec.layout.channels[0].name, n, tb.adc));
  } else {
    try {
      const auto rb = calib::report_bias(rec.frames, rec.layout, n, !q.same_window, {}, tb.adc);
      out = {rb.gyro, rb.acc_x, rb.acc_y};
    } catch (const std::invalid_argument& e) {
      throw InputError(rec.file, 0, "", e.what());
    }
  }
  io::CalibrationRecord cr;
  cr.profile = tb.name;
  cr.method = "bias-average";
  cr.sources.push_back(io::describe_source(q.file, "still"));
  for (const auto& b : out) {
    const std::string ax = axis_of(b.channel);
    const auto unit = rec.layout.channels[*rec.layout.find(b.channel)].unit;
    nav::FrontEnd fe;  // the ADC of the test bed: the one counts/volts -> V conversion
    fe.adc_bits = tb.adc.bits;
    fe.vref_V = tb.adc.vref_V;
    const double std_V = nav::to_volts(unit, b.stddev, fe);
    cr.parameters.emplace_back(ax + "_bias_V", b.mean_V);
    cr.parameters.emplace_back(ax + "_bias_std_V", std_V);
    cr.parameters.emplace_back(ax + "_window_first", static_cast<double>(b.used.begin));
    cr.parameters.emplace_back(ax + "_window_count", static_cast<double>(b.used.size()));
    r.channels.push_back({b, b.channel.substr(ax.size() + 1), std_V});
  }
  cr.notes.push_back(fmt::format("{} samples per channel{}", n, q.same_window ? ", same window" : ", gyro first then accelerometers"));
  r.points = n;
  r.same_window = q.same_window;
  r.calibration_id = save(cr, q);
}

void imu_bias(const BiasRequest& q, BiasResult& r) {
  ImuInput in;
  in.file = q.file;
  in.format = r.format;
  in.gyro_file = q.gyro_file;
  in.t_col = q.t_col;
  in.acc_cols = q.acc_cols;
  in.gyro_cols = q.gyro_cols;
  const io::ImuRecording rec = read_imu(in);
  const bool mpu = r.format == "mpu6050";
  r.acc.K = !q.acc_scale.empty() ? per_axis(q.acc_scale, "acc_scale") : Eigen::Vector3d::Constant(mpu ? *nav::to_si(Unit::g, 1.0) : 1.0);
  r.acc.b.setZero();
  r.gyro.K = !q.gyro_scale.empty() ? per_axis(q.gyro_scale, "gyro_scale")
             : mpu                 ? mpu6050_gyro_scale()
                                   : Eigen::Vector3d::Ones();
  if (rec.gyro.empty()) throw InputError(rec.name, 0, "", "recording has no gyro columns");
  const std::size_t n = q.points > 0 ? static_cast<std::size_t>(q.points) : rec.gyro.size();
  if (n > rec.gyro.size())
    throw InputError(rec.name, 0, "", fmt::format("needs {} samples, recording has {}", n, rec.gyro.size()));
  Eigen::Vector3d sem;
  calib::interval_stats(rec.gyro, {0, n}, 0, r.gyro.b, r.gyro_std, sem);
  r.acc_mean = calib::interval_mean(rec.acc, {0, n});
  r.samples = rec.t_s.size();
  r.points = static_cast<int>(n);
  r.duration_s = rec.t_s.back() - rec.t_s.front();
  if (q.store.empty()) return;
  io::CalibrationRecord cr;
  cr.profile = q.profile;
  cr.method = "still-bias";
  cr.sources.push_back(io::describe_source(q.file, "still"));
  const char* ax[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) cr.parameters.emplace_back(std::string("gyro_bias_") + ax[k] + "_counts", r.gyro.b(k));
  for (int k = 0; k < 3; ++k) cr.parameters.emplace_back(std::string("gyro_scale_") + ax[k] + "_radps_per_count", r.gyro.K(k));
  cr.matrices["acc_T"] = r.acc.T;
  cr.matrices["acc_K"] = r.acc.K;
  cr.matrices["acc_b"] = r.acc.b;
  cr.matrices["gyro_T"] = r.gyro.T;
  cr.matrices["gyro_K"] = r.gyro.K;
  cr.matrices["gyro_b"] = r.gyro.b;
  cr.notes.push_back("gyro bias = mean of a still recording; scales nominal (not fitted); model y = T K (raw - b)");
  r.calibration_id = save(cr, q);
}

}  // namespace

BiasResult calib_bias(const BiasRequest& q) {
  if (q.points < 0) throw RequestError("points", "must be >= 1 (0 = default)");
  if (!q.store.empty() && q.serial.empty()) throw RequestError("serial", "required when storing the result");
  BiasResult r;
  r.format = resolve_format(q);
  if (r.format == "testbed") testbed_bias(q, r);
  else if (r.format == "imu_tk" || r.format == "mpu6050" || r.format == "csv") imu_bias(q, r);
  else throw RequestError("format", "unknown format '" + r.format + "' (auto, testbed, imu_tk, mpu6050, csv)");
  return r;
}

}  // namespace memsnav::app
