#include "memsnav/nav/planar_navigator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "memsnav/core/time.hpp"

namespace memsnav::nav {

PlanarNavigator::PlanarNavigator(const NavConfig& /*config*/) { reset(NavInit{}); }

void PlanarNavigator::reset(const NavInit& init) {
  st_ = NavState{};
  st_.t_ns = init.t_ns;
  st_.p_nb_n = init.p_nb_n;
  st_.v_nb_n = init.v_nb_n;
  st_.psi_nb = init.psi_nb;
  r_prev_ = ax_ = ay_ = 0.0;
}

void PlanarNavigator::accel_n(const ImuSample& s, double& an_x, double& an_y) const {
  const double bx = s.f_ib_b.x(), by = s.f_ib_b.y(), psi = st_.psi_nb;
  an_x = std::cos(psi) * bx - std::sin(psi) * by;
  an_y = std::sin(psi) * bx + std::cos(psi) * by;
}

void PlanarNavigator::push(const ImuSample& s) {
  if (st_.samples == 0) {
    st_.t_ns = s.t_ns;
    r_prev_ = s.w_ib_b.z();
    accel_n(s, ax_, ay_);
    st_.samples = 1;
    return;
  }
  if (s.t_ns <= st_.t_ns)
    throw std::invalid_argument("planar navigator: time does not increase (" + std::to_string(s.t_ns) + " ns after " +
                                std::to_string(st_.t_ns) + " ns)");
  const double dt = dt_seconds(st_.t_ns, s.t_ns);
  const double r = s.w_ib_b.z();
  st_.psi_nb += 0.5 * (r_prev_ + r) * dt;
  r_prev_ = r;
  double nx = 0.0, ny = 0.0;
  accel_n(s, nx, ny);
  double& vx = st_.v_nb_n.x();
  double& vy = st_.v_nb_n.y();
  if (st_.still) {
    st_.v_nb_n.setZero();
  } else {
    const double vx1 = vx + 0.5 * (ax_ + nx) * dt, vy1 = vy + 0.5 * (ay_ + ny) * dt;
    st_.p_nb_n.x() += 0.5 * (vx + vx1) * dt;
    st_.p_nb_n.y() += 0.5 * (vy + vy1) * dt;
    vx = vx1;
    vy = vy1;
  }
  ax_ = nx;
  ay_ = ny;
  st_.t_ns = s.t_ns;
  ++st_.samples;
}

NavState PlanarNavigator::state() const { return st_; }

void PlanarNavigator::still_start(std::int64_t /*t_ns*/) {
  st_.still = true;
  st_.v_nb_n.setZero();
}

void PlanarNavigator::still_end(std::int64_t /*t_ns*/) { st_.still = false; }

}  // namespace memsnav::nav
