#pragma once
// The report's five-step pipeline (legacy::Integrator, report 5.2) behind the Navigator seam. It reads
// the ADC counts the conversion stage keeps in ImuSample (acc x/y, gyro z), so its numbers are the
// pipeline's bit for bit. The legacy velocity lives in body axes (the report does not rotate it);
// state().v_nb_n reports it turned into n by the current heading.
#include <optional>

#include "memsnav/legacy/pipeline.hpp"
#include "memsnav/nav/navigator.hpp"

namespace memsnav::nav {

/// legacy::Params from a navigator configuration (the same constants, threshold included).
legacy::Params legacy_params(const NavConfig& c);

class LegacyNavigator final : public Navigator {
 public:
  explicit LegacyNavigator(const NavConfig& config);
  std::string_view name() const override { return "legacy"; }
  AxisMask required_axes() const override { return kPlanarAxes; }
  bool needs_counts() const override { return true; }
  void reset(const NavInit& init) override;
  /// Throws std::invalid_argument when the sample has no counts on acc x/y or gyro z.
  void push(const ImuSample& s) override;
  NavState state() const override;
  double heading_deg() const override;
  /// The pipeline itself (intermediate values of the last sample/interval, for the report's files).
  const legacy::Integrator& integrator() const { return *integ_; }

 private:
  legacy::Params params_;
  NavInit init_;
  std::int64_t t_last_ns_ = 0;
  bool at_origin_ = true;  // init is the origin: the pipeline's X/Y/G are returned untouched
  std::optional<legacy::Integrator> integ_;
};

}  // namespace memsnav::nav
