// The table type's renderers (Markdown, CSV, LaTeX, HTML) and its JSON form (see table.hpp).
//
// Design: a column of values expands into "parts" per format (the value, its interval, its
// reference), so Table 3.1's "Avg (SD) [s] | 95 % CI [s] | thesis" and its LaTeX
// "\multicolumn{3}{c}{Avg (SD) [s]}" over "ours & 95\,\% CI & thesis" come from one column.
// The byte layout (spaces around '|' and '&', the trailing space of an inline interval that is
// missing) is that of the hand-written writers this file replaced, so their files stay
// byte-identical (docs/notes/2026-12-25-table-type.md).
#include "swarmform/reports/table.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace swarmform::reports {

std::string fixed(double x, int decimals, const std::string& missing) {
  if (!std::isfinite(x)) return missing;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string s = buf;
  if (s == "-0" || s.rfind("-0.", 0) == 0) {  // never print a negative zero
    if (s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  }
  return s;
}

std::string format_number(double x, const NumberFormat& f, const std::string& missing) {
  if (!std::isfinite(x)) return missing;
  switch (f.kind) {
    case NumberFormat::Fixed:
      return fixed(x, f.digits, missing);
    case NumberFormat::General: {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.*g", f.digits, x);
      return buf;
    }
    case NumberFormat::Shortest: {
      char buf[64];
      const auto res = std::to_chars(buf, buf + sizeof buf, x);
      return std::string(buf, res.ptr);
    }
  }
  return missing;
}

std::string latex_escape(const std::string& s) {
  std::string out;
  bool code = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '`') {
      out += code ? "}" : "\\texttt{";
      code = !code;
      continue;
    }
    if (code && c == '-' && i + 1 < s.size() && s[i + 1] == '-') {
      out += "-{}";
      continue;
    }
    switch (c) {
      case '&':
      case '%':
      case '_':
      case '#':
      case '$':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '\n':
      case '\r':
        out += ' ';  // a blank line would end the paragraph (an error inside a tabular)
        break;
      default:
        out += c;
    }
  }
  if (code) out += '}';
  return out;
}

std::string markdown_cell(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (c == '|' || c == '\\') o += '\\';  // a bare | would end the cell
    if (c == '\n' || c == '\r')
      o += ' ';  // a newline would end the row
    else
      o += c;
  }
  return o;
}

std::string html_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

Cell Cell::number(double x) {
  Cell c;
  c.is_value = true;
  c.value = x;
  return c;
}

Cell Cell::estimate(double x, const Interval& ci, Text note) {
  Cell c = number(x);
  c.interval = ci;
  c.interval_note = std::move(note);
  return c;
}

namespace {

/// LaTeX source of a text.
std::string tex(const Text& t) { return t.latex.empty() ? latex_escape(t.text) : t.latex; }

/// HTML of a text: escaped, a `code` span as <code>.
std::string html(const std::string& s) {
  std::string out;
  bool code = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i < s.size() && s[i] != '`') continue;
    out += html_escape(s.substr(start, i - start));
    if (i < s.size()) {
      out += code ? "</code>" : "<code>";
      code = !code;
    }
    start = i + 1;
  }
  if (code) out += "</code>";
  return out;
}

std::string unit_suffix(const std::string& unit) { return unit.empty() ? "" : " [" + unit + "]"; }

/// What one output column holds of a table column.
enum class Part : unsigned char { Value, Interval, Reference };

struct Slot {
  std::size_t column;
  Part part;
};

/// The output columns of format `f`: Markdown and HTML split a value column into its value, an
/// interval column (IntervalLayout::Column) and a reference column; LaTeX does the same unless
/// stacked; CSV takes each column once.
std::vector<Slot> slots(const Table& t, Format f) {
  std::vector<Slot> out;
  const bool split = f != kCsv && !(f == kLatex && t.latex_stacked);
  for (std::size_t j = 0; j < t.columns.size(); ++j) {
    const Column& c = t.columns[j];
    if (!(c.formats & f)) continue;
    out.push_back({j, Part::Value});
    if (!split) continue;
    if (c.interval == IntervalLayout::Column) out.push_back({j, Part::Interval});
    if (c.reference) out.push_back({j, Part::Reference});
  }
  return out;
}

/// Number of output columns column `j` takes in `slots`.
std::size_t width_of(const std::vector<Slot>& s, std::size_t j) {
  std::size_t n = 0;
  for (const Slot& x : s) n += x.column == j ? 1 : 0;
  return n;
}

/// The strings of one format.
struct Style {
  bool latex;
  std::string missing;  // an undefined number
  std::string pm_open;  // before the spread
  std::string mark;     // after a marked reference
};

Style style_of(const Table& t, bool latex) {
  return latex ? Style{true, t.missing.latex.empty() ? t.missing.text : t.missing.latex,
                       " ($\\pm$ ", tex(t.mark)}
               : Style{false, t.missing.text, " (± ", t.mark.text};
}

std::string interval_text(const Interval& i, const NumberFormat& f) {
  // Appended piecewise: GCC 12's -Wrestrict misfires on "literal" + std::string (PR 105329).
  std::string s = "[";
  s += format_number(i.low, f, "");
  s += ", ";
  s += format_number(i.high, f, "");
  s += ']';
  return s;
}

/// A number with its spread (the spread's "-" is the same in every format: the writers this
/// replaced printed "12.71 ($\pm$ -)" for one converged run).
std::string with_spread(double v, double sd, const Column& c, const Table& t, const Style& st) {
  if (!std::isfinite(v)) return st.missing;
  std::string s = format_number(v, c.number, st.missing);
  if (c.spread) {
    s += st.pm_open;
    s += format_number(sd, c.number, t.missing.text);
    s += ')';
  }
  return s;
}

/// The interval of a cell, or its note; `missing` when neither.
std::string interval_of(const Cell& x, const Column& c, const Style& st,
                        const std::string& missing) {
  if (!x.interval_note.empty()) return st.latex ? tex(x.interval_note) : x.interval_note.text;
  return x.interval.defined() ? interval_text(x.interval, c.number) : missing;
}

/// One part of a cell, as text of the format (not yet escaped for Markdown / HTML texts).
std::string part_text(const Table& t, const Column& c, const Cell& x, Part p, const Style& st,
                      bool stacked, bool trailing_space) {
  if (!x.is_value) return st.latex ? tex(x.text) : x.text.text;
  switch (p) {
    case Part::Value: {
      std::string s = with_spread(x.value, x.sd, c, t, st);
      if (c.interval == IntervalLayout::Inline && !stacked) {
        const std::string i = interval_of(x, c, st, "");
        if (trailing_space || !i.empty()) s += ' ';
        s += i;
      }
      if (stacked && c.reference) {
        s += " (";
        s += with_spread(x.reference, x.reference_sd, c, t, st);
        if (x.marked) s += st.mark;
        s += ')';
      } else if (!c.reference && x.marked) {
        s += st.mark;
      }
      return s;
    }
    case Part::Interval:
      return interval_of(x, c, st, st.missing);
    case Part::Reference:
      return with_spread(x.reference, x.reference_sd, c, t, st) + (x.marked ? st.mark : "");
  }
  return {};
}

/// Header of one part.
std::string header_text(const Table& t, const Column& c, Part p, bool latex, bool grouped) {
  if (latex) {
    const std::string unit = c.unit.empty() ? "" : " [" + latex_escape(c.unit) + "]";
    if (!grouped) return tex(c.name) + unit;
    switch (p) {
      case Part::Value:
        return tex(t.value_label);
      case Part::Interval:
        return tex(t.interval_label);
      case Part::Reference:
        return tex(t.reference_label);
    }
  }
  switch (p) {
    case Part::Value:
      return c.name.text + unit_suffix(c.unit);
    case Part::Interval:
      return t.interval_label.text + unit_suffix(c.unit);
    case Part::Reference:
      return t.reference_label.text;
  }
  return {};
}

void check_shape(const Table& t) {
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (t.rows[r].size() != t.columns.size())
      throw std::invalid_argument("table: row " + std::to_string(r) + " has " +
                                  std::to_string(t.rows[r].size()) + " cells, the table " +
                                  std::to_string(t.columns.size()) + " columns");
}

bool is_break(const Table& t, std::size_t r) {
  for (const std::size_t b : t.breaks)
    if (b == r) return true;
  return false;
}

/// A LaTeX row: cells joined by " &", a non-empty cell after a space.
std::string latex_row(const std::vector<std::string>& cells) {
  std::string s;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    if (k) s += " &";
    if (!cells[k].empty()) {
      if (k) s += ' ';
      s += cells[k];
    }
  }
  return s + " \\\\\n";
}

}  // namespace

std::string render_markdown(const Table& t) {
  check_shape(t);
  const std::vector<Slot> s = slots(t, kMarkdown);
  const Style st = style_of(t, false);
  std::string out;
  if (!t.caption.text.empty()) out += t.caption.text + "\n\n";
  out += '|';
  for (const Slot& x : s)
    out += ' ' + markdown_cell(header_text(t, t.columns[x.column], x.part, false, false)) + " |";
  out += "\n|";
  for (const Slot& x : s) out += t.columns[x.column].align == Align::Right ? "---:|" : "---|";
  out += '\n';
  for (const auto& row : t.rows) {
    out += '|';
    for (const Slot& x : s) {
      const Column& c = t.columns[x.column];
      out += ' ';
      out += markdown_cell(part_text(t, c, row[x.column], x.part, st, false, true));
      out += " |";
    }
    out += '\n';
  }
  if (!t.notes.empty()) {
    out += '\n';
    for (const Text& n : t.notes) out += n.text + '\n';
  }
  return out;
}

std::string render_csv(const Table& t) {
  check_shape(t);
  std::string out;
  bool first = true;
  for (const Column& c : t.columns) {
    if (!(c.formats & kCsv)) continue;
    if (!first) out += ',';
    first = false;
    out += csv_field(c.key.empty() ? c.name.text : c.key);
  }
  out += '\n';
  for (const auto& row : t.rows) {
    first = true;
    for (std::size_t j = 0; j < t.columns.size(); ++j) {
      const Column& c = t.columns[j];
      if (!(c.formats & kCsv)) continue;
      if (!first) out += ',';
      first = false;
      const Cell& x = row[j];
      out += x.is_value ? format_number(x.value, c.csv, "") : csv_field(x.text.text);
    }
    out += '\n';
  }
  return out;
}

std::string render_latex(const Table& t) {
  check_shape(t);
  const std::vector<Slot> s = slots(t, kLatex);
  const Style st = style_of(t, true);
  const bool booktabs = t.latex_frame == LatexFrame::Booktabs;
  std::string out = "\\begin{table}[ht]\n\\centering\n";
  if (booktabs) {
    out += "\\caption{" + tex(t.caption) + "}\n";
    if (!t.latex_label.empty()) out += "\\label{" + t.latex_label + "}\n";
  } else {
    out += "\\small\n";
  }
  out += "\\begin{tabular}{";
  for (const Slot& x : s) out += t.columns[x.column].align == Align::Right ? 'r' : 'l';
  out += booktabs ? "}\n\\toprule\n" : "}\n\\hline\n";
  // A group row above when a column takes more than one output column.
  bool grouped = false;
  for (std::size_t j = 0; j < t.columns.size(); ++j) grouped = grouped || width_of(s, j) > 1;
  if (grouped) {
    std::vector<std::string> cells;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const std::size_t j = s[k].column;
      if (k > 0 && s[k - 1].column == j) continue;
      const std::size_t w = width_of(s, j);
      const Column& c = t.columns[j];
      cells.push_back(w > 1 ? "\\multicolumn{" + std::to_string(w) + "}{c}{" +
                                  header_text(t, c, Part::Value, true, false) + "}"
                            : std::string());
    }
    out += latex_row(cells);
  }
  {
    std::vector<std::string> cells;
    for (const Slot& x : s)
      cells.push_back(
          header_text(t, t.columns[x.column], x.part, true, grouped && width_of(s, x.column) > 1));
    out += latex_row(cells);
  }
  out += booktabs ? "\\midrule\n" : "\\hline\n";
  bool intervals_below = false;
  if (t.latex_stacked)
    for (const Slot& x : s) intervals_below |= t.columns[x.column].interval != IntervalLayout::None;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (r > 0 && is_break(t, r)) out += booktabs ? "\\midrule\n" : "\\hline\n";
    const auto& row = t.rows[r];
    std::vector<std::string> cells;
    for (const Slot& x : s)
      cells.push_back(
          part_text(t, t.columns[x.column], row[x.column], x.part, st, t.latex_stacked, false));
    out += latex_row(cells);
    if (!intervals_below) continue;
    // The second line: the intervals in \scriptsize under their values. Its first key_columns
    // cells are empty and the next one always takes its space (the hand-written writers'
    // layout, kept byte for byte).
    std::string line;
    for (std::size_t k = 0; k < t.key_columns && k < s.size(); ++k) line += " &";
    for (std::size_t k = t.key_columns; k < s.size(); ++k) {
      const Column& c = t.columns[s[k].column];
      const Cell& x = row[s[k].column];
      const std::string text = c.interval != IntervalLayout::None && x.is_value
                                   ? "{\\scriptsize " + interval_of(x, c, st, st.missing) + "}"
                                   : std::string();
      if (k > t.key_columns) line += " &";
      if (!text.empty() || k == t.key_columns) line += ' ';
      line += text;
    }
    out += line + " \\\\\n";
  }
  if (booktabs) {
    out += "\\bottomrule\n\\end{tabular}\n";
    if (!t.notes.empty()) {
      out += "\\par\\smallskip{\\footnotesize ";
      for (std::size_t k = 0; k < t.notes.size(); ++k) {
        if (k) out += ' ';
        out += tex(t.notes[k]);
      }
      out += "}\n";
    }
  } else {
    out += "\\hline\n\\end{tabular}\n\\caption{" + tex(t.caption) + "}\n";
  }
  return out + "\\end{table}\n";
}

std::string render_html(const Table& t) {
  check_shape(t);
  const std::vector<Slot> s = slots(t, kHtml);
  const Style st = style_of(t, false);
  std::string out;
  if (!t.caption.text.empty()) out += "<p class=\"caption\">" + html(t.caption.text) + "</p>\n";
  out += "<table class=\"data\">\n<thead><tr>";
  for (const Slot& x : s) {
    const Column& c = t.columns[x.column];
    out += c.align == Align::Left ? "<th class=\"l\">" : "<th>";
    out += html(header_text(t, c, x.part, false, false)) + "</th>";
  }
  out += "</tr></thead>\n<tbody>\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    out += r > 0 && is_break(t, r) ? "<tr class=\"break\">" : "<tr>";
    for (const Slot& x : s) {
      const Column& c = t.columns[x.column];
      out += c.align == Align::Left ? "<td class=\"l\">" : "<td>";
      out += html(part_text(t, c, t.rows[r][x.column], x.part, st, false, false)) + "</td>";
    }
    out += "</tr>\n";
  }
  out += "</tbody></table>\n";
  for (const Text& n : t.notes) out += "<p class=\"note\">" + html(n.text) + "</p>\n";
  return out;
}

// ---- JSON ---------------------------------------------------------------------------------

namespace {
using Json = nlohmann::json;

Json text_json(const Text& t) {
  Json j = Json::object();
  j["text"] = t.text;
  if (!t.latex.empty()) j["latex"] = t.latex;
  return j;
}

Json num_json(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }

Json format_json(const NumberFormat& f) {
  static const char* kinds[] = {"fixed", "general", "shortest"};
  return Json{{"kind", kinds[f.kind]}, {"digits", f.digits}};
}

struct Reader {
  const std::string& source;
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(source + ": table: " + what);
  }
  const Json& member(const Json& j, const char* key, const char* where) const {
    if (!j.is_object()) fail(std::string(where) + " is not an object");
    const auto it = j.find(key);
    if (it == j.end()) fail(std::string(where) + ": field '" + key + "' missing");
    return *it;
  }
  std::string str(const Json& j, const char* key, const char* where, bool required = false) const {
    if (!j.is_object()) fail(std::string(where) + " is not an object");
    const auto it = j.find(key);
    if (it == j.end()) {
      if (required) fail(std::string(where) + ": field '" + key + "' missing");
      return {};
    }
    if (!it->is_string()) fail(std::string(where) + ": field '" + key + "' is not a string");
    return it->get<std::string>();
  }
  Text text(const Json& j, const char* where) const {
    return Text(str(j, "text", where, true), str(j, "latex", where));
  }
  Text text_at(const Json& j, const char* key, const Text& def) const {
    if (!j.contains(key)) return def;
    return text(j.at(key), key);
  }
  double num(const Json& j, const char* key, const char* where) const {
    const auto it = j.find(key);
    if (it == j.end() || it->is_null()) return kUndefined;
    if (!it->is_number()) fail(std::string(where) + ": field '" + key + "' is not a number");
    return it->get<double>();
  }
  long integer(const Json& j, const char* key, const char* where, long lo, long hi,
               long def) const {
    const auto it = j.find(key);
    if (it == j.end()) return def;
    if (!it->is_number_integer())
      fail(std::string(where) + ": field '" + key + "' is not an integer");
    const long v = it->get<long>();
    if (v < lo || v > hi)
      fail(std::string(where) + ": field '" + key + "' = " + std::to_string(v) + ", allowed [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }
  bool flag(const Json& j, const char* key, const char* where) const {
    const auto it = j.find(key);
    if (it == j.end()) return false;
    if (!it->is_boolean()) fail(std::string(where) + ": field '" + key + "' is not true/false");
    return it->get<bool>();
  }
  NumberFormat format(const Json& j, const char* key, NumberFormat def) const {
    if (!j.contains(key)) return def;
    const Json& f = j.at(key);
    const std::string k = str(f, "kind", key, true);
    NumberFormat out;
    if (k == "fixed")
      out.kind = NumberFormat::Fixed;
    else if (k == "general")
      out.kind = NumberFormat::General;
    else if (k == "shortest")
      out.kind = NumberFormat::Shortest;
    else
      fail(std::string(key) + ": kind '" + k + "', allowed fixed, general, shortest");
    out.digits = static_cast<int>(integer(f, "digits", key, 0, 17, 2));
    return out;
  }
};
}  // namespace

std::string to_json(const Table& t) {
  Json j = Json::object();
  j["caption"] = text_json(t.caption);
  Json cols = Json::array();
  for (const Column& c : t.columns) {
    Json x = Json::object();
    if (!c.key.empty()) x["key"] = c.key;
    x["name"] = text_json(c.name);
    if (!c.unit.empty()) x["unit"] = c.unit;
    x["align"] = c.align == Align::Left ? "left" : "right";
    x["formats"] = c.formats;
    x["number"] = format_json(c.number);
    x["csv"] = format_json(c.csv);
    if (c.spread) x["spread"] = true;
    if (c.interval != IntervalLayout::None)
      x["interval"] = c.interval == IntervalLayout::Column ? "column" : "inline";
    if (c.reference) x["reference"] = true;
    cols.push_back(std::move(x));
  }
  j["columns"] = std::move(cols);
  Json rows = Json::array();
  for (const auto& row : t.rows) {
    Json r = Json::array();
    for (const Cell& c : row) {
      if (!c.is_value) {
        r.push_back(text_json(c.text));
        continue;
      }
      Json v = Json::object();
      v["value"] = num_json(c.value);
      if (std::isfinite(c.sd)) v["sd"] = c.sd;
      if (c.interval.defined()) v["interval"] = Json::array({c.interval.low, c.interval.high});
      if (!c.interval_note.empty()) v["note"] = text_json(c.interval_note);
      if (std::isfinite(c.reference)) v["reference"] = c.reference;
      if (std::isfinite(c.reference_sd)) v["reference_sd"] = c.reference_sd;
      if (c.marked) v["marked"] = true;
      r.push_back(std::move(v));
    }
    rows.push_back(std::move(r));
  }
  j["rows"] = std::move(rows);
  j["breaks"] = t.breaks;
  Json notes = Json::array();
  for (const Text& n : t.notes) notes.push_back(text_json(n));
  j["notes"] = std::move(notes);
  j["key_columns"] = t.key_columns;
  if (!t.latex_label.empty()) j["latex_label"] = t.latex_label;
  j["latex_frame"] = t.latex_frame == LatexFrame::Booktabs ? "booktabs" : "plain";
  j["latex_stacked"] = t.latex_stacked;
  j["interval_label"] = text_json(t.interval_label);
  j["reference_label"] = text_json(t.reference_label);
  j["value_label"] = text_json(t.value_label);
  j["mark"] = text_json(t.mark);
  j["missing"] = text_json(t.missing);
  return j.dump() + "\n";
}

Table table_from_json(const std::string& text, const std::string& source) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    throw std::runtime_error(source + ": table: not JSON (" + e.what() + ")");
  }
  const Reader rd{source};
  Table t;
  t.caption = rd.text(rd.member(j, "caption", "table"), "caption");
  const Json& cols = rd.member(j, "columns", "table");
  if (!cols.is_array()) rd.fail("columns is not an array");
  for (const Json& x : cols) {
    Column c;
    c.key = rd.str(x, "key", "column");
    c.name = rd.text(rd.member(x, "name", "column"), "column name");
    c.unit = rd.str(x, "unit", "column");
    const std::string a = rd.str(x, "align", "column");
    if (a != "left" && a != "right" && !a.empty())
      rd.fail("column align '" + a + "', allowed left, right");
    c.align = a == "left" ? Align::Left : Align::Right;
    c.formats = static_cast<unsigned>(rd.integer(x, "formats", "column", 0, kEvery, kEvery));
    c.number = rd.format(x, "number", c.number);
    c.csv = rd.format(x, "csv", c.csv);
    c.spread = rd.flag(x, "spread", "column");
    const std::string i = rd.str(x, "interval", "column");
    if (!i.empty() && i != "column" && i != "inline")
      rd.fail("column interval '" + i + "', allowed column, inline");
    c.interval = i == "column"   ? IntervalLayout::Column
                 : i == "inline" ? IntervalLayout::Inline
                                 : IntervalLayout::None;
    c.reference = rd.flag(x, "reference", "column");
    t.columns.push_back(std::move(c));
  }
  const Json& rows = rd.member(j, "rows", "table");
  if (!rows.is_array()) rd.fail("rows is not an array");
  for (const Json& r : rows) {
    if (!r.is_array() || r.size() != t.columns.size())
      rd.fail("row " + std::to_string(t.rows.size()) + ": expected an array of " +
              std::to_string(t.columns.size()) + " cells");
    std::vector<Cell> row;
    for (const Json& x : r) {
      if (!x.is_object()) rd.fail("a cell is not an object");
      if (!x.contains("value")) {
        row.emplace_back(rd.text(x, "cell"));
        continue;
      }
      Cell c = Cell::number(rd.num(x, "value", "cell"));
      c.sd = rd.num(x, "sd", "cell");
      if (x.contains("interval")) {
        const Json& i = x.at("interval");
        if (!i.is_array() || i.size() != 2 || !i[0].is_number() || !i[1].is_number())
          rd.fail("cell interval: expected [low, high]");
        c.interval = {i[0].get<double>(), i[1].get<double>()};
      }
      if (x.contains("note")) c.interval_note = rd.text(x.at("note"), "cell note");
      c.reference = rd.num(x, "reference", "cell");
      c.reference_sd = rd.num(x, "reference_sd", "cell");
      c.marked = rd.flag(x, "marked", "cell");
      row.push_back(std::move(c));
    }
    t.rows.push_back(std::move(row));
  }
  if (j.contains("breaks")) {
    const Json& b = j.at("breaks");
    if (!b.is_array()) rd.fail("breaks is not an array");
    for (const Json& x : b) {
      if (!x.is_number_unsigned() || x.get<std::size_t>() >= t.rows.size())
        rd.fail("a break is not a row index in [0, " + std::to_string(t.rows.size()) + ")");
      t.breaks.push_back(x.get<std::size_t>());
    }
  }
  if (j.contains("notes")) {
    const Json& n = j.at("notes");
    if (!n.is_array()) rd.fail("notes is not an array");
    for (const Json& x : n) t.notes.push_back(rd.text(x, "note"));
  }
  t.key_columns = static_cast<std::size_t>(
      rd.integer(j, "key_columns", "table", 0, static_cast<long>(t.columns.size()), 0));
  t.latex_label = rd.str(j, "latex_label", "table");
  const std::string frame = rd.str(j, "latex_frame", "table");
  if (!frame.empty() && frame != "booktabs" && frame != "plain")
    rd.fail("latex_frame '" + frame + "', allowed booktabs, plain");
  t.latex_frame = frame == "plain" ? LatexFrame::Plain : LatexFrame::Booktabs;
  t.latex_stacked = rd.flag(j, "latex_stacked", "table");
  t.interval_label = rd.text_at(j, "interval_label", t.interval_label);
  t.reference_label = rd.text_at(j, "reference_label", t.reference_label);
  t.value_label = rd.text_at(j, "value_label", t.value_label);
  t.mark = rd.text_at(j, "mark", t.mark);
  t.missing = rd.text_at(j, "missing", t.missing);
  return t;
}

}  // namespace swarmform::reports
