// A small CSV reader for the lab and seed data files (validation/data/).
// Each data file starts with '#' comment lines that name the original source, units and accuracy; the
// reader keeps them verbatim as provenance so that every table or plot built from a file can cite it.
// Then one header row of column names, then data rows. Fields may be quoted ("a|b, c") with "" for a quote.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockcreep::validation {

// Bad or missing data; the message names the file, the row (1-based line number in the file) and column.
struct CsvError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class CsvTable {
 public:
  std::string path;                            // file it was read from
  std::vector<std::string> provenance;         // the '#' lines, without the leading '#' and one blank
  std::vector<std::string> columns;            // header names
  int header_line = 0;                         // line of the header in the file (1-based)
  std::vector<std::vector<std::string>> rows;  // data rows, each with columns.size() fields
  std::vector<int> line_numbers;               // line in the file of each data row (1-based)

  std::size_t size() const { return rows.size(); }
  bool has_column(const std::string &name) const;
  // Index of a named column; throws CsvError naming the file and the column when absent.
  std::size_t column(const std::string &name) const;
  // The raw text of a field.
  const std::string &text(std::size_t row, const std::string &name) const;
  // A field parsed as a number (the whole field must be a number); throws CsvError naming file/row/column.
  double number(std::size_t row, const std::string &name) const;
  // A whole column parsed as numbers.
  std::vector<double> numbers(const std::string &name) const;
};

// Reads a CSV file; throws CsvError when the file cannot be opened, has no header, or a row has the
// wrong number of fields.
CsvTable read_csv(const std::string &path);

// Parses CSV text (for tests); `path` is only used in error messages.
CsvTable parse_csv(const std::string &text, const std::string &path);

}  // namespace rockcreep::validation
