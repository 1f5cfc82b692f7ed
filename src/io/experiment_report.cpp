// Tables and JSON of `memsnav experiment` (figures: experiment_figures.cpp); the report's published
// tables as data.
#include "memsnav/io/experiment_report.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

#include "memsnav/core/error.hpp"
#include "memsnav/io/data_dir.hpp"
#include "memsnav/io/plot.hpp"
#include "yaml_util.hpp"

namespace memsnav::io {
namespace fs = std::filesystem;
using experiment::Result;

// ---------------------------------------------------------------------------------------------------
// Report tables.

std::size_t ReportTable::column(const std::string& n) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == n) return i;
  throw std::out_of_range("report table " + name + ": no column " + n);
}

double ReportTable::quote(const std::string& key) const {
  for (const auto& [k, v] : quoted)
    if (k == key) return v;
  throw std::out_of_range("report table " + name + ": no quoted value " + key);
}

fs::path report_data_dir() {
  if (const char* env = std::getenv("MEMSNAV_REPORT_DIR"); env != nullptr && *env != '\0') return fs::path(env);
  return data_path("data/report-2007");
}

namespace {

double number(const YAML::Node& n, const std::string& file, const std::string& key) {
  if (!n.IsScalar()) throw InputError(file, line_of(n), key, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    throw InputError(file, line_of(n), key, "not a number: '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) throw InputError(file, line_of(n), key, "number must be finite");
  return v;
}

std::string text(const YAML::Node& root, const char* key, const std::string& file, bool required) {
  const YAML::Node n = root[key];
  if (!n) {
    if (required) throw InputError(file, 0, key, "missing required key");
    return {};
  }
  if (!n.IsScalar()) throw InputError(file, line_of(n), key, "expected text");
  return n.Scalar();
}

std::vector<std::pair<std::string, double>> number_map(const YAML::Node& root, const char* key, const std::string& file) {
  std::vector<std::pair<std::string, double>> out;
  const YAML::Node n = root[key];
  if (!n || n.IsNull()) return out;
  if (!n.IsMap()) throw InputError(file, line_of(n), key, "expected a map of numbers");
  for (const auto& kv : n) {
    const std::string k = kv.first.Scalar();
    out.emplace_back(k, number(kv.second, file, std::string(key) + "." + k));
  }
  return out;
}

}  // namespace

ReportTable load_report_table(const fs::path& file) {
  const std::string f = file.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(f);
  } catch (const YAML::BadFile&) {
    throw InputError(f, 0, "", "cannot read file");
  } catch (const YAML::ParserException& e) {
    throw InputError(f, static_cast<std::size_t>(e.mark.line + 1), "", "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(f, 0, "", "expected a YAML map");
  static const std::vector<std::string> known{"format_version", "type", "name", "table", "section", "title",
                                              "conditions", "columns", "rows", "quoted", "typo"};
  for (const auto& kv : root)
    if (std::find(known.begin(), known.end(), kv.first.Scalar()) == known.end())
      throw InputError(f, line_of(kv.first), kv.first.Scalar(), "unknown key");
  if (text(root, "type", f, true) != "report-table") throw InputError(f, line_of(root["type"]), "type", "must be report-table");
  if (number(root["format_version"] ? root["format_version"] : YAML::Node("0"), f, "format_version") != 1.0)
    throw InputError(f, line_of(root["format_version"]), "format_version", "must be 1");
  ReportTable t;
  t.source_file = f;
  t.name = text(root, "name", f, true);
  t.table = text(root, "table", f, true);
  t.section = text(root, "section", f, true);
  t.title = text(root, "title", f, true);
  t.conditions = text(root, "conditions", f, false);
  if (const YAML::Node c = root["columns"]; c) {
    if (!c.IsSequence()) throw InputError(f, line_of(c), "columns", "expected a list of names");
    for (const auto& x : c) t.columns.push_back(x.Scalar());
  }
  if (const YAML::Node r = root["rows"]; r) {
    if (!r.IsSequence()) throw InputError(f, line_of(r), "rows", "expected a list of rows");
    std::size_t i = 0;
    for (const auto& row : r) {
      ++i;
      const std::string key = "rows[" + std::to_string(i) + "]";
      if (!row.IsSequence() || row.size() != t.columns.size())
        throw InputError(f, line_of(row), key, "expected " + std::to_string(t.columns.size()) + " numbers");
      std::vector<double> v;
      for (const auto& x : row) v.push_back(number(x, f, key));
      t.rows.push_back(std::move(v));
    }
  }
  t.quoted = number_map(root, "quoted", f);
  t.typo = number_map(root, "typo", f);
  return t;
}

std::map<std::string, ReportTable> load_report_tables(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), 0, "", "report table folder not found");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::map<std::string, ReportTable> out;
  for (const auto& p : files) {
    // The folder is shared with other report data (e.g. spec-measurements for spec-check): only
    // `type: report-table` files are tables.
    try {
      const YAML::Node root = YAML::LoadFile(p.string());
      if (!root.IsMap() || !root["type"] || root["type"].Scalar() != "report-table") continue;
    } catch (const YAML::Exception&) {
      // fall through: load_report_table reports the error with file and line
    }
    ReportTable t = load_report_table(p);
    out.emplace(t.name, std::move(t));
  }
  return out;
}

namespace {

const ReportTable* find_table(const std::map<std::string, ReportTable>& t, const std::string& name) {
  auto it = t.find(name);
  return it == t.end() ? nullptr : &it->second;
}

double typo_or(const ReportTable& t, const std::string& key, double printed) {
  for (const auto& [k, v] : t.typo)
    if (k == key) return v;
  return printed;
}

double mean_of(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double max_of(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(v.begin(), v.end());
}

}  // namespace

std::vector<std::pair<std::string, double>> report_summary(const std::string& exp,
                                                           const std::map<std::string, ReportTable>& tables) {
  std::vector<std::pair<std::string, double>> out;
  const auto quoted_all = [&](const ReportTable& t) {
    for (const auto& [k, v] : t.quoted) out.emplace_back("quoted_" + k, v);
  };
  if (exp == "stationary") {
    if (const ReportTable* t = find_table(tables, "table05_stationary")) {
      std::vector<double> ax, ay, ah;
      double zx = 0, zy = 0;
      for (const auto& r : t->rows) {
        ax.push_back(std::abs(r[t->column("x_final_m")]));
        ay.push_back(std::abs(r[t->column("y_final_m")]));
        ah.push_back(std::abs(r[t->column("gyro_final_deg")]));
        zx += ax.back() < 1e-3 ? 1 : 0;
        zy += ay.back() < 1e-3 ? 1 : 0;
      }
      const double n = static_cast<double>(t->rows.size());
      out = {{"mean_abs_x_m", mean_of(ax)}, {"mean_abs_y_m", mean_of(ay)}, {"mean_abs_heading_deg", mean_of(ah)},
             {"zero_fraction_x", zx / n}, {"zero_fraction_y", zy / n}, {"runs", n}};
      quoted_all(*t);
    }
  } else if (exp == "rotary") {
    if (const ReportTable* t = find_table(tables, "table06_rotary")) {
      std::vector<double> ae, pe;
      for (const auto& r : t->rows) {
        const double e = r[t->column("actual_deg")] - r[t->column("expected_deg")];
        ae.push_back(std::abs(e));
        pe.push_back(100.0 * std::abs(e) / std::abs(r[t->column("expected_deg")]));
      }
      out = {{"mean_abs_error_deg", mean_of(ae)}, {"max_pct_error", max_of(pe)}, {"mean_pct_error", mean_of(pe)},
             {"runs", static_cast<double>(t->rows.size())}};
      quoted_all(*t);
    }
  } else if (exp == "track-1d") {
    if (const ReportTable* t = find_table(tables, "table07_track_1d")) {
      std::vector<double> along, cross, pct;
      for (const auto& r : t->rows) {
        const double ex = r[t->column("expected_x_m")], ey = r[t->column("expected_y_m")];
        double axv = r[t->column("actual_x_m")];
        double ayv = r[t->column("actual_y_m")];
        if (r[0] == 7.0) axv = typo_or(*t, "test7_actual_x_m", axv);
        if (r[0] == 11.0) ayv = typo_or(*t, "test11_actual_y_m", ayv);
        const bool x_test = std::abs(ex) > 0.0;
        const double e = x_test ? axv - ex : ayv - ey;
        along.push_back(std::abs(e));
        cross.push_back(std::abs(x_test ? ayv : axv));
        pct.push_back(100.0 * std::abs(e) / std::abs(x_test ? ex : ey));
      }
      out = {{"mean_abs_along_error_m", mean_of(along)}, {"mean_abs_cross_m", mean_of(cross)},
             {"mean_pct_error", mean_of(pct)}, {"max_pct_error", max_of(pct)}, {"runs", static_cast<double>(t->rows.size())}};
      quoted_all(*t);
    }
  } else if (exp == "planar-2d") {
    if (const ReportTable* t = find_table(tables, "table08_planar_2d")) {
      std::vector<double> sq, simul;
      for (const auto& r : t->rows) {
        const double ex = r[t->column("expected_x_m")];
        double ey = r[t->column("expected_y_m")];
        if (r[0] == 4.0) ey = typo_or(*t, "test4_expected_y_m", ey);
        const double e = std::hypot(r[t->column("actual_x_m")] - ex, r[t->column("actual_y_m")] - ey);
        (ex == 0.0 && ey == 0.0 ? sq : simul).push_back(e);
      }
      out = {{"mean_final_error_m", mean_of(sq)}, {"simultaneous_mean_final_error_m", mean_of(simul)},
             {"square_runs", static_cast<double>(sq.size())}, {"simultaneous_runs", static_cast<double>(simul.size())}};
      quoted_all(*t);
    }
  } else if (exp == "bias-analysis") {
    if (const ReportTable* t = find_table(tables, "section66_bias_analysis")) {
      out = {{"mean_abs_bias_difference_mV", t->quote("bias_difference_mV")},
             {"mean_block_deviation_mV", t->quote("block_bias_deviation_mV")}};
      quoted_all(*t);
    }
  } else if (exp == "spec-tests") {
    if (const ReportTable* t = find_table(tables, "tables09_14_spec_tests")) {
      const auto q = [&](const char* k) { return t->quote(k); };
      out = {{"acc_x_zero_ave_V", 0.5 * (q("t9_acc1_x_ave_V") + q("t10_acc2_x_ave_V"))},
             {"acc_y_zero_ave_V", 0.5 * (q("t9_acc1_y_ave_V") + q("t10_acc2_y_ave_V"))},
             {"acc_x_sensitivity_mV_per_g",
              500.0 * (std::abs(q("t11_acc1_x_plus1g_V") - q("t11_acc1_x_minus1g_V")) +
                       std::abs(q("t12_acc2_x_plus1g_V") - q("t12_acc2_x_minus1g_V"))) / 2.0},
             {"gyro_null_V", q("gyro_null_V")},
             {"gyro_sensitivity_mV_per_dps", q("t13_sensitivity_mV_per_dps")},
             {"st1_difference_V", q("t14_st1_difference_V")},
             {"st2_difference_V", q("t14_st2_difference_V")}};
      quoted_all(*t);
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------------
// JSON.

namespace {
nlohmann::ordered_json number_json(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

nlohmann::ordered_json summary_json(const Result& r) {
  nlohmann::ordered_json s = nlohmann::ordered_json::object();
  for (const auto& [k, v] : r.summary) s[k] = number_json(v);
  s["method"] = r.method;
  s["profile"] = r.profile;
  return s;
}

nlohmann::ordered_json report_json(const std::string& exp, const std::map<std::string, ReportTable>& tables) {
  nlohmann::ordered_json s = nlohmann::ordered_json::object();
  for (const auto& [k, v] : report_summary(exp, tables)) s[k] = number_json(v);
  return s;
}
}  // namespace

nlohmann::ordered_json experiment_json(const Result& r, const std::map<std::string, ReportTable>& tables) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["experiment"] = r.experiment;
  j["runs"] = r.runs;
  j["seed"] = r.seed;
  j["summary"] = summary_json(r);
  j["report"] = report_json(r.experiment, tables);
  return j;
}

nlohmann::ordered_json all_json(const std::vector<Result>& rs, std::size_t runs, std::uint64_t seed,
                        const std::map<std::string, ReportTable>& tables) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["experiment"] = "all";
  j["runs"] = runs;
  j["seed"] = seed;
  nlohmann::ordered_json s = nlohmann::ordered_json::object(), rep = nlohmann::ordered_json::object();
  for (const auto& r : rs) {
    s[r.experiment] = summary_json(r);
    rep[r.experiment] = report_json(r.experiment, tables);
  }
  j["summary"] = s;
  j["report"] = rep;
  return j;
}

// ---------------------------------------------------------------------------------------------------
// Text tables.

namespace {

std::string num(double v, int prec = 4) {
  if (!std::isfinite(v)) return "-";
  return fmt::format("{:.{}f}", v, prec);
}

int precision_for(const std::string& unit) {
  if (unit == "V") return 4;
  if (unit == "%" || unit == "mV/g" || unit == "mV") return 2;
  return 3;
}

void side_by_side(std::ostream& os, const Result& r, const experiment::Case& c, const std::vector<std::string>& keys,
                  const ReportTable* t, const std::vector<std::string>& cols, std::size_t max_rows) {
  if (!t) return;
  os << fmt::format("\n  First runs beside the report's {} ({}):\n", t->table, t->title);
  std::string head = "  run ";
  for (const auto& k : keys) {
    const experiment::Metric* m = c.find(k);
    head += fmt::format(" {:>13}", m ? m->label + " (" + m->unit + ")" : k);
  }
  head += "   | test";
  for (const auto& col : cols) head += fmt::format(" {:>15}", col);
  os << head << "\n";
  const std::size_t n = std::max(std::min(max_rows, r.runs), t->rows.size());
  for (std::size_t i = 0; i < n; ++i) {
    std::string line = i < r.runs ? fmt::format("  {:>3} ", i + 1) : "      ";
    for (const auto& k : keys) {
      const experiment::Metric* m = c.find(k);
      line += (m && i < r.runs && i < m->values.size() && i < max_rows) ? fmt::format(" {:>13}", num(m->values[i], precision_for(m->unit)))
                                                                        : fmt::format(" {:>13}", "");
    }
    line += "   |";
    if (i < t->rows.size()) {
      line += fmt::format(" {:>4}", num(t->rows[i][0], 0));
      for (const auto& col : cols) line += fmt::format(" {:>15}", num(t->rows[i][t->column(col)], 5));
    }
    os << line << "\n";
  }
}

}  // namespace

void print_experiment(std::ostream& os, const Result& r, const std::map<std::string, ReportTable>& tables) {
  os << fmt::format("== experiment {}: {}\n   runs {}, seed {}, profile {}, method {}\n", r.experiment, r.description,
                    r.runs, r.seed, r.profile, r.method);
  const auto rep = report_summary(r.experiment, tables);
  for (const auto& c : r.cases) {
    os << fmt::format("\n-- case: {}  [method {}, profile {}{}]\n", c.name, c.method.empty() ? r.method : c.method,
                      c.profile, c.report_ref.empty() ? "" : ", report " + c.report_ref);
    os << fmt::format("  {:<30} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>7}\n", "quantity (unit)", "mean",
                      "std", "mean|.|", "p50|.|", "p90|.|", "p95|.|", "max|.|", "zero%");
    for (const auto& m : c.metrics) {
      const int p = precision_for(m.unit);
      os << fmt::format("  {:<30} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>7}\n",
                        m.label + " (" + m.unit + ")", num(m.stat.mean, p), num(m.stat.std, p), num(m.stat.mean_abs, p),
                        num(m.stat.p50_abs, p), num(m.stat.p90_abs, p), num(m.stat.p95_abs, p), num(m.stat.max_abs, p),
                        num(100.0 * m.stat.zero_fraction, 0));
    }
  }
  if (r.experiment == "stationary" && !r.cases.empty())
    side_by_side(os, r, r.cases[0], {"x_final_m", "y_final_m", "heading_final_deg"}, find_table(tables, "table05_stationary"),
                 {"x_final_m", "y_final_m", "gyro_final_deg"}, 15);
  if (r.experiment == "rotary" && !r.cases.empty())
    side_by_side(os, r, r.cases[0], {"expected_deg", "final_deg", "pct_error"}, find_table(tables, "table06_rotary"),
                 {"expected_deg", "actual_deg"}, 10);
  if (r.experiment == "planar-2d" && r.cases.size() > 1)
    side_by_side(os, r, r.cases[1], {"actual_x_m", "actual_y_m", "final_error_m"}, find_table(tables, "table08_planar_2d"),
                 {"expected_x_m", "actual_x_m", "expected_y_m", "actual_y_m"}, 14);
  if (r.experiment == "track-1d" && !r.cases.empty())
    side_by_side(os, r, r.cases[0], {"expected_m", "actual_m", "cross_m"}, find_table(tables, "table07_track_1d"),
                 {"expected_x_m", "actual_x_m", "expected_y_m", "actual_y_m"}, 14);
  os << "\n  Summary: simulated vs report (the report's values computed from its table rows; quoted_* from its text)\n";
  os << fmt::format("  {:<40} {:>14} {:>14} {:>10}\n", "key", "simulated", "report", "sim/report");
  for (const auto& [k, v] : r.summary) {
    double rv = std::numeric_limits<double>::quiet_NaN();
    for (const auto& [rk, rvv] : rep)
      if (rk == k) rv = rvv;
    const double ratio = (std::isfinite(rv) && rv != 0.0) ? v / rv : std::numeric_limits<double>::quiet_NaN();
    os << fmt::format("  {:<40} {:>14} {:>14} {:>10}\n", k, num(v, 4), num(rv, 4), num(ratio, 2));
  }
  for (const auto& [rk, rvv] : rep)
    if (rk.rfind("quoted_", 0) == 0) os << fmt::format("  {:<40} {:>14} {:>14}\n", rk, "", num(rvv, 4));
  if (!r.theory.empty()) {
    os << "\n  Theory (free integration, no threshold; closed forms from the profile, T = record length):\n";
    for (const auto& t : r.theory)
      os << fmt::format("  {:<62} {:<44} {:>12} {}\n", t.term, t.formula, num(t.value, 5), t.unit);
  }
  for (const auto& n : r.notes) os << "  note: " << n << "\n";
  os << "\n";
}

}  // namespace memsnav::io
