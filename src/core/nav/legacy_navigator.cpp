#include "memsnav/nav/legacy_navigator.hpp"

#include <cmath>
#include <stdexcept>

#include "memsnav/core/units.hpp"

namespace memsnav::nav {

legacy::Params legacy_params(const NavConfig& c) {
  legacy::Params p;
  p.adc_bits = c.front_end.adc_bits;
  p.vref_V = c.front_end.vref_V;
  p.acc_x_sf_V_per_g = c.front_end.acc_sf_V_per_g.x();
  p.acc_y_sf_V_per_g = c.front_end.acc_sf_V_per_g.y();
  p.gyro_sf_V_per_dps = c.front_end.gyro_sf_V_per_dps.z();
  p.threshold_mps2 = c.threshold_mps2;
  p.validate();
  return p;
}

LegacyNavigator::LegacyNavigator(const NavConfig& config) : params_(legacy_params(config)) { reset(NavInit{}); }

void LegacyNavigator::reset(const NavInit& init) {
  init_ = init;
  at_origin_ = init.p_nb_n.isZero(0.0) && init.psi_nb == 0.0;
  integ_.emplace(params_, legacy_bias(init.calibration));
}

void LegacyNavigator::push(const ImuSample& s) {
  const double ax = s.acc_counts.x(), ay = s.acc_counts.y(), gz = s.gyro_counts.z();
  if (std::isnan(ax) || std::isnan(ay) || std::isnan(gz))
    throw std::invalid_argument("legacy navigator: needs ADC counts (or volts) on acc x, acc y and gyro z");
  integ_->push(s.t_ns, ax, ay, gz);
  t_last_ns_ = s.t_ns;
}

NavState LegacyNavigator::state() const {
  const legacy::Result r = integ_->result();
  const legacy::IntervalValues& iv = integ_->last_interval();
  NavState st;
  st.samples = r.samples;
  st.t_ns = r.samples > 0 ? t_last_ns_ : init_.t_ns;
  const double g = units::deg_to_rad(r.heading_deg);
  // Body-axis velocity turned into the segment frame by G (the report itself never does this).
  const double vx = iv.vx_mps * std::cos(g) - iv.vy_mps * std::sin(g);
  const double vy = iv.vx_mps * std::sin(g) + iv.vy_mps * std::cos(g);
  if (at_origin_) {
    st.p_nb_n = Eigen::Vector3d(r.x_m, r.y_m, 0.0);
    st.v_nb_n = Eigen::Vector3d(vx, vy, 0.0);
    st.psi_nb = g;
  } else {
    // Segment-local result turned by the initial heading and added to the initial position.
    const double c = std::cos(init_.psi_nb), s = std::sin(init_.psi_nb);
    st.p_nb_n = init_.p_nb_n + Eigen::Vector3d(r.x_m * c - r.y_m * s, r.x_m * s + r.y_m * c, 0.0);
    st.v_nb_n = Eigen::Vector3d(vx * c - vy * s, vx * s + vy * c, 0.0);
    st.psi_nb = init_.psi_nb + g;
  }
  return st;
}

double LegacyNavigator::heading_deg() const {
  const double g = integ_->result().heading_deg;
  return at_origin_ ? g : units::rad_to_deg(init_.psi_nb) + g;
}

}  // namespace memsnav::nav
