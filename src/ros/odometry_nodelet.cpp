// The wheel-odometry nodelet: joint_states -> odom + tf odom -> base_link.
#include "ceiling_lamp_nav/ros/odometry_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace ceiling_lamp_nav
{

class OdometryNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    odometry_ = std::make_unique<OdometryRos>(getMTNodeHandle(), getMTPrivateNodeHandle(), getName());
  }

  std::unique_ptr<OdometryRos> odometry_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::OdometryNodelet, nodelet::Nodelet)
