// The parameter tables of the localization and vision nodelets against what the package ships:
// config/*.yaml read cleanly and name every parameter, validation names bad values, and
// doc/parameters.md is the tables' own output.
#include "ceiling_lamp_nav/eval/parameter_docs.h"
#include "ceiling_lamp_nav/localization/localization_params.h"
#include "ceiling_lamp_nav/vision/vision_params.h"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

using namespace ceiling_lamp_nav;

namespace
{
const std::string kSource = CLN_SOURCE_DIR;

std::string slurp(const std::string& path)
{
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

//! Keys a config file names, set or commented out ("# key: value").
std::set<std::string> keysNamedIn(const std::string& path)
{
  std::set<std::string> keys;
  std::istringstream in(slurp(path));
  const std::regex key(R"(^#?\s?([a-z_0-9]+):\s)");
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, m, key))
      keys.insert(m[1]);
  return keys;
}

template <class Config>
void expectEveryRowNamed(const ParamTable<Config>& table, const std::string& file)
{
  const std::set<std::string> named = keysNamedIn(file);
  for (const auto& row : table.rows())
    EXPECT_TRUE(named.count(row.spec.name)) << file << " does not document parameter " << row.spec.name;
}
}  // namespace

TEST(LocalizationParams, ShippedConfigReadsCleanlyAndNamesEveryParameter)
{
  const std::string file = kSource + "/config/localization.yaml";
  YamlProblems p(file);
  const LocalizationNodeParams c = loadLocalizationParams(file, p);
  EXPECT_TRUE(p.ok()) << p.joinedErrors();
  EXPECT_TRUE(p.warnings().empty());
  EXPECT_TRUE(localizationParamTable().validate(c).empty());
  EXPECT_EQ(c.filter.odom_sigma_along_per_sqrt_m, 0.0007);  // a value the file sets, not the default
  EXPECT_NE(c.filter.odom_sigma_along_per_sqrt_m, LocalizationNodeParams{}.filter.odom_sigma_along_per_sqrt_m);
  expectEveryRowNamed(localizationParamTable(), file);
}

TEST(VisionParams, ShippedConfigReadsCleanlyAndNamesEveryParameter)
{
  const std::string file = kSource + "/config/vision.yaml";
  YamlProblems p(file);
  const VisionNodeParams c = loadVisionParams(file, p);
  EXPECT_TRUE(p.ok()) << p.joinedErrors();
  EXPECT_TRUE(p.warnings().empty());
  EXPECT_EQ(c.detector.min_area, 3500.0);
  expectEveryRowNamed(visionParamTable(), file);
}

TEST(LocalizationParams, BadValuesAreNamedWithFileKeyAndLine)
{
  char tmpl[] = "/tmp/test_localization_params_XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string file = std::string(tmpl) + "/bad.yaml";
  std::ofstream(file) << "gate_probability: 1.5\nmode: kalman\niterations: three\nodom_wiat: 0.2\n"
                         "reacquire_gate_probability: 0.9\ngate_probability: 0.95\n";
  YamlProblems p(file);
  loadLocalizationParams(file, p);
  const std::vector<std::string> expected = {
    file + ": odom_wiat: unknown key (did you mean \"odom_wait\"?) (line 4)",
    file + ": gate_probability: duplicate key (only the first is used) (line 6)",
    file + ": gate_probability: must be in (0.5, 1), got 1.5 (line 1)",
    file + ": mode: must be one of filter, reset, got \"kalman\" (line 2)",
    file + ": iterations: expected an integer, got \"three\" (line 3)",
    file + ": reacquire_gate_probability: must not be below gate_probability (0.99) (line 5)",
  };
  EXPECT_EQ(p.errors(), expected);
  std::remove(file.c_str());
}

TEST(LocalizationParams, ValidateNamesTheParametersOfTheConfigFile)
{
  LocalizerParams p;
  p.association.gate_probability = 0.3;
  p.health.lost_distance = -1.0;
  p.noise.min_reliability = 0.0;
  p.health.lost_gate_failures = 0;
  p.budget.min_scale = 500.0;
  const std::vector<std::string> e = LampLocalizer::validate(p);
  const std::vector<std::string> expected = {
    "reliability_floor: must be > 0, got 0", "gate_probability: must be in (0.5, 1), got 0.3",
    "lost_distance: must be > 0, got -1", "lost_gate_failures: must be >= 1, got 0",
    "lost_distance: must not be below degraded_distance (3)",
    "budget_min_scale: must not be above budget_max_scale (400)",
    "lost_gate_failures: must be >= degraded_gate_failures (3)",
  };
  EXPECT_EQ(e, expected);
  EXPECT_TRUE(LampLocalizer::validate(LocalizerParams{}).empty());
}

TEST(ParameterDocs, DocParametersMdIsTheTablesOwnOutput)
{
  const std::string generated = parameterDocumentation(kSource);
  const std::string committed = slurp(kSource + "/doc/parameters.md");
  EXPECT_EQ(committed, generated) << "doc/parameters.md is out of date: run "
                                     "`build/devel/lib/ceiling_lamp_nav/print_params --package-dir . > doc/parameters.md`";
  EXPECT_NE(generated.find("| `odom_wait` | double | 0.3 | s |"), std::string::npos);
  EXPECT_NE(generated.find("| `threshold` | int | 160 | grey level | in [1, 255] |"), std::string::npos);
}
