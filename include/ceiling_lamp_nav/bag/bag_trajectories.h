#pragma once
//! @file bag_trajectories.h
//! @brief ROS messages and bags -> the scorer's plain input structs (ceiling_lamp_nav/eval/run_score.h).
//! Used by the `score_run` tool on bags and by the regression test node on messages it collects
//! live (the from*() conversions).

#include "ceiling_lamp_nav/eval/run_score.h"

#include <ceiling_lamp_nav/LampArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>

#include <string>

namespace ceiling_lamp_nav
{

//! @brief Yaw (rad) of a quaternion: the rotation about z of its heading (REP-103).
double yawOf(const geometry_msgs::Quaternion& q);

//! @brief Pose at the header stamp, no covariance.
StampedPose2d fromPoseStamped(const geometry_msgs::PoseStamped& msg);

//! @brief Pose at the header stamp with the (x, y, yaw) block of the 6x6 covariance (rows/columns
//! 0, 1, 5); has_covariance is false when that block is all zero (covariance not given).
StampedPose2d fromPoseWithCovarianceStamped(const geometry_msgs::PoseWithCovarianceStamped& msg);

//! @brief The lamps of one image: header stamp, id, u, v.
ImageLamps fromLampArray(const ceiling_lamp_nav::LampArray& msg);

//! @brief Topic names looked up in the bags (a leading '/' is ignored on both sides).
struct BagTopics
{
  std::string truth_pose = "ground_truth/pose";    //!< geometry_msgs/PoseStamped, truth bag
  std::string truth_lamps = "ground_truth/lamps";  //!< ceiling_lamp_nav/LampArray, truth bag, optional
  std::string estimate_pose = "localization/pose"; //!< geometry_msgs/PoseWithCovarianceStamped, estimate bag
  std::string lamps = "lamps";                     //!< ceiling_lamp_nav/LampArray, estimate bag, optional
  std::string status = "localization/status";      //!< ceiling_lamp_nav/LocalizationStatus, estimate bag, optional
};

//! @brief What was found while reading (for the report).
struct BagReadInfo
{
  bool has_truth_lamps = false;  //!< the truth lamp topic was in the truth bag
  bool has_lamps = false;        //!< the labelled lamp topic was in the estimate bag
  bool has_status = false;       //!< the localization status topic was in the estimate bag
};

//! @brief Reads truth (truth_pose, truth_lamps) from `truth_bag` and the estimate (estimate_pose,
//! lamps) from `estimate_bag` (the same file may be given twice) into `data`.
//! @throws std::runtime_error naming the bag and topic when a bag cannot be opened, a required
//! topic is missing (listing the topics the bag has) or a topic has another message type.
BagReadInfo readRunFromBags(const std::string& truth_bag, const std::string& estimate_bag, const BagTopics& topics,
                            RunData& data);

}  // namespace ceiling_lamp_nav
