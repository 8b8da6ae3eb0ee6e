#include "validation/seed_data.h"

#include <cmath>

namespace rockcreep::validation {

double si_factor(const std::string &unit) {
  if (unit == "Pa" || unit == "-" || unit == "1/s" || unit == "m/s" || unit == "m" || unit == "s") return 1;
  if (unit == "kPa") return 1e3;
  if (unit == "MPa") return 1e6;
  if (unit == "GPa") return 1e9;
  if (unit == "mm") return 1e-3;
  if (unit == "h") return 3600;
  throw CsvError("unknown unit '" + unit + "'");
}

const ReferenceResult &ReferenceResults::find(const std::string &quantity,
                                              const std::string &condition) const {
  for (const auto &r : rows)
    if (r.quantity == quantity && r.condition == condition) return r;
  throw CsvError("reference results: no row with quantity '" + quantity + "' and condition '" + condition +
                 "'");
}

ReferenceResults load_reference_results(const std::string &path) {
  const CsvTable table = read_csv(path);
  ReferenceResults out;
  out.provenance = table.provenance;
  for (std::size_t r = 0; r < table.size(); ++r) {
    ReferenceResult row;
    row.quantity = table.text(r, "quantity");
    row.condition = table.text(r, "condition");
    row.text = table.text(r, "value");
    row.unit = table.text(r, "unit");
    row.source = table.text(r, "source");
    try {
      row.value = table.number(r, "value");
      row.numeric = true;
    } catch (const CsvError &) {
      row.numeric = false;  // a verbal result such as "none (strain rate decays to ~0)"
    }
    if (row.numeric) {
      try {
        row.value_si = row.value * si_factor(row.unit);
      } catch (const CsvError &e) {
        throw CsvError(path + ":" + std::to_string(table.line_numbers[r]) + ": column 'unit': " + e.what());
      }
    }
    out.rows.push_back(std::move(row));
  }
  return out;
}

Table1 load_table1(const std::string &path) {
  const CsvTable table = read_csv(path);
  Table1 out;
  out.provenance = table.provenance;
  for (std::size_t r = 0; r < table.size(); ++r) {
    PscScheme s;
    const double id = table.number(r, "scheme");
    if (id != std::floor(id) || id < 1)
      throw CsvError(path + ":" + std::to_string(table.line_numbers[r]) +
                     ": column 'scheme': expected a positive integer");
    s.scheme = static_cast<int>(id);
    s.activation_stress = table.number(r, "sigma_a_MPa") * 1e6;
    s.beta1 = table.number(r, "beta1_m_per_s");
    s.beta2 = table.number(r, "beta2");
    out.schemes.push_back(s);
  }
  return out;
}

}  // namespace rockcreep::validation
