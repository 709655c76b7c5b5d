#include "ceiling_lamp_nav/ros/sim_ros.h"

#include <nodelet/nodelet.h>

#include <memory>

namespace ceiling_lamp_nav
{

//! @brief The simulator (camera, base, ground truth) in a nodelet manager; see SimRos.
class SimNodelet : public nodelet::Nodelet
{
  void onInit() override { sim_ = std::make_unique<SimRos>(getNodeHandle(), getPrivateNodeHandle()); }
  std::unique_ptr<SimRos> sim_;
};

}  // namespace ceiling_lamp_nav

#include <pluginlib/class_list_macros.hpp>
PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::SimNodelet, nodelet::Nodelet)
