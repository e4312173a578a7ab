#pragma once
/// \file table.hpp
/// One table type for every table swarmform writes, and one set of renderers for it.
///
/// A Table is a value: a caption, columns (a name, a unit, an alignment, the formats they
/// appear in, how their numbers print), rows of cells and notes below. A cell holds either a
/// text or a value: a number with, as its column asks, a spread ("(± sd)"), an interval (or a
/// note in its place such as "n < 5"), a reference it is compared with (the thesis's value)
/// and a mark (the reference differs from ours). The renderers lay a value out per format:
///  - Markdown and HTML: the value; its interval in a column of its own ("95 % CI [s]") or
///    inline ("12.34 [11.90, 12.80]"); the reference in a column of its own ("thesis") with
///    the mark after it (" †").
///  - LaTeX (booktabs): the same columns under a two-row header whose first row spans each
///    value's columns (`\multicolumn`), or, with Table::latex_stacked, one column per value
///    holding "value (reference)" and a second line of intervals in `\scriptsize`.
///  - CSV (RFC 4180): one field per column shown in CSV (usually data columns of their own,
///    at more digits: a CSV is for reading back, not for looking at); an undefined number is
///    an empty field.
/// Tables 3.1 and 3.2 (tables.hpp), the sweep table (sweep_table.hpp), the summary and every
/// study's table (experiments/) are built as a Table; to_json()/table_from_json() carry one
/// to the report page, which renders it with render_html().
///
/// Escaping, per format: Markdown cells escape '|' and '\' with '\' and turn line breaks into
/// spaces; LaTeX escapes & % $ # _ { } ~ ^ \, turns line breaks into spaces and types a Markdown `code` span as \texttt (its
/// "--" kept as two hyphens); HTML escapes & < > " and types a `code` span as <code>; CSV
/// quotes a field holding ',', '"' or a line break, doubling its '"'. A Text may carry its
/// own LaTeX source (Text::latex), used verbatim.
///
/// Cost: rendering is linear in the cells; nothing here is on a hot path.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "swarmform/reports/run_record.hpp"
#include "swarmform/reports/statistics.hpp"

namespace swarmform::reports {

/// Output formats, as bits of Column::formats.
enum Format : unsigned {
  kMarkdown = 1u,                       ///< GitHub pipe table (.md)
  kCsv = 2u,                            ///< RFC 4180 (.csv)
  kLatex = 4u,                          ///< booktabs `table` environment (.tex)
  kHtml = 8u,                           ///< the report page
  kShown = kMarkdown | kLatex | kHtml,  ///< the formats for reading
  kEvery = kShown | kCsv,               ///< all four
};

/// Horizontal alignment of a column's cells (Markdown "---" / "---:", LaTeX l / r, HTML).
enum class Align : unsigned char { Left, Right };

/// A text, with an optional LaTeX source of its own.
struct Text {
  std::string text;   ///< for Markdown, HTML and CSV (Markdown `code` spans allowed)
  std::string latex;  ///< LaTeX source used verbatim; empty: latex_escape(text)
  Text() = default;
  Text(std::string t) : text(std::move(t)) {}  // NOLINT: a string is a text
  Text(const char* t) : text(t) {}             // NOLINT
  Text(std::string t, std::string l) : text(std::move(t)), latex(std::move(l)) {}
  bool empty() const { return text.empty() && latex.empty(); }  ///< both empty
};

/// How a number prints.
struct NumberFormat {
  enum Kind : unsigned char {
    Fixed,     ///< "%.*f" with `digits` decimals, never "-0.00" (fixed())
    General,   ///< "%.*g" with `digits` significant digits
    Shortest,  ///< the shortest text that reads back to the same double (std::to_chars)
  };
  Kind kind = Fixed;  ///< the style
  int digits = 2;     ///< decimals (Fixed) or significant digits (General), [0, 17]
};

/// Where a value column shows its cells' intervals.
enum class IntervalLayout : unsigned char {
  None,    ///< no interval
  Column,  ///< Markdown / HTML: a column of its own after the value (Table::interval_label)
  Inline,  ///< Markdown / HTML: "value [low, high]" in the value's cell
};

/// One column.
struct Column {
  std::string key;             ///< CSV header; empty: name.text
  Text name;                   ///< header (Markdown, HTML; LaTeX: name.latex or escaped)
  std::string unit;            ///< e.g. "s": " [s]" after the name; empty: none
  Align align = Align::Right;  ///< cells' alignment
  unsigned formats = kEvery;   ///< where the column appears (Format bits)
  NumberFormat number;         ///< values in Markdown, LaTeX and HTML
  NumberFormat csv{NumberFormat::Fixed, 4};  ///< values in CSV
  bool spread = false;                       ///< a value (and its reference) prints "v (± sd)"
  IntervalLayout interval = IntervalLayout::None;  ///< its cells' intervals
  bool reference = false;  ///< its cells' references (Table::reference_label), marked
  Column() = default;
  Column(Text n, Align a = Align::Right) : name(std::move(n)), align(a) {}  // NOLINT
  Column(const char* n) : name(n) {}                                        // NOLINT
  Column(std::string n) : name(std::move(n)) {}                             // NOLINT
};

/// One cell: a text, or a value with what its column shows of it.
struct Cell {
  bool is_value = false;             ///< a value (else: the text)
  Text text;                         ///< a text cell's content
  double value = kUndefined;         ///< the number; NaN: missing ("-", "--", empty in CSV)
  double sd = kUndefined;            ///< its spread (Column::spread); NaN prints "-"
  Interval interval;                 ///< its interval (Column::interval); undefined: missing
  Text interval_note;                ///< printed instead of the interval when not empty
  double reference = kUndefined;     ///< the value compared with (Column::reference)
  double reference_sd = kUndefined;  ///< its spread (Column::spread)
  bool marked = false;               ///< the mark, after the reference (else after the value)
  Cell() = default;
  Cell(Text t) : text(std::move(t)) {}         // NOLINT: a text cell
  Cell(std::string t) : text(std::move(t)) {}  // NOLINT
  Cell(const char* t) : text(t) {}             // NOLINT
  /// A value cell holding x (NaN: missing).
  static Cell number(double x);
  /// A value cell: x with its interval (or the note in its place when not empty).
  static Cell estimate(double x, const Interval& ci, Text note = {});
};

/// LaTeX frame of a table.
enum class LatexFrame : unsigned char {
  Booktabs,  ///< caption and label above; \toprule, \midrule, \bottomrule; notes in \footnotesize
  Plain,     ///< \small, \hline rules, the caption below, no notes (needs no package)
};

/// A table.
struct Table {
  Text caption;                         ///< one paragraph above the table; may be empty
  std::vector<Column> columns;          ///< in order
  std::vector<std::vector<Cell>> rows;  ///< each as many cells as columns
  std::vector<std::size_t> breaks;      ///< rows with a rule above them (LaTeX \midrule)
  std::vector<Text> notes;              ///< lines below the table
  std::size_t key_columns = 0;          ///< leading columns naming a row (LaTeX stacked lines)
  std::string latex_label;              ///< \label{...}; empty: none
  LatexFrame latex_frame = LatexFrame::Booktabs;  ///< see LatexFrame
  bool latex_stacked = false;                     ///< LaTeX: "value (reference)", intervals below
  Text interval_label{"95 % CI", "95\\,\\% CI"};  ///< header of an interval column
  Text reference_label{"thesis"};                 ///< header of a reference column
  Text value_label{"ours"};                       ///< LaTeX: header of a value under its group
  Text mark{" †", "$^\\dagger$"};                 ///< printed after a marked reference
  Text missing{"-", "--"};                        ///< an undefined number (CSV: empty)
};

/// The Markdown table: caption and a blank line (if any), the pipe table, then a blank line
/// and the notes, one per line (if any).
std::string render_markdown(const Table& t);
/// The CSV: a header of the CSV columns' keys, one line per row.
std::string render_csv(const Table& t);
/// The LaTeX `table` environment (LatexFrame).
std::string render_latex(const Table& t);
/// An HTML fragment: the caption as <p class="caption">, a <table class="data"> (a <thead>
/// row of <th>, rows of <td>; left-aligned cells carry class "l"), the notes as <p>.
/// Every text is escaped; nothing is fetched.
std::string render_html(const Table& t);

/// The table as one JSON object (every field; numbers shortest round-trip, NaN as null).
std::string to_json(const Table& t);
/// The table back from to_json()'s text; throws std::runtime_error naming `source` and the
/// field for malformed text.
Table table_from_json(const std::string& text, const std::string& source);

/// Fixed-point text of x with `decimals` digits, or `missing` when x is NaN/inf; never "-0.00".
std::string fixed(double x, int decimals, const std::string& missing = "-");
/// x as `format` prints it; `missing` when x is NaN/inf.
std::string format_number(double x, const NumberFormat& format, const std::string& missing);
/// `s` for LaTeX text: & % $ # _ { } ~ ^ \ escaped, line breaks as spaces, a `code` span as
/// \texttt{...} with "--" written "-{}-" (LaTeX would print a backtick as a quote and -- as an
/// en dash).
std::string latex_escape(const std::string& s);
/// `s` safe in one Markdown table cell: '|' and '\' escaped with '\', line breaks as spaces.
std::string markdown_cell(const std::string& s);
/// `s` for HTML text and attributes: & < > " as entities.
std::string html_escape(const std::string& s);
/// `s` as one CSV field (RFC 4180 quoting when it holds ',', '"' or a line break).
std::string csv_field(const std::string& s);

}  // namespace swarmform::reports
