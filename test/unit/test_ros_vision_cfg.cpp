// cfg/Vision.cfg (dynamic_reconfigure) describes the live detector tunables a second time, in
// Python; this keeps its defaults and ranges equal to the vision parameter table's.
#include "ceiling_lamp_nav/VisionConfig.h"
#include "ceiling_lamp_nav/vision/vision_params.h"

#include <gtest/gtest.h>

#include <map>

using namespace ceiling_lamp_nav;

namespace
{
//! The .cfg value of each live row, read from a generated VisionConfig.
std::map<std::string, double> values(const VisionConfig& c)
{
  return { { "threshold", c.threshold },
           { "adaptive_threshold", c.adaptive_threshold ? 1.0 : 0.0 },
           { "adaptive_offset", c.adaptive_offset },
           { "adaptive_min", c.adaptive_min },
           { "adaptive_max", c.adaptive_max },
           { "reference_width", c.reference_width },
           { "min_area", c.min_area },
           { "max_area", c.max_area },
           { "recovery_min_area", c.recovery_min_area },
           { "morphology_radius", c.morphology_radius },
           { "border_margin", c.border_margin },
           { "area_from_geometry", c.area_from_geometry ? 1.0 : 0.0 },
           { "min_area_factor", c.min_area_factor },
           { "max_area_factor", c.max_area_factor },
           { "recovery_area_fraction", c.recovery_area_fraction },
           { "aspect_tolerance", c.aspect_tolerance },
           { "min_fill", c.min_fill },
           { "edge_slack", c.edge_slack },
           { "pair_tubes", c.pair_tubes ? 1.0 : 0.0 } };
}

double number(const ParamValue& v)
{
  if (std::holds_alternative<double>(v))
    return std::get<double>(v);
  if (std::holds_alternative<long long>(v))
    return static_cast<double>(std::get<long long>(v));
  return std::get<bool>(v) ? 1.0 : 0.0;
}
}  // namespace

TEST(VisionCfg, LiveRowsMatchTheDynamicReconfigureDescription)
{
  const auto def = values(VisionConfig::__getDefault__());
  const auto lo = values(VisionConfig::__getMin__());
  const auto hi = values(VisionConfig::__getMax__());
  std::size_t live = 0;
  for (const auto& row : visionParamTable().rows())
  {
    if (!row.spec.dynamic)
      continue;
    ++live;
    ASSERT_TRUE(def.count(row.spec.name)) << row.spec.name << " is live in the table but not in cfg/Vision.cfg";
    EXPECT_EQ(number(visionParamTable().defaultValue(row)), def.at(row.spec.name)) << row.spec.name << " default";
    if (row.spec.type == ParamType::Bool)
      continue;
    EXPECT_EQ(row.spec.range.min, lo.at(row.spec.name)) << row.spec.name << " minimum";
    EXPECT_EQ(row.spec.range.max, hi.at(row.spec.name)) << row.spec.name << " maximum";
    EXPECT_FALSE(row.spec.range.min_open || row.spec.range.max_open) << row.spec.name;
  }
  EXPECT_EQ(live, def.size()) << "every parameter of cfg/Vision.cfg is a live row of the table";
}
