#include "ceiling_lamp_nav/control/joint_state_check.h"

#include <algorithm>

namespace ceiling_lamp_nav
{

namespace
{
std::string joinNames(const std::vector<std::string>& names)
{
  std::string s = "[";
  for (std::size_t i = 0; i < names.size(); ++i)
    s += (i ? ", '" : "'") + names[i] + "'";
  return s + "]";
}

JointStateCheck fail(JointStateCheck::Problem p, const std::string& why)
{
  JointStateCheck c;
  c.problem = p;
  c.reason = why;
  return c;
}
}  // namespace

JointStateCheck checkJointState(const std::vector<std::string>& names, std::size_t positions, std::size_t velocities,
                                std::size_t efforts, const std::string& left_joint, const std::string& right_joint)
{
  const auto l = std::find(names.begin(), names.end(), left_joint);
  const auto r = std::find(names.begin(), names.end(), right_joint);
  if (l == names.end() || r == names.end())
    return fail(JointStateCheck::Problem::MissingJoints,
                "expected joints '" + left_joint + "' and '" + right_joint + "', got " + joinNames(names));
  for (const std::string* j : { &left_joint, &right_joint })
    if (std::count(names.begin(), names.end(), *j) > 1)
      return fail(JointStateCheck::Problem::Malformed, "joint '" + *j + "' named more than once in " + joinNames(names));
  const std::string n = std::to_string(names.size());
  if (positions != names.size())
    return fail(JointStateCheck::Problem::Malformed,
                "position has " + std::to_string(positions) + " entries for " + n + " names " + joinNames(names));
  if (velocities != 0 && velocities != names.size())
    return fail(JointStateCheck::Problem::Malformed,
                "velocity has " + std::to_string(velocities) + " entries for " + n + " names (expected 0 or " + n + ")");
  if (efforts != 0 && efforts != names.size())
    return fail(JointStateCheck::Problem::Malformed,
                "effort has " + std::to_string(efforts) + " entries for " + n + " names (expected 0 or " + n + ")");
  JointStateCheck c;
  c.left = static_cast<std::size_t>(l - names.begin());
  c.right = static_cast<std::size_t>(r - names.begin());
  return c;
}

}  // namespace ceiling_lamp_nav
