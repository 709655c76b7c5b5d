// The vision nodelet: undistortion, lamp detection and tracking in the camera's manager.
#include "ceiling_lamp_nav/ros/vision_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace ceiling_lamp_nav
{

class VisionNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    // The multithreaded handles let the image callback run beside the diagnostics timer.
    vision_ = std::make_unique<VisionRos>(getMTNodeHandle(), getMTPrivateNodeHandle(), getName());
    for (const auto& e : vision_->startupErrors())
      NODELET_FATAL_STREAM(e);
    if (!vision_->startupErrors().empty())
      NODELET_FATAL("vision refuses to start (error map that cannot be used, listed above)");
  }

  std::unique_ptr<VisionRos> vision_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::VisionNodelet, nodelet::Nodelet)
