#pragma once
//! @file sim_conversions.h
//! @brief ROS messages of the simulator's data: images, camera_info, ground-truth lamps,
//! encoders, odometry, poses and transforms. Shared by the SimNodelet and the scenario recorder.

#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/control/wheel_odometry.h"
#include "ceiling_lamp_nav/sim/simulator.h"

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include <Eigen/Geometry>

#include <string>

namespace ceiling_lamp_nav
{

//! @brief Frame and joint names used in the simulator's messages (all are ROS parameters).
struct SimNames
{
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string camera_frame = "camera_optical_frame";
  std::string ground_truth_frame = "ground_truth";
  std::string left_joint = "left_wheel_joint";
  std::string right_joint = "right_wheel_joint";
};

//! @brief A new image message (ImagePtr) of the current camera mode, buffer sized, header and
//! encoding set; the caller renders into `data` and publishes the pointer.
sensor_msgs::ImagePtr newImageMsg(const CameraSim& camera, const std::string& frame_id);
//! @brief Camera info of a frame's mode with the frame's header.
sensor_msgs::CameraInfoPtr cameraInfoMsg(const CameraModel& model, const std_msgs::Header& header);
//! @brief Ground-truth lamps of a frame (id, u, v, theta, length/width in px, partial = not fully
//! visible, reliability = 1); the header is the image's.
void frameTruthToMsg(const FrameInfo& frame, const std_msgs::Header& header, LampArray& msg);
void encoderToMsg(const EncoderSample& s, const ros::Time& stamp, const SimNames& names, sensor_msgs::JointState& msg);
void poseToMsg(const Pose2d& p, geometry_msgs::Pose& msg);
geometry_msgs::TransformStamped isometryToTransform(const Eigen::Isometry3d& T, const ros::Time& stamp,
                                                    const std::string& parent, const std::string& child);
//! @brief nav_msgs/Odometry from the wheel odometry (6x6 covariances: x, y, yaw from the core,
//! z/roll/pitch fixed for a planar base).
void odometryToMsg(const WheelOdometry& odom, const ros::Time& stamp, const SimNames& names, nav_msgs::Odometry& msg);

}  // namespace ceiling_lamp_nav
