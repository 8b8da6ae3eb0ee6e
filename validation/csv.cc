#include "validation/csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace rockcreep::validation {

namespace {

std::string trim(const std::string &s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// Splits one line into fields, honouring double quotes.
std::vector<std::string> split_fields(const std::string &line, const std::string &path, int line_number) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(trim(field));
      field.clear();
    } else {
      field += c;
    }
  }
  if (quoted) throw CsvError(path + ":" + std::to_string(line_number) + ": unterminated quoted field");
  fields.push_back(trim(field));
  return fields;
}

}  // namespace

bool CsvTable::has_column(const std::string &name) const {
  for (const auto &c : columns)
    if (c == name) return true;
  return false;
}

std::size_t CsvTable::column(const std::string &name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  throw CsvError(path + ": no column '" + name + "'");
}

const std::string &CsvTable::text(std::size_t row, const std::string &name) const {
  const std::size_t c = column(name);
  if (row >= rows.size())
    throw CsvError(path + ": row index " + std::to_string(row) + " out of range (" +
                   std::to_string(rows.size()) + " data rows)");
  return rows[row][c];
}

double CsvTable::number(std::size_t row, const std::string &name) const {
  const std::string &field = text(row, name);
  const std::string where = path + ":" + std::to_string(line_numbers[row]) + ": column '" + name + "': ";
  if (field.empty()) throw CsvError(where + "empty field where a number is expected");
  errno = 0;
  char *end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(value))
    throw CsvError(where + "'" + field + "' is not a finite number");
  return value;
}

std::vector<double> CsvTable::numbers(const std::string &name) const {
  std::vector<double> values(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) values[r] = number(r, name);
  return values;
}

CsvTable parse_csv(const std::string &text, const std::string &path) {
  CsvTable table;
  table.path = path;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty() && line[0] == '#') {
      std::string p = line.substr(1);
      if (!p.empty() && p[0] == ' ') p.erase(0, 1);
      table.provenance.push_back(p);
      continue;
    }
    if (trim(line).empty()) continue;
    auto fields = split_fields(line, path, line_number);
    if (!have_header) {
      for (const auto &f : fields)
        if (f.empty())
          throw CsvError(path + ":" + std::to_string(line_number) + ": empty column name in the header");
      table.columns = std::move(fields);
      table.header_line = line_number;
      have_header = true;
      continue;
    }
    if (fields.size() != table.columns.size())
      throw CsvError(path + ":" + std::to_string(line_number) + ": " + std::to_string(fields.size()) +
                     " fields, the header has " + std::to_string(table.columns.size()));
    table.rows.push_back(std::move(fields));
    table.line_numbers.push_back(line_number);
  }
  if (!have_header) throw CsvError(path + ": no header row");
  return table;
}

CsvTable read_csv(const std::string &path) {
  std::ifstream in(path);
  if (!in) throw CsvError(path + ": cannot open the file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_csv(buffer.str(), path);
}

}  // namespace rockcreep::validation
