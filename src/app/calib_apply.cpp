#include "memsnav/app/calib_apply.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <sstream>

#include "memsnav/calib/static_detect.hpp"
#include "memsnav/io/atomic_file.hpp"
#include "memsnav/io/calib_report.hpp"
#include "memsnav/io/calibration_file.hpp"

namespace memsnav::app {

ApplyResult calib_apply(const ApplyRequest& q) {
  const io::CalibrationRecord cr =
      !q.store.empty() ? io::CalibrationStore(q.store).load(q.calibration) : io::read_calibration(q.calibration);
  const calib::TriadModel am = io::triad_from_record(cr, "acc", q.calibration);
  const bool has_g = cr.matrices.count("gyro_T") > 0;
  calib::TriadModel gm;
  if (has_g) gm = io::triad_from_record(cr, "gyro", q.calibration);
  io::ImuRecording rec = read_imu(q.input);
  const bool uniform = q.uniform_dt || resolve_imu_format(q.input.format, q.input.file) == "mpu6050";
  if (uniform) io::make_uniform_time(rec);
  ApplyResult r;
  r.calibration_id = q.calibration;
  r.samples = rec.t_s.size();
  r.has_gyro = has_g && !rec.gyro.empty();
  const bool rebias = r.has_gyro && q.gyro_bias_from_first_s > 0.0;
  if (rebias) {  // turn-on bias: re-estimated from the first seconds of this recording
    std::size_t n = 0;
    while (n < rec.t_s.size() && rec.t_s[n] - rec.t_s.front() < q.gyro_bias_from_first_s) ++n;
    gm.b = calib::interval_mean(rec.gyro, {0, std::max<std::size_t>(n, 1)});
  }
  std::ostringstream os;
  os << "# calibration_id: " << q.calibration << "\n# calibration_method: " << cr.method << "\n# sensor_serial: " << cr.sensor_serial
     << "\n# source: " << rec.name << "\n# time_base: " << (uniform ? "sample index x mean dt" : "recorded") << "\n";
  if (rebias) os << "# gyro_bias_from_first_s: " << q.gyro_bias_from_first_s << "\n";
  os << "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2";
  if (r.has_gyro) os << ",gyro_x_radps,gyro_y_radps,gyro_z_radps";
  os << "\n";
  Eigen::Quaterniond qr = Eigen::Quaterniond::Identity();
  for (std::size_t i = 0; i < rec.t_s.size(); ++i) {
    const Eigen::Vector3d f = am.apply(rec.acc[i]);
    os << fmt::format("{:.6f},{:.6f},{:.6f},{:.6f}", rec.t_s[i], f(0), f(1), f(2));
    if (r.has_gyro) {
      const Eigen::Vector3d w = gm.apply(rec.gyro[i]);
      os << fmt::format(",{:.7f},{:.7f},{:.7f}", w(0), w(1), w(2));
      if (i + 1 < rec.t_s.size()) {
        const Eigen::Vector3d th = w * (rec.t_s[i + 1] - rec.t_s[i]);
        r.integrated_rad += th;
        if (th.norm() > 0) qr = qr * Eigen::Quaterniond(Eigen::AngleAxisd(th.norm(), th.normalized()));
      }
    }
    os << "\n";
  }
  r.net_rotation_rad = Eigen::AngleAxisd(qr).angle();
  if (!q.out.empty()) io::write_file_atomic(q.out, os.str());
  return r;
}

}  // namespace memsnav::app
