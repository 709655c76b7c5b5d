// control/joint_state_check.h: the layout of a joint_states message before the wheel odometry
// reads it (missing, duplicated or extra names; arrays whose sizes disagree with the names).
#include "ceiling_lamp_nav/control/joint_state_check.h"

#include <gtest/gtest.h>

using namespace ceiling_lamp_nav;
using Problem = JointStateCheck::Problem;

TEST(JointStateCheck, WheelJointsFoundAmongOthers)
{
  const std::vector<std::string> names{ "caster", "right_wheel_joint", "left_wheel_joint" };
  const JointStateCheck c = checkJointState(names, 3, 0, 3, "left_wheel_joint", "right_wheel_joint");
  EXPECT_EQ(c.problem, Problem::None) << c.reason;
  EXPECT_EQ(c.left, 2u);
  EXPECT_EQ(c.right, 1u);
}

TEST(JointStateCheck, MissingJointIsNamedWithWhatCame)
{
  const JointStateCheck c = checkJointState({ "wheel_l", "wheel_r" }, 2, 0, 0, "left_wheel_joint", "right_wheel_joint");
  EXPECT_EQ(c.problem, Problem::MissingJoints);
  EXPECT_NE(c.reason.find("'left_wheel_joint'"), std::string::npos) << c.reason;
  EXPECT_NE(c.reason.find("'wheel_l'"), std::string::npos) << c.reason;
  EXPECT_EQ(checkJointState({}, 0, 0, 0, "l", "r").problem, Problem::MissingJoints);
}

TEST(JointStateCheck, DuplicateWheelJointIsMalformed)
{
  const JointStateCheck c = checkJointState({ "l", "r", "l" }, 3, 0, 0, "l", "r");
  EXPECT_EQ(c.problem, Problem::Malformed);
  EXPECT_NE(c.reason.find("'l' named more than once"), std::string::npos) << c.reason;
}

TEST(JointStateCheck, ArraySizesMustMatchTheNames)
{
  const std::vector<std::string> names{ "l", "r", "caster" };
  EXPECT_EQ(checkJointState(names, 3, 3, 3, "l", "r").problem, Problem::None);
  JointStateCheck c = checkJointState(names, 2, 0, 0, "l", "r");  // short, even if the wheels are covered
  EXPECT_EQ(c.problem, Problem::Malformed);
  EXPECT_NE(c.reason.find("position has 2 entries for 3 names"), std::string::npos) << c.reason;
  c = checkJointState(names, 4, 0, 0, "l", "r");
  EXPECT_EQ(c.problem, Problem::Malformed);
  c = checkJointState(names, 3, 1, 0, "l", "r");
  EXPECT_EQ(c.problem, Problem::Malformed);
  EXPECT_NE(c.reason.find("velocity has 1 entries"), std::string::npos) << c.reason;
  c = checkJointState(names, 3, 0, 2, "l", "r");
  EXPECT_EQ(c.problem, Problem::Malformed);
  EXPECT_NE(c.reason.find("effort has 2 entries"), std::string::npos) << c.reason;
}
