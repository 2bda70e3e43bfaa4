#pragma once

// CSV tables: RFC 4180 quoting, one header row, cells as text. Numbers are formatted by the
// caller (fixed decimals for thesis-layout tables, shortest round-trip text for raw results).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tb::reports {

using CsvRow = std::vector<std::string>;

struct CsvTable {
  CsvRow header;
  std::vector<CsvRow> rows;
};

std::string csv_escape(const std::string& cell);
std::string to_csv(const CsvTable& table);
// Writes atomically (temporary file, then rename); throws std::runtime_error naming the file.
void write_csv(const std::filesystem::path& file, const CsvTable& table);

// Parses CSV text (RFC 4180 quoting; \n or \r\n line ends). The first row is the header; a row
// whose cell count differs from the header's is an error naming `source` and the line.
CsvTable parse_csv(const std::string& text, const std::string& source);
// Reads and parses a CSV file; throws std::runtime_error naming the file.
CsvTable read_csv(const std::filesystem::path& file);

// A number with `decimals` fixed decimals; empty for nullopt or a non-finite value.
std::string fixed(std::optional<double> value, int decimals);

// Thesis-layout table (appendix B): a row per patient, then the Average, Median and Standard
// deviation rows of every numeric column. `label_columns` leading columns are text (patient,
// site); an empty numeric cell is left out of that column's statistics.
struct ThesisTable {
  struct Row {
    CsvRow labels;                              // label_columns cells
    std::vector<std::optional<double>> values;  // one per numeric column
    CsvRow extra;                               // trailing text cells (status, message, ...)
  };
  CsvRow header;        // labels, then numeric columns
  CsvRow extra_header;  // trailing text columns, empty in the summary rows
  int label_columns = 2;
  int decimals = 2;
  std::vector<Row> patients;

  CsvTable build() const;
};

}  // namespace tb::reports
