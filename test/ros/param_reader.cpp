// readParams() on a real parameter server: the localization and vision tables as the nodelets
// read them.
#include "ceiling_lamp_nav/localization/localization_params.h"
#include "ceiling_lamp_nav/ros/param_reader.h"
#include "ceiling_lamp_nav/vision/vision_params.h"

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <algorithm>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
XmlRpc::XmlRpcValue list(const std::vector<double>& v)
{
  XmlRpc::XmlRpcValue x;
  x.setSize(static_cast<int>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    x[static_cast<int>(i)] = v[i];
  return x;
}

bool contains(const std::vector<std::string>& lines, const std::string& text)
{
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l == text; });
}
}  // namespace

TEST(ParamReader, ValuesOfEveryTypeAndIntegersForDoubles)
{
  ros::NodeHandle pnh("~good");
  pnh.setParam("mode", "reset");
  pnh.setParam("gate_probability", 0.95);
  pnh.setParam("candidate_radius", 2);  // an integer for a double
  pnh.setParam("iterations", 2);
  pnh.setParam("publish_tf", false);
  pnh.setParam("start_pose", list({ 1.0, 2.0, 0.5 }));
  pnh.setParam("map_frame", "world");
  LocalizationNodeParams p;
  const std::vector<std::string> errors = readParams(pnh, localizationParamTable(), p);
  EXPECT_TRUE(errors.empty()) << errors.front();
  EXPECT_EQ(p.filter.mode, CorrectionMode::Reset);
  EXPECT_EQ(p.filter.association.gate_probability, 0.95);
  EXPECT_EQ(p.filter.association.candidate_radius, 2.0);
  EXPECT_EQ(p.filter.iterations, 2);
  EXPECT_FALSE(p.publish_tf);
  EXPECT_EQ(p.start_pose, (std::vector<double>{ 1.0, 2.0, 0.5 }));
  EXPECT_EQ(p.map_frame, "world");
  EXPECT_EQ(p.odom_frame, "odom") << "a parameter not set keeps its default";
}

TEST(ParamReader, EveryBadValueIsNamedAndLeftAtItsDefault)
{
  ros::NodeHandle pnh("~bad");
  pnh.setParam("mode", "kalman");
  pnh.setParam("gate_probability", 1.5);
  pnh.setParam("iterations", 2.5);
  pnh.setParam("history", "long");
  pnh.setParam("start_pose", list({ 1.0, 2.0 }));
  pnh.setParam("lost_gate_failures", 0);
  LocalizationNodeParams p;
  const std::vector<std::string> e = readParams(pnh, localizationParamTable(), p);
  const std::string ns = pnh.getNamespace();
  EXPECT_TRUE(contains(e, ns + ": parameter mode: must be one of filter, reset, got \"kalman\""));
  EXPECT_TRUE(contains(e, ns + ": parameter gate_probability: must be in (0.5, 1), got 1.5"));
  EXPECT_TRUE(contains(e, ns + ": parameter iterations: expected an integer, got 2.5"));
  EXPECT_TRUE(contains(e, ns + ": parameter history: expected a number, got a string \"long\""));
  EXPECT_TRUE(contains(e, ns + ": parameter start_pose: must be 3 finite numbers, got [1, 2]"));
  EXPECT_TRUE(contains(e, ns + ": parameter lost_gate_failures: must be >= 1, got 0"));
  EXPECT_EQ(e.size(), 6u);
  for (const std::string& line : e)
    std::printf("[param_reader] %s\n", line.c_str());
  EXPECT_EQ(p.filter.mode, CorrectionMode::Filter);
  EXPECT_EQ(p.filter.association.gate_probability, 0.99);
}

TEST(ParamReader, VisionRowsOutsideDynamicReconfigureClampWithAWarning)
{
  ros::NodeHandle pnh("~vision");
  pnh.setParam("queue_size", 0);
  pnh.setParam("threshold", 999);  // live: read by dynamic_reconfigure, not by readParams
  VisionNodeParams p;
  std::vector<std::string> warnings;
  const std::vector<std::string> e = readParams(pnh, visionParamTable(), p, &warnings,
                                                [](const ParamSpec& s) { return !s.dynamic; });
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(p.queue_size, 1);
  EXPECT_EQ(p.detector.threshold, 160);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0], pnh.getNamespace() + ": parameter queue_size: 0 is outside >= 1, clamped to 1");
}

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "param_reader_test");
  ros::NodeHandle nh;
  return RUN_ALL_TESTS();
}
