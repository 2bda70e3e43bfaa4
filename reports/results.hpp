#pragma once

// results.csv, the run's long-format table (docs/cli.md): one row per patient x scenario
// x method with every metric. Every other table and figure is derived from it. This header is
// its schema: the column names, in order, and a row type keyed by them.
//
// The first columns are patient,scenario,method,status,message; metric columns carry their unit
// in the name. Columns named time_* are timings (they differ between two runs of the same
// configuration; everything else must not).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "reports/csv.hpp"

namespace tb::reports {

// 2 appended pose_sigma_frames and notes to version 1's columns; 3 the footprint-restricted
// model->reference distances and the precision / recall / F-scores; 4 the reference's
// alignment; 5 the mesh's columns; 6 the clinical measures and the colours' scores; 7 the
// colour interpolation's counts; 8 the quality flags and the suspect verdict.
inline constexpr int kResultsSchemaVersion = 8;
inline constexpr std::size_t kResultsSchemaV1Columns = 88;
inline constexpr std::size_t kResultsSchemaV2Columns = 90;
inline constexpr std::size_t kResultsSchemaV3Columns = 106;
inline constexpr std::size_t kResultsSchemaV4Columns = 108;
inline constexpr std::size_t kResultsSchemaV5Columns = 117;
inline constexpr std::size_t kResultsSchemaV6Columns = 146;
inline constexpr std::size_t kResultsSchemaV7Columns = 148;

// Every column of results.csv, in file order.
const std::vector<std::string>& results_columns();
bool is_timing_column(const std::string& column);

// One row: cells by column name; an absent or empty cell is "no value".
class ResultRow {
 public:
  void set(const std::string& column, std::string value);            // throws on an unknown column
  void set(const std::string& column, std::optional<double> value);  // shortest round-trip text
  void set_flag(const std::string& column, std::optional<bool> value);  // "true" / "false"
  const std::string& text(const std::string& column) const;
  std::optional<double> number(const std::string& column) const;  // empty or unparsable: nullopt
  std::string key() const;                                        // patient/scenario/method
  CsvRow cells() const;                                           // in results_columns() order
  static ResultRow from_cells(const CsvRow& header, const CsvRow& cells);

 private:
  std::map<std::string, std::string> cells_;
};

// One CSV line (with its "\n") for `row`; newlines in messages become spaces so that every row
// is one line, which is what makes an append-only file safe to resume after a kill.
std::string results_line(const ResultRow& row);
std::string results_header_line();

// Reads results.csv. A file whose header is not this schema's is an error naming the file; a
// torn last line (no newline: the writer was killed mid-row) is dropped when `drop_torn_tail`.
std::vector<ResultRow> read_results(const std::filesystem::path& file, bool drop_torn_tail = false);
// Writes the rows (atomically), in the given order.
void write_results(const std::filesystem::path& file, const std::vector<ResultRow>& rows);

// The run's manifest, OUT/run.yaml (written by the sweep): its top-level `key: value` lines,
// quotes removed. Empty when the file is absent.
std::map<std::string, std::string> read_run_manifest(const std::filesystem::path& run_dir);

// A run's results.csv and run.yaml, indexed by cell.
struct RunResults {
  std::vector<ResultRow> rows;
  std::vector<std::string> patients, scenarios, methods;  // in order of first appearance
  std::map<std::string, std::string> manifest;            // run.yaml, when present

  // nullptr when the run has no such cell.
  const ResultRow* cell(const std::string& patient, const std::string& scenario,
                        const std::string& method) const;
  // The cells of `scenario` x `method` whose status is ok, in patient order; and one numeric
  // column of them (the cells without a value left out).
  std::vector<const ResultRow*> ok_cells(const std::string& scenario,
                                         const std::string& method) const;
  std::vector<double> ok_values(const std::string& scenario, const std::string& method,
                                const std::string& column) const;
  // The patient-level columns (poses, segmentation) are the same in every row of a patient;
  // a row that has them, else the first one.
  const ResultRow* patient_row(const std::string& patient) const;

  std::map<std::string, std::size_t> by_key;  // patient/scenario/method -> row index
};
// Reads RUN/results.csv (an error naming the file when absent or not this schema) and run.yaml.
RunResults load_run_results(const std::filesystem::path& run_dir);

}  // namespace tb::reports
