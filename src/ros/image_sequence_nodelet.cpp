// A camera made of image files or synthetic ceiling frames (demo, zero-copy rostest).
#include "ceiling_lamp_nav/ros/image_sequence_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <stdexcept>

namespace ceiling_lamp_nav
{

class ImageSequenceNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    try
    {
      sequence_ = std::make_unique<ImageSequenceRos>(getNodeHandle(), getPrivateNodeHandle(), getName());
    }
    catch (const std::exception& e)
    {
      // Throwing out of onInit would take the whole manager down; stay loaded but idle.
      NODELET_FATAL_STREAM("cannot start, publishing nothing: " << e.what());
    }
  }

  std::unique_ptr<ImageSequenceRos> sequence_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::ImageSequenceNodelet, nodelet::Nodelet)
