#include "memsnav/nav/navigator.hpp"

#include "memsnav/core/units.hpp"
#include "memsnav/nav/ins_navigator.hpp"
#include "memsnav/nav/legacy_navigator.hpp"
#include "memsnav/nav/planar_ekf.hpp"
#include "memsnav/nav/planar_navigator.hpp"

namespace memsnav::nav {

double Navigator::heading_deg() const { return units::rad_to_deg(state().psi_nb); }

const std::vector<NavigatorInfo>& navigators() {
  static const std::vector<NavigatorInfo> v{
      {"legacy", "the report's five-step pipeline (5.2): counts -> volts -> bias -> rectangle-rule integration in "
                 "body axes, displacement turned by the integrated heading; bit-identical to memsnav process"},
      {"planar", "planar strapdown: trapezoidal heading, acceleration rotated into n every sample, trapezoidal "
                 "velocity and position; velocity held at zero in still periods"},
      {"planar-ekf", "planar error-state Kalman filter (position, velocity, heading, 2 accelerometer biases, gyro "
                     "bias) with zero-velocity and zero-angular-rate updates and bias re-estimation at every stop"},
      {"ins", "free 3-D strapdown INS (quaternion, coning/sculling, still-window alignment) with the 15-state "
              "error-state Kalman filter; no zero-velocity updates; position fixes when given"},
      {"zupt-ins", "foot-mounted 3-D INS: 15-state error-state Kalman filter with the zero-velocity detector "
                   "(adaptive by default) and zero-velocity / zero-angular-rate updates at every still sample"},
  };
  return v;
}

std::vector<std::string> navigator_names() {
  std::vector<std::string> n;
  for (const auto& i : navigators()) n.push_back(i.name);
  return n;
}

std::string navigator_list() {
  std::string s;
  for (const auto& i : navigators()) s += (s.empty() ? "" : ", ") + i.name;
  return s;
}

std::unique_ptr<Navigator> make_navigator(std::string_view name, const NavConfig& config) {
  if (name == "legacy") return std::make_unique<LegacyNavigator>(config);
  if (name == "planar") return std::make_unique<PlanarNavigator>(config);
  if (name == "planar-ekf") return std::make_unique<PlanarEkfNavigator>(config);
  if (name == "ins") return std::make_unique<InsNavigator>(config, InsNavigator::Mode::free);
  if (name == "zupt-ins") return std::make_unique<InsNavigator>(config, InsNavigator::Mode::zupt);
  return nullptr;
}

}  // namespace memsnav::nav
