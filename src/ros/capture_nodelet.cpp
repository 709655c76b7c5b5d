// The webcam capture nodelet: V4L2 device -> camera/image_raw + camera/camera_info,
// camera/set_resolution, /diagnostics. All the work is in CaptureRos (messages, service,
// diagnostics) and its CaptureSession (the device policy, on the capture thread).
#include "ceiling_lamp_nav/ros/capture_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>

namespace ceiling_lamp_nav
{

class CaptureNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    // Returns at once: the device is opened and read by CaptureRos's own thread.
    capture_ = std::make_unique<CaptureRos>(getMTNodeHandle(), getMTPrivateNodeHandle(), getName());
  }

  std::unique_ptr<CaptureRos> capture_;  // its destructor stops and joins the capture thread
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::CaptureNodelet, nodelet::Nodelet)
