#pragma once
//! @file opencv_baselines.h
//! @brief Two reference lamp pipelines built from stock OpenCV calls, kept to measure the
//! detector against (bench/bench_vision.cpp, test_sim_vision_accuracy.cpp). Not used on-line.
//!  - Naive: cv::undistort every frame, cv::threshold, cv::connectedComponentsWithStats (default
//!    algorithm), luminance-weighted cv::moments (paper eq. 6/7) of each lamp.
//!  - Composition: cv::remap with CV_16SC2 maps built once, cv::threshold,
//!    cv::connectedComponentsWithStats (CCL_GRANA), erosion/dilation on the lamp's bounding box
//!    only, weighted cv::moments on that box.
//! Both report lamps in rectified pixels with the paper's CoG as u, v.

#include "ceiling_lamp_nav/vision/lamp_detector.h"

#include <opencv2/core.hpp>

#include <array>
#include <vector>

namespace ceiling_lamp_nav
{

class OpenCvBaseline
{
public:
  enum class Kind
  {
    kNaive,
    kComposition,
  };
  OpenCvBaseline(Kind kind, const CameraModel& camera, const LampDetectorParams& params);
  //! @brief Lamps of `image` (u, v = luminance-weighted CoG, theta from central moments).
  void detect(const GrayView& image, std::vector<LampDetection>& lamps);

private:
  Kind kind_;
  CameraModel camera_;
  LampDetectorParams params_;
  cv::Mat K_, D_, P_;
  cv::Mat map1_, map2_;
  cv::Mat rect_, binary_, labels_, stats_, centroids_, mask_, tmp_;
  cv::Mat kernel_;
  std::array<uint32_t, 256> histogram_{};
};

}  // namespace ceiling_lamp_nav
