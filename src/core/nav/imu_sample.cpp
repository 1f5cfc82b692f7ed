#include "memsnav/nav/imu_sample.hpp"

#include <cmath>
#include <stdexcept>
#include <string_view>

#include "memsnav/core/error.hpp"
#include "memsnav/core/units.hpp"
#include "memsnav/legacy/params.hpp"

namespace memsnav::nav {

double FrontEnd::volts_per_count() const {
  return vref_V / static_cast<double>((std::int64_t{1} << adc_bits) - 1);
}

void FrontEnd::validate() const {
  if (adc_bits < 1 || adc_bits > 31) throw std::invalid_argument("adc_bits must be 1..31, got " + std::to_string(adc_bits));
  if (!(vref_V > 0.0) || !std::isfinite(vref_V)) throw std::invalid_argument("vref_V must be finite and > 0");
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(acc_sf_V_per_g[i]) || acc_sf_V_per_g[i] == 0.0 || !std::isfinite(gyro_sf_V_per_dps[i]) ||
        gyro_sf_V_per_dps[i] == 0.0)
      throw std::invalid_argument("sensitivities must be finite and non-zero");
}

FrontEnd front_end(const legacy::Params& p) {
  FrontEnd f;
  f.adc_bits = p.adc_bits;
  f.vref_V = p.vref_V;
  f.acc_sf_V_per_g = Eigen::Vector3d(p.acc_x_sf_V_per_g, p.acc_y_sf_V_per_g, p.acc_x_sf_V_per_g);
  f.gyro_sf_V_per_dps = Eigen::Vector3d::Constant(p.gyro_sf_V_per_dps);
  return f;
}

FrontEnd front_end(const sensor::TestBedConfig& tb) { return front_end(legacy::params_from_testbed(tb)); }

ImuCalibration calibration_from(const legacy::Bias& b) {
  ImuCalibration c;
  c.acc_zero_V = Eigen::Vector3d(b.acc_x_V, b.acc_y_V, 0.0);
  c.gyro_zero_V = Eigen::Vector3d(0.0, 0.0, b.gyro_V);
  return c;
}

legacy::Bias legacy_bias(const ImuCalibration& c) {
  return legacy::Bias{c.acc_zero_V.x(), c.acc_zero_V.y(), c.gyro_zero_V.z()};
}

namespace {

constexpr std::array<std::string_view, 6> kStems{"acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"};

bool is_analog(Unit u) { return u == Unit::counts || u == Unit::V || u == Unit::mV; }

// Rank of a channel's unit for an axis (lower is preferred), or -1 when it cannot serve the axis:
// raw counts, then volts, millivolts, then any physical unit of the axis's quantity (unit table).
int rank(std::size_t axis, Unit u) {
  if (u == Unit::counts) return 0;
  if (u == Unit::V) return 1;
  if (u == Unit::mV) return 2;
  const UnitInfo ui = unit_info(u);
  const Quantity q = axis < 3 ? Quantity::acceleration : Quantity::angular_rate;
  return ui.physical && ui.quantity == q ? 3 : -1;
}

}  // namespace

double to_volts(Unit u, double v, const FrontEnd& fe) {
  switch (u) {
    case Unit::counts: return v * fe.volts_per_count();
    case Unit::V: return v;
    case Unit::mV: return units::mV_to_V(v);
    default: throw std::invalid_argument("to_volts: not an analog unit (counts, V, mV)");
  }
}

std::optional<double> to_si(Unit u, double v) {
  const UnitInfo ui = unit_info(u);
  if (!ui.physical || (ui.quantity != Quantity::acceleration && ui.quantity != Quantity::angular_rate))
    return std::nullopt;
  return ui.si_factor * v + ui.si_offset;
}

ImuConverter::ImuConverter(const Layout& layout, const FrontEnd& fe, std::string where)
    : fe_(fe), where_(std::move(where)) {
  fe_.validate();
  const double vpc = fe_.volts_per_count();
  for (const auto& c : layout.channels) names_.push_back(c.name);
  std::array<int, 6> best{-1, -1, -1, -1, -1, -1};
  for (std::size_t i = 0; i < layout.channels.size(); ++i) {
    const ChannelInfo& c = layout.channels[i];
    for (std::size_t a = 0; a < 6; ++a) {
      const std::string prefix = std::string(kStems[a]) + "_";
      // acc_x_<unit>: the rest of the name is the unit suffix (or an alias of it, "rad_s").
      if (c.name.rfind(prefix, 0) != 0) continue;
      const int r = rank(a, c.unit);
      if (r < 0 || (best[a] >= 0 && r >= best[a])) continue;
      best[a] = r;
      ch_[a] = i;
      unit_[a] = c.unit;
    }
    const UnitInfo ui = unit_info(c.unit);
    if (!temp_ && c.name.rfind("temp_", 0) == 0 && ui.physical && ui.quantity == Quantity::temperature) {
      temp_ = i;
      temp_unit_ = c.unit;
    }
    // mag_x_<unit>: the first channel of each axis in a magnetic-field unit (uT, gauss, T).
    for (std::size_t a = 0; a < 3; ++a) {
      const std::string prefix = std::string("mag_") + static_cast<char>('x' + a) + "_";
      if (!mag_[a] && c.name.rfind(prefix, 0) == 0 && ui.physical && ui.quantity == Quantity::magnetic_field) {
        mag_[a] = i;
        mag_T_per_unit_[a] = ui.si_factor;
      }
    }
  }
  for (std::size_t a = 0; a < 6; ++a) {
    if (!ch_[a]) continue;
    present_ = static_cast<AxisMask>(present_ | (1U << a));
    if (!is_analog(unit_[a])) continue;
    analog_ = static_cast<AxisMask>(analog_ | (1U << a));
    counts_per_unit_[a] = unit_[a] == Unit::counts ? 1.0 : unit_[a] == Unit::V ? 1.0 / vpc : units::mV_to_V(1.0) / vpc;
  }
  // The unit table looked up once here, not per sample (to_si's arithmetic in convert).
  for (std::size_t a = 0; a < 6; ++a)
    if (ch_[a] && !(analog_ & (1U << a))) {
      const UnitInfo ui = unit_info(unit_[a]);
      si_factor_[a] = ui.si_factor;
      si_offset_[a] = ui.si_offset;
    }
  if (temp_) {
    const UnitInfo ui = unit_info(temp_unit_);
    temp_factor_ = ui.si_factor;
    temp_offset_ = ui.si_offset;
  }
}

void ImuConverter::require(AxisMask axes, bool analog_only) const {
  for (std::size_t a = 0; a < 6; ++a) {
    if (!(axes & (1U << a))) continue;
    const bool ok = analog_only ? (analog_ & (1U << a)) != 0 : (present_ & (1U << a)) != 0;
    if (ok) continue;
    std::string avail;
    for (const auto& n : names_) avail += (avail.empty() ? "" : ", ") + n;
    const std::string stem(kStems[a]);
    const std::string alts = analog_only ? " (or _V/_mV)" : a < 3 ? " (or _V, _mV, _g, _mps2)" : " (or _V, _mV, _dps, _radps)";
    throw InputError(where_, 0, stem + "_counts",
                     "needs channel " + stem + "_counts" + alts + "; available: " + (avail.empty() ? "none" : avail));
  }
}

void ImuConverter::convert(const Frame& f, ImuSample& s) const {
  s.t_ns = f.t_ns;
  s.present = present_;
  const double vpc = fe_.volts_per_count();
  for (std::size_t a = 0; a < 6; ++a) {
    const bool acc = a < 3;
    const auto k = static_cast<Eigen::Index>(acc ? a : a - 3);
    double& si = acc ? s.f_ib_b[k] : s.w_ib_b[k];
    double& counts = acc ? s.acc_counts[k] : s.gyro_counts[k];
    (acc ? s.acc_clipped : s.gyro_clipped)[static_cast<std::size_t>(k)] = ch_[a] && f.is_saturated(*ch_[a]);
    counts = std::numeric_limits<double>::quiet_NaN();
    if (!ch_[a]) {
      si = 0.0;
      continue;
    }
    const double v = f.value[*ch_[a]];
    if (analog_ & (1U << a)) {
      counts = v * counts_per_unit_[a];
      if (acc) {
        const double u = counts * vpc - cal_.acc_zero_V[k];
        si = u / fe_.acc_sf_V_per_g[k] * units::kStandardGravity;
      } else {
        const double u = counts * vpc - cal_.gyro_zero_V[k];
        si = units::dps_to_radps(u / fe_.gyro_sf_V_per_dps[k]);
      }
    } else {
      si = (si_factor_[a] * v + si_offset_[a]) - (acc ? cal_.acc_bias_mps2[k] : cal_.gyro_bias_radps[k]);
    }
  }
  s.temperature_K.reset();
  if (temp_) s.temperature_K = temp_factor_ * f.value[*temp_] + temp_offset_;
  s.m_b.reset();
  if (has_mag())
    s.m_b = Eigen::Vector3d(f.value[*mag_[0]] * mag_T_per_unit_[0], f.value[*mag_[1]] * mag_T_per_unit_[1],
                            f.value[*mag_[2]] * mag_T_per_unit_[2]);
  s.dtheta_b.reset();
  s.dv_b.reset();
}

ImuSample ImuConverter::convert(const Frame& f) const {
  ImuSample s;
  convert(f, s);
  return s;
}

}  // namespace memsnav::nav
