// terminal_markdown() (tables.hpp): a wide Markdown table folded into blocks for a terminal.
#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include "swarmform/reports/tables.hpp"

namespace swarmform::reports {

// ---------------------------------------------------------------------------------------------
// terminal_markdown (tables.hpp): Table 3.2's lines are ~280 columns wide, which a terminal
// folds into an unreadable mess; the files keep the wide table, the terminal gets blocks.

namespace {
/// Columns a UTF-8 text takes (one per code point; "†" and "±" are one column).
std::size_t columns_of(std::string_view s) {
  std::size_t n = 0;
  for (const char c : s)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++n;
  return n;
}

/// The cells of a Markdown table row "| a | b |", trimmed; an escaped "\|" stays in its cell.
std::vector<std::string> row_cells(std::string_view line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  if (!cur.empty() && cur.find_first_not_of(' ') != std::string::npos) cells.push_back(cur);
  for (std::string& c : cells) {
    const auto b = c.find_first_not_of(' ');
    const auto e = c.find_last_not_of(' ');
    c = b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
  }
  return cells;
}

bool is_rule_row(const std::vector<std::string>& cells) {
  for (const std::string& c : cells)
    if (c.empty() || c.find_first_not_of("-:") != std::string::npos) return false;
  return !cells.empty();
}

void wrap_prose(std::string_view line, std::size_t width, std::string& out) {
  std::size_t used = 0;
  std::size_t i = 0;
  while (i < line.size()) {
    const std::size_t sp = line.find(' ', i);
    const std::string_view word =
        line.substr(i, sp == std::string_view::npos ? std::string_view::npos : sp - i);
    const std::size_t w = columns_of(word);
    if (used > 0 && used + 1 + w > width) {
      out += '\n';
      used = 0;
    } else if (used > 0) {
      out += ' ';
      ++used;
    }
    out += word;
    used += w;
    if (sp == std::string_view::npos) break;
    i = sp + 1;
  }
  out += '\n';
}

void fit_table(const std::vector<std::string_view>& lines, std::size_t width, std::size_t keys,
               std::string& out) {
  std::size_t widest = 0;
  for (const std::string_view l : lines) widest = std::max(widest, columns_of(l));
  std::vector<std::vector<std::string>> rows;
  for (const std::string_view l : lines) rows.push_back(row_cells(l));
  const std::size_t ncol = rows.front().size();
  bool regular = ncol > keys;
  for (const auto& r : rows) regular = regular && r.size() == ncol;
  if (widest <= width || !regular) {
    for (const std::string_view l : lines) (out += l) += '\n';
    return;
  }
  std::vector<std::size_t> colw(ncol, 3);
  for (const auto& r : rows)
    if (!is_rule_row(r))
      for (std::size_t j = 0; j < ncol; ++j) colw[j] = std::max(colw[j], columns_of(r[j]));
  // Groups of columns that stay together: a value, its interval and the thesis's value.
  std::vector<std::pair<std::size_t, std::size_t>> groups;  // [first, last)
  for (std::size_t j = keys; j < ncol; ++j) {
    const std::string& h = rows.front()[j];
    const bool joins = !groups.empty() && (h == "thesis" || (h.size() >= 2 && h.ends_with("CI")));
    if (joins)
      groups.back().second = j + 1;
    else
      groups.emplace_back(j, j + 1);
  }
  auto span_width = [&](std::size_t a, std::size_t b) {
    std::size_t w = 0;
    for (std::size_t j = a; j < b; ++j) w += colw[j] + 3;  // "| " + cell + " "
    return w;
  };
  const std::size_t key_w = span_width(0, keys) + 1;  // + the closing "|"
  std::size_t g = 0;
  bool first_block = true;
  while (g < groups.size()) {
    std::size_t end = g + 1;
    std::size_t w = key_w + span_width(groups[g].first, groups[g].second);
    while (end < groups.size() && w + span_width(groups[end].first, groups[end].second) <= width) {
      w += span_width(groups[end].first, groups[end].second);
      ++end;
    }
    if (!first_block) out += '\n';
    first_block = false;
    std::vector<std::size_t> cols;
    for (std::size_t j = 0; j < keys; ++j) cols.push_back(j);
    for (std::size_t k = g; k < end; ++k)
      for (std::size_t j = groups[k].first; j < groups[k].second; ++j) cols.push_back(j);
    for (const auto& r : rows) {
      const bool rule = is_rule_row(r);
      for (const std::size_t j : cols) {
        const std::size_t cw = columns_of(r[j]);
        if (rule) {
          // Keep the alignment colons, dashes to the column's width.
          const bool right = r[j].back() == ':';
          out += "| ";
          out += std::string(colw[j] - (right ? 1 : 0), '-');
          if (right) out += ':';
          out += ' ';
        } else {
          // Numbers right, labels left, as the rule row says.
          const bool right = rows.size() > 1 && is_rule_row(rows[1]) && rows[1][j].back() == ':';
          out += "| ";
          if (right) out += std::string(colw[j] - cw, ' ');
          out += r[j];
          if (!right) out += std::string(colw[j] - cw, ' ');
          out += ' ';
        }
      }
      out += "|\n";
    }
    g = end;
  }
}
}  // namespace

std::string terminal_markdown(std::string_view markdown, std::size_t width,
                              std::size_t key_columns) {
  width = std::max<std::size_t>(width, 40);
  std::string out;
  std::vector<std::string_view> table;
  std::size_t i = 0;
  auto flush = [&] {
    if (!table.empty()) fit_table(table, width, key_columns, out);
    table.clear();
  };
  while (i < markdown.size()) {
    std::size_t nl = markdown.find('\n', i);
    if (nl == std::string_view::npos) nl = markdown.size();
    const std::string_view line = markdown.substr(i, nl - i);
    if (!line.empty() && line.front() == '|') {
      table.push_back(line);
    } else {
      flush();
      if (columns_of(line) <= width)
        (out += line) += '\n';
      else
        wrap_prose(line, width, out);
    }
    i = nl + 1;
  }
  flush();
  if (!markdown.ends_with('\n') && !out.empty()) out.pop_back();
  return out;
}

}  // namespace swarmform::reports
