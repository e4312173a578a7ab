// Thesis columns only where a scenario has the thesis's geometry and protocol (issue 12):
// thesis_differences() on the built-ins (none), on edited copies (each edit named), and the
// tables and captions a campaign writes for such a copy.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../support/scratch_dir.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/campaign_outputs.hpp"
#include "swarmform/experiments/scenario.hpp"

using namespace swarmform::experiments;
namespace fs = std::filesystem;

namespace {
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}
std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(ThesisColumns, BuiltinTableScenariosAreTheThesis) {
  for (const char* name :
       {"level-1", "level-2", "level-3", "level-4", "level-5", "random-nc10", "random-nc4"})
    EXPECT_TRUE(thesis_differences(load_builtin(name)).empty()) << name;
}

TEST(ThesisColumns, EditedCopiesNameWhatDiffers) {
  const Scenario level = load_builtin("level-1");
  Scenario edited =
      parse_scenario(replaced(replaced(level.text, "spacing_m = 1.4", "spacing_m = 2.0"),
                              "columns = 10", "columns = 5"),
                     "copy.toml");
  EXPECT_EQ(thesis_differences(edited),
            (std::vector<std::string>{"d = 2 m, not 1.4 m", "n_c = 5, not 10"}));
  const Scenario delay = parse_scenario(
      replaced(level.text, "[simulation]", "[local]\ndelay_full_s = 3.0\n[simulation]"),
      "copy.toml");
  EXPECT_EQ(thesis_differences(delay), (std::vector<std::string>{"d_F = 3 s, not 2.8 s"}));
  // Table 3.2 keeps n_c = 4 as the thesis's.
  EXPECT_TRUE(thesis_differences(load_builtin("random-nc4")).empty());
}

TEST(ThesisColumns, TablesOfAnEditedLevelShowDashesAndSayWhy) {
  const Scenario level = load_builtin("level-4");
  std::string text = replaced(replaced(level.text, "columns = 10", "columns = 5"),
                              "spacing_m = 1.4", "spacing_m = 2.0");
  text = replaced(text, "count = 30", "count = 2");
  const Scenario edited = parse_scenario(text, "copy.toml");
  const fs::path d = swarmform::testing::scratch_dir("thesis-columns");
  CampaignCommandOptions o;
  o.campaign.out = d;
  o.campaign.quiet = true;
  o.campaign.jobs = 2;
  o.figures = false;
  std::ostringstream printed;
  ASSERT_EQ(run_campaign_command(std::span(&edited, 1), o, printed), 0);
  const std::string md = read(d / "table-3-1.md");
  EXPECT_NE(md.find("n_c = 5, d = 2 m. †: 0 of 0 tested cells (Welch's two-sample t-test, 5 %). "
                    "Thesis columns '-' for level-4: not the thesis's geometry or protocol (d = 2 "
                    "m, not 1.4 m; n_c = 5, not 10)."),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("12.92"), std::string::npos) << "the thesis's optimal time must not appear";
  EXPECT_EQ(md.find("18.17"), std::string::npos) << "the thesis's average must not appear";
  const std::string csv = read(d / "table-3-1.csv");
  EXPECT_EQ(csv.find("12.92"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("18.17"), std::string::npos) << csv;
}
