/// \file csv.cpp
/// CsvTable (csv.hpp). The text is kept in one string and cells are (offset, length) pairs
/// into it, so a table of thousands of rows costs two allocations plus the index, and moving
/// the table cannot invalidate anything (offsets survive a std::string move, views might not).
#include "swarmform/experiments/csv.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace swarmform::experiments {

namespace {

/// 's' in single quotes (built by append: GCC 12 warns falsely on "'" + std::string + "'").
std::string in_quotes(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out.push_back('\'');
  out.append(s);
  out.push_back('\'');
  return out;
}

std::string at_line(const std::string& source, std::size_t line) {
  return source + ":" + std::to_string(line) + ": ";
}

}  // namespace

CsvTable CsvTable::parse(std::string text, std::string source) {
  CsvTable t;
  t.text_ = std::move(text);
  t.source_ = std::move(source);
  const std::string_view all = t.text_;

  std::size_t pos = 0;
  if (all.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;  // UTF-8 byte-order mark
  std::size_t line_no = 0;
  std::vector<Span> row;
  while (pos < all.size()) {
    ++line_no;
    std::size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    std::size_t stop = end;
    if (stop > pos && all[stop - 1] == '\r') --stop;
    const std::size_t begin = pos;
    pos = end + 1;
    if (stop == begin) continue;  // blank line

    row.clear();
    std::size_t cell = begin;
    while (true) {
      const std::size_t comma = all.find(',', cell);
      const std::size_t cell_end = (comma == std::string_view::npos || comma > stop) ? stop : comma;
      row.push_back({cell, cell_end - cell});
      if (cell_end == stop) break;
      cell = cell_end + 1;
    }

    if (t.header_.empty()) {
      for (const Span& s : row) {
        std::string name(all.substr(s.offset, s.length));
        if (name.empty()) {
          throw std::runtime_error(at_line(t.source_, line_no) + "empty column name in header");
        }
        if (std::find(t.header_.begin(), t.header_.end(), name) != t.header_.end()) {
          throw std::runtime_error(at_line(t.source_, line_no) + "duplicate column " +
                                   in_quotes(name) + " in header");
        }
        t.header_.push_back(std::move(name));
      }
      continue;
    }
    if (row.size() != t.header_.size()) {
      throw std::runtime_error(at_line(t.source_, line_no) + "expected " +
                               std::to_string(t.header_.size()) +
                               " cells (as in the header), found " + std::to_string(row.size()));
    }
    t.cells_.insert(t.cells_.end(), row.begin(), row.end());
    t.lines_.push_back(line_no);
  }
  if (t.header_.empty()) throw std::runtime_error(t.source_ + ": empty CSV (no header line)");
  return t;
}

std::optional<std::size_t> CsvTable::find_column(std::string_view name) const {
  const auto it = std::find(header_.begin(), header_.end(), name);
  if (it == header_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - header_.begin());
}

std::size_t CsvTable::column(std::string_view name) const {
  if (const auto c = find_column(name)) return *c;
  throw std::runtime_error(source_ + ": missing column " + in_quotes(name));
}

std::string_view CsvTable::cell(std::size_t row, std::size_t col) const {
  const Span s = cells_[row * header_.size() + col];
  return std::string_view(text_).substr(s.offset, s.length);
}

std::string CsvTable::cell_error(std::size_t row, std::size_t col, std::string_view what) const {
  return at_line(source_, lines_[row]) + "column " + in_quotes(header_[col]) + ": " +
         std::string(what);
}

std::optional<double> parse_double(std::string_view text) {
  double x = 0.0;
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, x);
  if (ec != std::errc{} || end != last || !std::isfinite(x)) return std::nullopt;
  return x;
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string_view text = cell(row, col);
  double x = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec == std::errc::result_out_of_range) {
    throw std::runtime_error(
        cell_error(row, col, in_quotes(text) + " is out of range for a double"));
  }
  if (ec != std::errc{} || end != text.data() + text.size() || !std::isfinite(x)) {
    throw std::runtime_error(cell_error(row, col, in_quotes(text) + " is not a finite number"));
  }
  return x;
}

std::int64_t CsvTable::integer(std::size_t row, std::size_t col) const {
  const std::string_view text = cell(row, col);
  std::int64_t x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec == std::errc::result_out_of_range) {
    throw std::runtime_error(cell_error(row, col, in_quotes(text) + " is out of range for int64"));
  }
  if (ec != std::errc{} || end != text.data() + text.size()) {
    throw std::runtime_error(cell_error(row, col, in_quotes(text) + " is not an integer"));
  }
  return x;
}

std::string read_text_file(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error("cannot read " + in_quotes(path.string()) + ": is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot open " + in_quotes(path.string()) + ": " +
                             std::strerror(errno));
  }
  // Chunked and capped: a device such as /dev/zero must end in this error, not in bad_alloc.
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw std::runtime_error(in_quotes(path.string()) + ": larger than " +
                               std::to_string(max_bytes >> 20) + " MiB, refused (a device?)");
  }
  if (in.bad()) throw std::runtime_error("cannot read " + in_quotes(path.string()));
  return text;
}

CsvTable read_csv(const std::filesystem::path& path) {
  return CsvTable::parse(read_text_file(path), path.string());
}

}  // namespace swarmform::experiments
