#pragma once
/// \file csv.hpp
/// A minimal, strict CSV reader for the project's input tables (the ORCA oracle vectors, the
/// assignment instances, scenario lists). The first line names the columns and cells are
/// looked up by name, so column order does not matter and extra columns are ignored. Every
/// error names the source, the 1-based line and, for cells, the column, so a bad input file
/// is fixed in one look.
///
/// Format accepted: cells separated by ',' with no quoting (a comma always separates cells;
/// none of our tables need quoted text); LF or CRLF line ends; an optional UTF-8 byte-order
/// mark; blank lines are skipped. Every row must have exactly as many cells as the header.
/// Header names must be non-empty and unique. Cells are taken verbatim (no trimming).
///
/// Numbers are parsed with std::from_chars (locale-independent, round-trips `%.17g` exactly):
/// the whole cell must be a number, leading '+' or blanks are rejected, and so are NaN and
/// infinities. All errors are std::runtime_error.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace swarmform::experiments {

/// A parsed CSV file: the header and rows of text cells; each row remembers its line number.
/// Cheap to move; cells are views into one owned copy of the text.
class CsvTable {
 public:
  /// Parses `text`; `source` names it in error messages (usually the path). Throws
  /// std::runtime_error on an empty input, a bad header, or a row with the wrong cell count.
  /// Cost O(size of text).
  static CsvTable parse(std::string text, std::string source);

  /// Name used in error messages (the path for read_csv()).
  const std::string& source() const { return source_; }
  /// Column names, in file order.
  const std::vector<std::string>& header() const { return header_; }
  /// Number of data rows (header and blank lines excluded).
  std::size_t rows() const { return lines_.size(); }
  /// Number of columns (cells per row).
  std::size_t columns() const { return header_.size(); }

  /// Index of column `name`; throws std::runtime_error "<source>: missing column '<name>'".
  std::size_t column(std::string_view name) const;
  /// Index of column `name`, or nothing if absent (for optional columns).
  std::optional<std::size_t> find_column(std::string_view name) const;

  /// 1-based line of row `row` in the source (row < rows()).
  std::size_t line(std::size_t row) const { return lines_[row]; }
  /// Text of a cell (row < rows(), col < columns()); valid while the table lives.
  std::string_view cell(std::size_t row, std::size_t col) const;
  /// The cell as a finite double; throws std::runtime_error
  /// "<source>:<line>: column '<name>': '<text>' is not a finite number" (or "out of range").
  double number(std::size_t row, std::size_t col) const;
  /// The cell as a signed 64-bit integer (decimal digits, optional '-'); throws like number().
  std::int64_t integer(std::size_t row, std::size_t col) const;

  /// Builds the message "<source>:<line of row>: column '<name of col>': <what>" so callers'
  /// own range checks read like the reader's errors.
  std::string cell_error(std::size_t row, std::size_t col, std::string_view what) const;

 private:
  struct Span {
    std::size_t offset;
    std::size_t length;
  };
  std::string text_;    // the whole input; cells point into it by offset
  std::string source_;  // for messages
  std::vector<std::string> header_;
  std::vector<Span> cells_;         // row-major, rows() x columns()
  std::vector<std::size_t> lines_;  // 1-based source line of each row
};

/// Largest input table read_text_file() accepts by default [bytes] (64 MiB; the oracle tables
/// are < 1 MiB).
inline constexpr std::size_t kMaxTableBytes = std::size_t{64} << 20;

/// The whole file at `path`; throws std::runtime_error naming it when it is a directory,
/// cannot be read, or holds more than `max_bytes` (read in chunks, so /dev/zero stops there).
std::string read_text_file(const std::filesystem::path& path,
                           std::size_t max_bytes = kMaxTableBytes);

/// Reads and parses the file at `path` (see CsvTable::parse, read_text_file); throws
/// std::runtime_error naming the path when it cannot be read. Cost O(file size).
CsvTable read_csv(const std::filesystem::path& path);

/// Strict double parse of a whole string (std::from_chars, finite only), or nothing.
std::optional<double> parse_double(std::string_view text);

}  // namespace swarmform::experiments
