#pragma once
/// \file oracle_table.hpp
/// A small reader for the oracle CSV files in tests/data/oracles (header by name, no quoting),
/// for test suites that link only the solver libraries and not experiments/csv.hpp.
#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace oracle {

/// The header and the rows of one oracle CSV file, as text cells.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  /// Index of column `name`; throws when the file has no such column.
  std::size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error("oracle: missing column " + name);
    return static_cast<std::size_t>(it - header.begin());
  }
};

/// Reads `path` (CRLF tolerated, blank lines skipped); throws when it cannot be opened.
inline Table read_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open the oracle " + path);
  Table t;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (t.header.empty())
      t.header = cells;
    else
      t.rows.push_back(cells);
  }
  return t;
}

}  // namespace oracle
