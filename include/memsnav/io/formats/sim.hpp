#pragma once
// The "sim" format: the digital twin as a Source. Spec "sim:SCENARIO[,key=value...]" with keys
// errors=all|none|report, enable=a+b, disable=a+b, unit=N, preroll_s=T, duration_s=T, testbed=NAME;
// the seed, test bed, frames hint and rate come from SourceOptions. Also the scenario / error-switch
// helpers `memsnav simulate` shares. `where` names the origin in errors ("sim:..." spec, or the CLI's
// "<command line>").
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "memsnav/core/source.hpp"
#include "memsnav/io/sources.hpp"
#include "memsnav/sensor/profile.hpp"
#include "memsnav/sim/error_model.hpp"
#include "memsnav/sim/testbed_sim.hpp"
#include "memsnav/sim/trajectory.hpp"

namespace memsnav::io {

/// A built-in scenario name (sim::scenario_names()) or a scripted path file (*.yaml / *.yml or any
/// argument containing '/'). preroll_s < 0 keeps the default; duration_s sets the "stationary" length, s.
/// Unknown names and bad files throw InputError (field "scenario").
std::shared_ptr<const sim::Trajectory> sim_scenario(const std::string& name_or_yaml, double preroll_s,
                                                    double duration_s, const std::string& where);
/// "all" | "none" | "report" (report_2007). InputError (field "errors") otherwise.
sim::ErrorSwitches sim_error_preset(const std::string& name, const std::string& where);
/// Apply a list of switch names separated by ',' or '+' (on = enable). InputError naming the bad one
/// (field "enable" / "disable").
void apply_sim_error_switches(sim::ErrorSwitches& sw, const std::string& list, bool on, const std::string& where);

/// The simulator behind the Source interface (numbers frames, counts them).
class SimSource : public Source {
 public:
  explicit SimSource(std::unique_ptr<sim::TestBedSimulator> sim) : sim_(std::move(sim)) {}
  const Layout& layout() const override { return sim_->layout(); }
  const RecordingInfo& info() const override { return sim_->info(); }
  bool next(Frame& out) override {
    if (!sim_->next(out)) return false;
    stamp(out);
    return true;
  }
  sim::TestBedSimulator& simulator() { return *sim_; }

 private:
  std::unique_ptr<sim::TestBedSimulator> sim_;
};

/// The part after "sim:": SCENARIO[,errors=PRESET][,enable=A+B][,disable=A+B][,testbed=T][,preroll_s=S]
/// [,duration_s=S][,unit=N]. Parsed without opening anything (io/source_spec.hpp).
struct SimSpec {
  std::string scenario;                 ///< built-in name, or a scenario .yaml (checked when opened)
  std::string errors = "report";        ///< error preset: all, none, report
  std::string enable, disable;          ///< error sources switched on / off ('+' or ',' separated)
  std::optional<std::string> testbed;   ///< test-bed profile (unset: SourceOptions::testbed)
  std::optional<double> preroll_s;      ///< still time before the scenario, s (unset: the scenario's)
  std::optional<double> duration_s;     ///< length, s (unset: the scenario's, 120 s when stationary)
  std::uint64_t unit = 0;               ///< unit index (per-unit errors of a fleet)
  bool operator==(const SimSpec&) const = default;
};
/// Parse the part after "sim:". InputError("sim:" + rest, 0, key, ...) for a missing scenario, an item
/// without '=', an unknown key, an unknown error preset or source, a time outside [0, 1e7] s or a
/// negative unit.
SimSpec parse_sim_spec(const std::string& rest);

/// A parsed "sim:" spec -> SimSource (the scenario and the test bed are loaded). `where` is the spec's
/// text, named as the file of the InputErrors (unknown scenario, test bed, bad simulator settings).
std::unique_ptr<Source> open_sim_source(const SimSpec& spec, const std::string& where, const SourceOptions& options);

}  // namespace memsnav::io
