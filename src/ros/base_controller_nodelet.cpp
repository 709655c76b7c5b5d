// The base controller nodelet: the navigator's reference to cmd_vel.
#include "ceiling_lamp_nav/ros/base_controller_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace ceiling_lamp_nav
{

class BaseControllerNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    controller_ = std::make_unique<BaseControllerRos>(getMTNodeHandle(), getMTPrivateNodeHandle(), getName());
  }

  std::unique_ptr<BaseControllerRos> controller_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::BaseControllerNodelet, nodelet::Nodelet)
