#pragma once
// Helpers shared by the files that build the tables (tables.cpp: Tables 3.1 and 3.2;
// sweep_table.cpp: the sweep table). Private to reports/.
#include <string>

#include "swarmform/reports/table.hpp"

namespace swarmform::reports::tables_detail {

/// %.*g text (for p-values and dof, whose magnitude varies), empty for NaN/inf.
inline std::string general(double x, int digits) {
  return format_number(x, {NumberFormat::General, digits}, "");
}

/// "95" for 0.95: the interval level in percent.
inline std::string percent(double confidence) { return general(100.0 * confidence, 6); }

inline std::string with_note(const std::string& caption, const std::string& note) {
  return note.empty() ? caption : caption + " " + note;
}

/// A column shown only in CSV, its numbers as `f`.
inline Column data_column(const std::string& key, NumberFormat f = {NumberFormat::Fixed, 4}) {
  Column c(key);
  c.key = key;
  c.formats = kCsv;
  c.csv = f;
  return c;
}

}  // namespace swarmform::reports::tables_detail
