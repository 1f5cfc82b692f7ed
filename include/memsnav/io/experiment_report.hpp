#pragma once
// Output of `memsnav experiment`: the report's published tables (data/report-2007/*.yaml), the text
// tables printed beside them, the JSON object and the figures (gnuplot through io/plot.hpp).
// JSON: {"experiment": name, "runs": N, "seed": S, "summary": {...}, "report": {...}}; for "all" the
// summary and report hold one object per experiment. Deterministic: no times, no paths.
#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "memsnav/experiment/monte_carlo.hpp"

namespace memsnav::io {

/// One published table of the report (format in docs/experiments.md).
struct ReportTable {
  std::string name;        ///< file stem, e.g. "table05_stationary"
  std::string table;       ///< "Table 5"
  std::string section;     ///< "6.2"
  std::string title;
  std::string conditions;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;           ///< numbers exactly as printed
  std::vector<std::pair<std::string, double>> quoted;  ///< figures quoted in the text
  std::vector<std::pair<std::string, double>> typo;    ///< corrected readings of misprinted cells
  std::string source_file;
  /// Column index by name; throws std::out_of_range when absent.
  std::size_t column(const std::string& name) const;
  /// Quoted value by key; throws std::out_of_range when absent.
  double quote(const std::string& key) const;
};

/// Folder of the report's tables: $MEMSNAV_REPORT_DIR when set, else io::data_path("data/report-2007")
/// (see data_dir.hpp).
std::filesystem::path report_data_dir();
/// Parse one table file. Throws InputError (file, line, key) on malformed content.
ReportTable load_report_table(const std::filesystem::path& file);
/// Every *.yaml in `dir`, by name. Throws InputError when the folder is missing or a file is bad.
std::map<std::string, ReportTable> load_report_tables(const std::filesystem::path& dir);

/// The report's numbers for an experiment, under the same keys as the simulated summary where the
/// report has a counterpart (computed from the table rows), plus quoted figures ("quoted_...").
std::vector<std::pair<std::string, double>> report_summary(const std::string& experiment,
                                                           const std::map<std::string, ReportTable>& tables);

/// The JSON object of one experiment (shape above).
nlohmann::ordered_json experiment_json(const experiment::Result& r, const std::map<std::string, ReportTable>& tables);
/// The JSON object of "all".
nlohmann::ordered_json all_json(const std::vector<experiment::Result>& rs, std::size_t runs, std::uint64_t seed,
                        const std::map<std::string, ReportTable>& tables);

/// Print the experiment's tables (simulated statistics beside the report's numbers) and the theory.
void print_experiment(std::ostream& os, const experiment::Result& r, const std::map<std::string, ReportTable>& tables);

/// Write the figures of an experiment into `dir` (created), extension ".png" or ".svg". Returns the files.
/// Throws std::runtime_error when gnuplot is missing or fails.
std::vector<std::filesystem::path> write_experiment_figures(const std::filesystem::path& dir,
                                                            const experiment::Result& r,
                                                            const std::string& extension = ".png");

}  // namespace memsnav::io
