// The live grid calibration (calibrate.launch): camera/image_raw to calibration/* for rviz and
// the calibrate/save service that writes the error map and the plumb_bob YAML.
#include "ceiling_lamp_nav/ros/calibration_ros.h"

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <memory>
#include <stdexcept>

namespace ceiling_lamp_nav
{

class CalibrationNodelet : public nodelet::Nodelet
{
private:
  void onInit() override
  {
    try
    {
      // Multithreaded handles: calibrate/save (which calibrates) must not hold up the images.
      calibration_ = std::make_unique<CalibrationRos>(getMTNodeHandle(), getMTPrivateNodeHandle(), getName());
    }
    catch (const std::exception& e)
    {
      // Throwing out of onInit would take the whole manager down; stay loaded but idle.
      NODELET_FATAL_STREAM("cannot start, calibrating nothing: " << e.what());
    }
  }

  std::unique_ptr<CalibrationRos> calibration_;
};

}  // namespace ceiling_lamp_nav

PLUGINLIB_EXPORT_CLASS(ceiling_lamp_nav::CalibrationNodelet, nodelet::Nodelet)
