// The navigation parameter table against what the package ships: config/navigation.yaml reads
// cleanly, names every parameter and sets the defaults it claims to; bad values are reported with
// the file, the key and the line.
#include "ceiling_lamp_nav/navigation/navigation_params.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

using namespace ceiling_lamp_nav;

namespace
{
const std::string kFile = std::string(CLN_SOURCE_DIR) + "/config/navigation.yaml";

std::string slurp(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

//! The keys the file names (set, or commented out as "# key: value") and the values it sets.
void keysOf(const std::string& path, std::set<std::string>& named, std::map<std::string, std::string>& set)
{
  std::istringstream in(slurp(path));
  const std::regex key(R"(^(#?)\s?([a-z_0-9]+):\s+(\S+))");
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, key))
    {
      named.insert(m[2]);
      if (m[1].length() == 0)
        set[m[2]] = m[3];
    }
}
}  // namespace

TEST(NavigationParams, ShippedConfigReadsCleanlyAndNamesEveryParameter)
{
  YamlProblems p(kFile);
  const NavigationParams c = loadNavigationParams(kFile, p);
  EXPECT_TRUE(p.ok()) << p.joinedErrors();
  EXPECT_TRUE(p.warnings().empty());
  EXPECT_TRUE(navigationParamTable().validate(c).empty());
  EXPECT_TRUE(navigationParamTable().validate(NavigationParams{}).empty()) << "the defaults must be valid";
  std::set<std::string> named;
  std::map<std::string, std::string> set;
  keysOf(kFile, named, set);
  for (const auto& row : navigationParamTable().rows())
    EXPECT_TRUE(named.count(row.spec.name)) << kFile << " does not document parameter " << row.spec.name;
  // Every value is set, but map_file (the launch file's arg).
  EXPECT_EQ(set.size() + 1, navigationParamTable().rows().size());
  EXPECT_EQ(set.count("map_file"), 0u);
}

// The file says its values are the defaults: each value it sets is what the nodelets get, and
// equals the default of the table.
TEST(NavigationParams, ShippedConfigSetsTheDefaults)
{
  YamlProblems p(kFile);
  const NavigationParams loaded = loadNavigationParams(kFile, p);
  ASSERT_TRUE(p.ok()) << p.joinedErrors();
  std::set<std::string> named;
  std::map<std::string, std::string> set;
  keysOf(kFile, named, set);
  const auto& table = navigationParamTable();
  for (const auto& [key, text] : set)
  {
    const auto* row = table.find(key);
    ASSERT_NE(row, nullptr) << key;
    NavigationParams one;
    YamlProblems q("text");
    table.applyText(key, text, one, q);
    EXPECT_TRUE(q.ok()) << q.joinedErrors();
    EXPECT_EQ(formatParamValue(row->get(loaded)), formatParamValue(row->get(one))) << key;
    EXPECT_EQ(formatParamValue(row->get(loaded)), formatParamValue(table.defaultValue(*row))) << key;
  }
  // A few by hand, through the struct the nodelets use.
  EXPECT_EQ(loaded.limits.max_v, 0.8);
  EXPECT_EQ(loaded.tracking.ky, 6.0);
  EXPECT_EQ(loaded.posture.rho_done, 0.002);
  EXPECT_EQ(loaded.supervisor.degraded_speed_factor, 0.5);
  EXPECT_EQ(loaded.hop.frames_per_lamp, 3);
  EXPECT_EQ(loaded.position_tolerance, 0.005);
  EXPECT_EQ(loaded.high_resolution, "high");
  EXPECT_EQ(loaded.base_frame, "base_link");
}

TEST(NavigationParams, RosOnlyRowsAreTheRatesMapAndFrames)
{
  std::set<std::string> ros_only;
  for (const auto& row : navigationParamTable().rows())
    if (row.spec.ros_only)
      ros_only.insert(row.spec.name);
  const std::set<std::string> expected = { "controller_rate", "navigator_rate", "feedback_rate",
                                           "map_file",        "map_frame",      "base_frame" };
  EXPECT_EQ(ros_only, expected);
}

TEST(NavigationParams, BadValuesAreNamedWithFileKeyAndLine)
{
  char tmpl[] = "/tmp/test_navigation_params_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string file = std::string(tmpl) + "/bad.yaml";
  std::ofstream(file) << "max_v: -1\nposture_h: zero\nmax_decell: 0.5\ncontroller_rate: 5\n"
                         "posture_rho_done: 0.01\nframes_per_lamp: 2.5\n";
  YamlProblems p(file);
  const NavigationParams c = loadNavigationParams(file, p);
  const std::vector<std::string> expected = {
    file + ": max_decell: unknown key (did you mean \"max_decel\"?) (line 3)",
    file + ": max_v: must be > 0, got -1 (line 1)",
    file + ": posture_h: expected a number, got \"zero\" (line 2)",
    file + ": controller_rate: must be >= 10, got 5 (line 4)",
    file + ": frames_per_lamp: expected an integer, got 2.5 (line 6)",
    file + ": posture_rho_done: must be below position_tolerance (0.005) (line 5)",
  };
  EXPECT_EQ(p.errors(), expected);
  EXPECT_EQ(c.limits.max_v, NavigationParams{}.limits.max_v) << "a bad value leaves the default";
  std::remove(file.c_str());
}

TEST(NavigationParams, CrossRules)
{
  NavigationParams c;
  c.hop.cruise_speed = 1.0;  // above max_v 0.8
  c.fine_approach_distance = 2.0;  // above approach_distance 1
  std::vector<std::string> got;
  for (const ParamProblem& e : navigationParamTable().validate(c))
    got.push_back(e.text());
  const std::vector<std::string> expected = { "fine_approach_distance: must not be above approach_distance (1)",
                                              "cruise_speed: must not be above max_v (0.8)" };
  EXPECT_EQ(got, expected);
}
