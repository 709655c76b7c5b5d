// The navigator nodelet: goals on the graph to the base controller's reference.
#include "ceiling_lamp_nav/ros/navigator_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace ceiling_lamp_nav
{

class NavigatorNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    navigator_ = std::make_unique<NavigatorRos>(getMTNodeHandle(), getMTPrivateNodeHandle(), getName());
  }

  std::unique_ptr<NavigatorRos> navigator_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::NavigatorNodelet, nodelet::Nodelet)
