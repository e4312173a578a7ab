// The table type's renderers (reports/table.hpp) against hand-written expected output.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "swarmform/reports/table.hpp"

using namespace swarmform::reports;

namespace {

/// A labelled text column and a value column with spread, interval column and reference; three
/// rows: every part defined and marked, every part missing, too few runs for an interval.
Table compared_table() {
  Table t;
  t.caption = "Cap `x` & <y>";
  t.latex_label = "tab:x";
  Column time(Text("Time", "$t$"));
  time.unit = "s";
  time.spread = true;
  time.interval = IntervalLayout::Column;
  time.reference = true;
  t.columns = {{"Name", Align::Left}, time};
  Cell full = Cell::estimate(1.5, {1.2, 1.8});
  full.sd = 0.25;
  full.reference = 1.4;
  full.reference_sd = 0.1;
  full.marked = true;
  Cell few = Cell::estimate(2.0, {}, Text("n < 5", "$n < 5$"));
  t.rows = {{"a|b\\c \"q\", r", full}, {"x\ny", Cell::number(kUndefined)}, {"few", few}};
  t.notes = {"Note 50 %"};
  return t;
}

/// A key column, a value with its interval inline and a reference, a Markdown/HTML-only text
/// column; a rule above the second row; LaTeX stacked.
Table stacked_table() {
  Table t;
  t.latex_stacked = true;
  t.key_columns = 1;
  Column k("k");
  k.number = {NumberFormat::General, 6};
  k.csv = {NumberFormat::Shortest, 17};
  Column mean(Text("Mean", "$\\bar x$"));
  mean.interval = IntervalLayout::Inline;
  mean.reference = true;
  Column count("Count");
  count.formats = kMarkdown | kHtml;
  t.columns = {k, mean, count};
  Cell m = Cell::estimate(1.234, {1.0, 1.5});
  m.reference = 1.3;
  m.marked = true;
  t.rows = {{Cell::number(100), m, "3"}, {Cell::number(0.1), Cell::number(kUndefined), "4"}};
  t.breaks = {1};
  return t;
}

}  // namespace

TEST(Table, MarkdownEscapesCellsAndLaysOutValueIntervalReference) {
  EXPECT_EQ(render_markdown(compared_table()),
            "Cap `x` & <y>\n\n"
            "| Name | Time [s] | 95 % CI [s] | thesis |\n"
            "|---|---:|---:|---:|\n"
            "| a\\|b\\\\c \"q\", r | 1.50 (± 0.25) | [1.20, 1.80] | 1.40 (± 0.10) † |\n"
            "| x y | - | - | - |\n"
            "| few | 2.00 (± -) | n < 5 | - |\n"
            "\nNote 50 %\n");
}

TEST(Table, LatexEscapesAndGroupsAValuesColumns) {
  EXPECT_EQ(render_latex(compared_table()),
            "\\begin{table}[ht]\n\\centering\n"
            "\\caption{Cap \\texttt{x} \\& <y>}\n\\label{tab:x}\n"
            "\\begin{tabular}{lrrr}\n\\toprule\n"
            " & \\multicolumn{3}{c}{$t$ [s]} \\\\\n"
            "Name & ours & 95\\,\\% CI & thesis \\\\\n"
            "\\midrule\n"
            "a|b\\textbackslash{}c \"q\", r & 1.50 ($\\pm$ 0.25) & [1.20, 1.80] & 1.40 ($\\pm$ "
            "0.10)$^\\dagger$ \\\\\n"
            "x y & -- & -- & -- \\\\\n"
            "few & 2.00 ($\\pm$ -) & $n < 5$ & -- \\\\\n"
            "\\bottomrule\n\\end{tabular}\n"
            "\\par\\smallskip{\\footnotesize Note 50 \\%}\n"
            "\\end{table}\n");
}

TEST(Table, CsvQuotesFieldsAndLeavesMissingNumbersEmpty) {
  EXPECT_EQ(render_csv(compared_table()),
            "Name,Time\n"
            "\"a|b\\c \"\"q\"\", r\",1.5000\n"
            "\"x\ny\",\n"
            "few,2.0000\n");
}

TEST(Table, HtmlEscapesEverythingAndMarksLeftCells) {
  EXPECT_EQ(render_html(compared_table()),
            "<p class=\"caption\">Cap <code>x</code> &amp; &lt;y&gt;</p>\n"
            "<table class=\"data\">\n<thead><tr><th class=\"l\">Name</th><th>Time [s]</th>"
            "<th>95 % CI [s]</th><th>thesis</th></tr></thead>\n<tbody>\n"
            "<tr><td class=\"l\">a|b\\c &quot;q&quot;, r</td><td>1.50 (± 0.25)</td>"
            "<td>[1.20, 1.80]</td><td>1.40 (± 0.10) †</td></tr>\n"
            "<tr><td class=\"l\">x\ny</td><td>-</td><td>-</td><td>-</td></tr>\n"
            "<tr><td class=\"l\">few</td><td>2.00 (± -)</td><td>n &lt; 5</td><td>-</td></tr>\n"
            "</tbody></table>\n<p class=\"note\">Note 50 %</p>\n");
  // A cell's text cannot open a tag, whatever it holds.
  Table t;
  t.columns = {"c"};
  t.rows = {{"</td><script>alert(1)</script>"}};
  EXPECT_EQ(render_html(t).find("<script>"), std::string::npos);
}

TEST(Table, InlineIntervalsInMarkdownStackedInLatex) {
  const Table t = stacked_table();
  // The missing inline interval keeps its space ("- "), as the sweep table always printed.
  EXPECT_EQ(render_markdown(t),
            "| k | Mean | thesis | Count |\n"
            "|---:|---:|---:|---:|\n"
            "| 100 | 1.23 [1.00, 1.50] | 1.30 † | 3 |\n"
            "| 0.1 | -  | - | 4 |\n");
  EXPECT_EQ(render_latex(t),
            "\\begin{table}[ht]\n\\centering\n\\caption{}\n"
            "\\begin{tabular}{rr}\n\\toprule\n"
            "k & $\\bar x$ \\\\\n\\midrule\n"
            "100 & 1.23 (1.30$^\\dagger$) \\\\\n"
            " & {\\scriptsize [1.00, 1.50]} \\\\\n"
            "\\midrule\n"
            "0.1 & -- (--) \\\\\n"
            " & {\\scriptsize --} \\\\\n"
            "\\bottomrule\n\\end{tabular}\n\\end{table}\n");
  EXPECT_EQ(render_csv(t), "k,Mean\n100,1.2340\n0.1,\n");
  EXPECT_NE(render_html(t).find("<tr class=\"break\"><td>0.1</td><td>-</td><td>-</td>"),
            std::string::npos);
}

TEST(Table, PlainLatexFrameHasNoPackageCommandsAndTheCaptionBelow) {
  Table t;
  t.caption = "C";
  t.latex_frame = LatexFrame::Plain;
  t.columns = {{"a", Align::Left}, "b"};
  t.rows = {{"1", "2"}};
  t.notes = {"not in LaTeX"};
  EXPECT_EQ(render_latex(t),
            "\\begin{table}[ht]\n\\centering\n\\small\n\\begin{tabular}{lr}\n\\hline\n"
            "a & b \\\\\n\\hline\n1 & 2 \\\\\n\\hline\n\\end{tabular}\n\\caption{C}\n"
            "\\end{table}\n");
}

TEST(Table, EscapersByFormat) {
  EXPECT_EQ(latex_escape("a_b & 50% #1 $x$ {y} ~ ^ \\ `--rules text`"),
            "a\\_b \\& 50\\% \\#1 \\$x\\$ \\{y\\} \\textasciitilde{} \\textasciicircum{} "
            "\\textbackslash{} \\texttt{-{}-rules text}");
  EXPECT_EQ(latex_escape("`open"), "\\texttt{open}");  // an unclosed span is closed
  EXPECT_EQ(markdown_cell("a|b\\c\r\nd"), "a\\|b\\\\c  d");
  EXPECT_EQ(html_escape("<a href=\"x\">&</a>"), "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;");
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("two\nlines"), "\"two\nlines\"");
}

TEST(Table, NumberFormats) {
  EXPECT_EQ(format_number(1.005, {NumberFormat::Fixed, 2}, "-"), "1.00");    // binary 1.005 < 1.005
  EXPECT_EQ(format_number(-0.0001, {NumberFormat::Fixed, 2}, "-"), "0.00");  // no "-0.00"
  EXPECT_EQ(format_number(12345.678, {NumberFormat::General, 3}, "-"), "1.23e+04");
  EXPECT_EQ(format_number(0.1, {NumberFormat::Shortest, 17}, ""), "0.1");
  EXPECT_EQ(format_number(kUndefined, {NumberFormat::Shortest, 17}, "x"), "x");
}

TEST(Table, RowOfTheWrongSizeIsRefused) {
  Table t;
  t.columns = {"a", "b"};
  t.rows = {{"1"}};
  EXPECT_THROW(render_markdown(t), std::invalid_argument);
  EXPECT_THROW(render_latex(t), std::invalid_argument);
}

TEST(Table, JsonRoundTripRendersTheSameInEveryFormat) {
  for (const Table& t : {compared_table(), stacked_table()}) {
    const Table back = table_from_json(to_json(t), "t.json");
    EXPECT_EQ(render_markdown(back), render_markdown(t));
    EXPECT_EQ(render_csv(back), render_csv(t));
    EXPECT_EQ(render_latex(back), render_latex(t));
    EXPECT_EQ(render_html(back), render_html(t));
    EXPECT_EQ(to_json(back), to_json(t));
  }
  // Bits survive: a value printed with 17 digits reads back exactly.
  Table t;
  Column c("x");
  c.csv = {NumberFormat::Shortest, 17};
  t.columns = {c};
  t.rows = {{Cell::number(0.1 + 0.2)}};
  EXPECT_EQ(render_csv(table_from_json(to_json(t), "t.json")), "x\n0.30000000000000004\n");
}

TEST(Table, MalformedJsonNamesTheFileAndTheField) {
  const auto message = [](const std::string& text) {
    try {
      table_from_json(text, "D/table-3-1.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{").find("D/table-3-1.json"), std::string::npos);
  EXPECT_NE(message("{\"columns\": []}").find("'caption'"), std::string::npos);
  const std::string short_row = message(
      "{\"caption\": {\"text\": \"\"}, \"columns\": [{\"name\": {\"text\": \"a\"}}], "
      "\"rows\": [[]]}");
  EXPECT_NE(short_row.find("row 0"), std::string::npos) << short_row;
  const std::string bad_break =
      message("{\"caption\": {\"text\": \"\"}, \"columns\": [], \"rows\": [], \"breaks\": [3]}");
  EXPECT_NE(bad_break.find("break"), std::string::npos) << bad_break;
}
