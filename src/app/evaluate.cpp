#include "memsnav/app/evaluate.hpp"

#include <filesystem>
#include <functional>
#include <system_error>

#include "memsnav/io/reference.hpp"

namespace memsnav::app {

namespace fs = std::filesystem;

namespace {

// The file behind a source spec ("pyshoe:F.mat" -> F.mat, a bare path as is); "" for generated data.
std::string file_of(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon != std::string::npos && colon >= 2 && spec.find('/') > colon) return spec.substr(colon + 1);
  return spec;
}

// The reference of a source that carries its own (a PyShoe .mat holds gt): its path, else "".
std::string own_reference(const std::string& spec) {
  const fs::path f = file_of(spec);
  std::error_code ec;
  if (f.extension() == ".mat" && fs::is_regular_file(f, ec)) return f.string();
  return "";
}

std::optional<double> published_shoe_error(const io::ReferenceTrack& ref) {
  for (const auto& [name, value] : ref.published_errors_m)
    if (name == "trial_error_shoe") return value;
  return std::nullopt;
}

EvaluateRow evaluate_one(const EvaluateRequest& q, const std::string& source, const std::string& ref_file,
                         EvaluateResult& out) {
  NavigateRequest n = q.navigate;
  n.source = source;
  n.trajectory_out.reset();
  n.plot_out.reset();
  n.progress = {};
  n.keep_track = true;
  std::optional<io::ReferenceTrack> ref;
  if (!ref_file.empty()) {
    ref = io::read_reference_track(ref_file);
    n.reference = *ref;
  }
  const NavigateResult r = navigate(n);
  for (const auto& note : r.notes) out.notes.push_back(source + ": " + note);
  EvaluateRow row;
  row.source = source;
  row.reference = ref_file;
  row.samples = r.samples;
  row.duration_s = r.duration_s;
  row.distance_travelled_m = r.distance_travelled_m;
  const nav::ReturnToStart rts = nav::return_to_start(r.track.p_nb_n);
  row.return_to_start_m = rts.error_m;
  row.return_to_start_percent = rts.percent_of_distance;
  row.stance_fraction = r.stance_fraction;
  row.steps = r.steps;
  row.heading_drift_deg_per_min = r.still_heading_drift_deg_per_min;
  if (r.detector_choice) row.detector_threshold = r.detector_choice->threshold;
  if (r.reference) {
    row.armse_2d_m = r.reference->armse.armse_m;
    row.final_error_xy_m = r.reference->armse.final_error_xy_m;
    if (r.reference->course_drift_deg_per_min) row.heading_drift_deg_per_min = r.reference->course_drift_deg_per_min;
    row.published_armse_m = published_shoe_error(*ref);
  }
  return row;
}

void add_column(EvaluateResult& res, const std::string& name,
                const std::function<std::optional<double>(const EvaluateRow&)>& get) {
  std::vector<double> v;
  for (const auto& r : res.rows)
    if (const auto x = get(r)) v.push_back(*x);
  res.summary.push_back({name, nav::table_stats(v)});
}

void summarise(EvaluateResult& res) {
  add_column(res, "duration_s", [](const EvaluateRow& r) { return std::optional<double>(r.duration_s); });
  add_column(res, "distance_travelled_m",
             [](const EvaluateRow& r) { return std::optional<double>(r.distance_travelled_m); });
  add_column(res, "return_to_start_m", [](const EvaluateRow& r) { return std::optional<double>(r.return_to_start_m); });
  add_column(res, "return_to_start_percent", [](const EvaluateRow& r) { return r.return_to_start_percent; });
  add_column(res, "armse_2d_m", [](const EvaluateRow& r) { return r.armse_2d_m; });
  add_column(res, "final_error_xy_m", [](const EvaluateRow& r) { return r.final_error_xy_m; });
  add_column(res, "heading_drift_deg_per_min", [](const EvaluateRow& r) { return r.heading_drift_deg_per_min; });
  add_column(res, "stance_fraction", [](const EvaluateRow& r) { return r.stance_fraction; });
  add_column(res, "steps", [](const EvaluateRow& r) {
    return r.steps ? std::optional<double>(static_cast<double>(*r.steps)) : std::nullopt;
  });
  add_column(res, "published_armse_m", [](const EvaluateRow& r) { return r.published_armse_m; });
}

}  // namespace

EvaluateResult evaluate(const EvaluateRequest& q) {
  if (q.sources.empty()) throw RequestError("sources", "no recordings to evaluate");
  if (!q.references.empty() && q.references.size() != q.sources.size())
    throw RequestError("references", std::to_string(q.references.size()) + " references for " +
                                         std::to_string(q.sources.size()) +
                                         " recordings (give one per recording, in order)");
  EvaluateResult res;
  res.method = q.navigate.method;
  for (std::size_t i = 0; i < q.sources.size(); ++i) {
    if (q.progress) q.progress("evaluate " + q.sources[i], i, q.sources.size());
    const std::string ref = q.references.empty() ? own_reference(q.sources[i]) : q.references[i];
    res.rows.push_back(evaluate_one(q, q.sources[i], ref, res));
  }
  if (q.progress) q.progress("evaluate", q.sources.size(), q.sources.size());
  summarise(res);
  return res;
}

}  // namespace memsnav::app
