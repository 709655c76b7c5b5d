#pragma once
//! @file joint_state_check.h
//! @brief Checks a sensor_msgs/JointState's layout (ROS-free: names and array sizes) before the
//! wheel odometry reads it: both wheel joints present once each, `position` one entry per name,
//! `velocity` and `effort` empty or one per name. Other joints (a caster, an arm) are normal in
//! a merged joint_states and are ignored.

#include <cstddef>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief What checkJointState() found.
struct JointStateCheck
{
  enum class Problem
  {
    None,           //!< usable: left/right hold the indices of the wheel joints
    MissingJoints,  //!< a wheel joint is not named
    Malformed       //!< a wheel joint named twice, or arrays whose sizes disagree with the names
  };
  Problem problem = Problem::None;
  std::string reason;  //!< what was expected and what came (empty when usable)
  std::size_t left = 0, right = 0;
};

//! @brief Checks the layout for the wheel joints `left_joint` and `right_joint`.
JointStateCheck checkJointState(const std::vector<std::string>& names, std::size_t positions, std::size_t velocities,
                                std::size_t efforts, const std::string& left_joint, const std::string& right_joint);

}  // namespace ceiling_lamp_nav
