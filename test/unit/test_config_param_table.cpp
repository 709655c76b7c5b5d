// The parameter table: one description serves YAML reading, validation messages and the docs.
#include "ceiling_lamp_nav/config/param_table.h"

#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;

namespace
{
struct Toy
{
  double gain = 0.5;
  int count = 3;
  bool enabled = true;
  std::string mode = "fast";
  double clamped = 10.0;
  std::vector<double> pose;
  double lo = 1.0, hi = 2.0;
};

ParamTable<Toy> toyTable()
{
  ParamTable<Toy> t;
  ParamSpec gain = paramSpec("gain", "1", "how much", ParamRange::open(0.0, 1.0));
  ParamSpec count = paramSpec("count", "count", "how many", ParamRange::closed(1, 10));
  ParamSpec enabled = paramSpec("enabled", "bool", "on or off");
  ParamSpec mode = paramSpec("mode", "", "speed");
  mode.choices = { "fast", "slow" };
  ParamSpec clamped = paramSpec("clamped", "px", "clamped into range", ParamRange::closed(0.0, 20.0));
  clamped.clamp = true;
  ParamSpec pose = paramSpec("pose", "m, m, rad", "a pose");
  pose.optional = true;
  pose.list_size = 3;
  ParamSpec lo = paramSpec("lo", "m", "lower");
  ParamSpec hi = paramSpec("hi", "m", "upper");
  t.section("Main")
      .add(gain, [](Toy& c) -> double& { return c.gain; })
      .add(count, [](Toy& c) -> int& { return c.count; })
      .add(enabled, [](Toy& c) -> bool& { return c.enabled; })
      .add(mode, [](Toy& c) -> std::string& { return c.mode; });
  t.section("Other")
      .add(clamped, [](Toy& c) -> double& { return c.clamped; })
      .add(pose, [](Toy& c) -> std::vector<double>& { return c.pose; })
      .add(lo, [](Toy& c) -> double& { return c.lo; })
      .add(hi, [](Toy& c) -> double& { return c.hi; })
      .check([](const Toy& c, std::vector<ParamProblem>& out) {
        if (c.hi < c.lo)
          out.push_back({ "hi", "must not be below lo" });
      });
  return t;
}

Toy apply(const std::string& yaml, YamlProblems& p)
{
  Toy c;
  toyTable().applyYaml(YamlMap(YAML::Load(yaml), "", p), c);
  return c;
}
}  // namespace

TEST(ParamTable, DefaultsComeFromTheConfigStruct)
{
  const ParamTable<Toy> t = toyTable();
  ASSERT_NE(t.find("count"), nullptr);
  EXPECT_EQ(formatParamValue(t.defaultValue(*t.find("count"))), "3");
  EXPECT_EQ(formatParamValue(t.defaultValue(*t.find("mode"))), "\"fast\"");
  EXPECT_TRUE(t.validate(Toy{}).empty());
}

TEST(ParamTable, YamlSetsEveryTypeAndAcceptsIntegersForDoubles)
{
  YamlProblems p("p.yaml");
  const Toy c = apply("gain: 0.25\ncount: 7\nenabled: false\nmode: slow\nclamped: 12\npose: [1, 2, 0.5]\nlo: 1\n", p);
  EXPECT_TRUE(p.ok()) << p.joinedErrors();
  EXPECT_EQ(c.gain, 0.25);
  EXPECT_EQ(c.count, 7);
  EXPECT_FALSE(c.enabled);
  EXPECT_EQ(c.mode, "slow");
  EXPECT_EQ(c.clamped, 12.0);
  EXPECT_EQ(c.pose, (std::vector<double>{ 1, 2, 0.5 }));
}

TEST(ParamTable, EveryBadValueIsReportedWithItsLineAndLeftAtItsDefault)
{
  YamlProblems p("p.yaml");
  const Toy c = apply("gain: 1.5\ncount: 2.5\nenabled: maybe\nmode: medium\npose: [1, 2]\ngian: 0.1\nhi: 0.5\n", p);
  const std::vector<std::string> expected = {
    "p.yaml: gian: unknown key (did you mean \"gain\"?) (line 6)",
    "p.yaml: gain: must be in (0, 1), got 1.5 (line 1)",
    "p.yaml: count: expected an integer, got 2.5 (line 2)",
    "p.yaml: enabled: expected true or false, got \"maybe\" (line 3)",
    "p.yaml: mode: must be one of fast, slow, got \"medium\" (line 4)",
    "p.yaml: pose: must be 3 finite numbers, got [1, 2] (line 5)",
    "p.yaml: hi: must not be below lo (line 7)",
  };
  EXPECT_EQ(p.errors(), expected);
  EXPECT_EQ(c.gain, 0.5);
  EXPECT_EQ(c.count, 3);
  EXPECT_EQ(c.mode, "fast");
}

TEST(ParamTable, ClampedRowsWarnInsteadOfFailing)
{
  YamlProblems p("p.yaml");
  const Toy c = apply("clamped: 25\n", p);
  EXPECT_TRUE(p.ok());
  EXPECT_EQ(c.clamped, 20.0);
  ASSERT_EQ(p.warnings().size(), 1u);
  EXPECT_EQ(p.warnings()[0], "p.yaml: clamped: 25 is outside in [0, 20], clamped to 20 (line 1)");
}

TEST(ParamTable, TextValuesFromACommandLine)
{
  Toy c;
  YamlProblems p("--set");
  toyTable().applyText("count", "9", c, p);
  EXPECT_EQ(c.count, 9);
  toyTable().applyText("count", "99", c, p);
  toyTable().applyText("nope", "1", c, p);
  ASSERT_EQ(p.errors().size(), 2u);
  EXPECT_EQ(p.errors()[0].rfind("--set: count: must be in [1, 10], got 99", 0), 0u) << p.errors()[0];
  EXPECT_EQ(p.errors()[1].rfind("--set: nope: unknown key", 0), 0u) << p.errors()[1];
  EXPECT_EQ(c.count, 9);
}

TEST(ParamTable, ValidateNamesEveryProblemOfAConfig)
{
  Toy c;
  c.gain = std::nan("");
  c.count = 0;
  c.hi = 0.0;
  std::vector<std::string> texts;
  for (const ParamProblem& e : toyTable().validate(c))
    texts.push_back(e.text());
  const std::vector<std::string> expected = { "gain: must be a finite number, got nan", "count: must be in [1, 10], got 0",
                                              "hi: must not be below lo" };
  EXPECT_EQ(texts, expected);
}

TEST(ParamTable, MarkdownHasASectionPerHeadingAndARowPerParameter)
{
  Toy shipped;
  shipped.count = 5;
  const std::string md = toyTable().markdown(&shipped, "shipped");
  EXPECT_NE(md.find("### Main"), std::string::npos);
  EXPECT_NE(md.find("### Other"), std::string::npos);
  EXPECT_NE(md.find("| `count` | int | 3 | count | in [1, 10] | how many | 5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `pose` | double list | (not set) | m, m, rad | 3 finite numbers | a pose |  |"), std::string::npos) << md;
  EXPECT_NE(md.find("| `mode` | string | \"fast\" |  | fast, slow | speed | \"fast\" |"), std::string::npos) << md;
}

TEST(ParamRange, TextAndContains)
{
  EXPECT_EQ(ParamRange::atLeast(0).text(), ">= 0");
  EXPECT_EQ(ParamRange::above(0).text(), "> 0");
  EXPECT_EQ(ParamRange::halfOpen(0, 0.5).text(), "in [0, 0.5)");
  EXPECT_EQ(ParamRange::any().text(), "any");
  EXPECT_TRUE(ParamRange::open(0.5, 1).contains(0.99));
  EXPECT_FALSE(ParamRange::open(0.5, 1).contains(1.0));
}
