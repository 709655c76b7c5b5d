#pragma once
//! @file image_sequence_ros.h
//! @brief A camera made of image files (or synthetic ceiling frames): publishes
//! `camera/image_raw` + `camera/camera_info` at a fixed rate, each image a fresh ImagePtr that is
//! never touched after publishing (zero copy to nodelets in the same manager). Used by the vision
//! demo and the zero-copy rostest. Parameters: config/image_sequence.yaml.

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/vision/camera_model.h"

#include <image_transport/image_transport.h>
#include <opencv2/core.hpp>
#include <ros/ros.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Synthetic ceiling: bright rotated rectangles on a vignetted, noisy grey ceiling,
//! scrolling by `speed_px` per frame (distortion-free camera).
struct SyntheticCeiling
{
  int width = 352, height = 288;  //!< (px)
  double lamp_length_px = 153.6, lamp_width_px = 38.4;  //!< (px): 1.2 x 0.3 m at 2.2 m, f = 281.6 px
  double spacing_px = 210.0;      //!< distance between lamp centres along v (px)
  double speed_px = 9.0;          //!< scroll per frame (px)
  double angle = 0.12;            //!< long axis from +u toward +v (rad)
  double noise_sigma = 2.0;       //!< (grey levels)
  //! @brief Draws frame `index` (grey, width x height) into `out`.
  void render(int index, std::mt19937& rng, cv::Mat& out) const;
};

//! @brief Params and timer of ImageSequenceNodelet.
class ImageSequenceRos
{
public:
  //! @brief Reads parameters and starts the publishing timer. Never blocks; throws
  //! std::runtime_error with the reason when the parameters are unusable (no file matches, bad
  //! encoding, unreadable camera yaml).
  ImageSequenceRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name = "image_sequence");

  uint64_t published() const { return published_; }

private:
  void timerCb(const ros::TimerEvent&);
  bool loadFrame(size_t index, cv::Mat& grey_or_colour);
  void fill(const cv::Mat& src, sensor_msgs::Image& msg) const;

  ros::NodeHandle nh_, pnh_;
  std::string name_;
  std::vector<std::string> files_;
  bool synthetic_ = false;
  SyntheticCeiling synthetic_scene_;
  std::mt19937 rng_{ 1 };
  CameraModel camera_;
  bool camera_from_file_ = false;
  PixelFormat format_ = PixelFormat::Mono8;
  uint32_t row_padding_ = 0;
  std::string frame_id_;
  bool loop_ = false;
  int max_frames_ = 0;
  bool wait_for_subscribers_ = false;
  bool report_address_ = false;
  size_t next_ = 0;
  uint64_t published_ = 0;
  bool done_ = false;

  image_transport::ImageTransport it_;
  image_transport::CameraPublisher camera_pub_;
  ros::Publisher address_pub_;
  ros::Timer timer_;
};

}  // namespace ceiling_lamp_nav
