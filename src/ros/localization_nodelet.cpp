#include "ceiling_lamp_nav/ros/localization_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace ceiling_lamp_nav
{

//! @brief Lamp-based localization in the vision nodelet's manager (see localization_ros.h).
class LocalizationNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    ros_ = std::make_unique<LocalizationRos>(getNodeHandle(), getPrivateNodeHandle(), getName());
    for (const auto& e : ros_->startupErrors())
      NODELET_FATAL_STREAM(e);
    if (!ros_->startupErrors().empty())
      NODELET_FATAL("localization refuses to start (invalid map, start node or parameters, listed above)");
  }

  std::unique_ptr<LocalizationRos> ros_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::LocalizationNodelet, nodelet::Nodelet)
