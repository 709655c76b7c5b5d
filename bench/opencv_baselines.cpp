#include "opencv_baselines.h"

#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace ceiling_lamp_nav
{

OpenCvBaseline::OpenCvBaseline(Kind kind, const CameraModel& camera, const LampDetectorParams& params)
  : kind_(kind), camera_(camera), params_(params)
{
  K_ = (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  D_ = (cv::Mat_<double>(1, 5) << camera.k1, camera.k2, camera.p1, camera.p2, camera.k3);
  P_ = (cv::Mat_<double>(3, 3) << camera.pfx, 0, camera.pcx, 0, camera.pfy, camera.pcy, 0, 0, 1);
  if (kind_ == Kind::kComposition)
    cv::initUndistortRectifyMap(K_, D_, cv::Mat(), P_, cv::Size(camera.width, camera.height), CV_16SC2, map1_, map2_);
  kernel_ = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * params.morphology_radius + 1,
                                                               2 * params.morphology_radius + 1));
  rect_.create(camera.height, camera.width, CV_8UC1);
}

void OpenCvBaseline::detect(const GrayView& image, std::vector<LampDetection>& lamps)
{
  lamps.clear();
  const cv::Mat src(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.data), image.step);
  const int t = chooseThreshold(image, params_, histogram_.data());
  if (kind_ == Kind::kNaive)
    cv::undistort(src, rect_, K_, D_, P_);
  else
    cv::remap(src, rect_, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::threshold(rect_, binary_, t, 255, cv::THRESH_BINARY);
  int n;
  if (kind_ == Kind::kNaive)
    n = cv::connectedComponentsWithStats(binary_, labels_, stats_, centroids_, 8, CV_32S);
  else
    n = cv::connectedComponentsWithStats(binary_, labels_, stats_, centroids_, 8, CV_32S, cv::CCL_GRANA);
  const double s = camera_.width / params_.reference_width;
  const double min_area = params_.min_area * s * s, max_area = params_.max_area * s * s;
  for (int i = 1; i < n; ++i)
  {
    const int area = stats_.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area || area > max_area)
      continue;
    const cv::Rect box(stats_.at<int>(i, cv::CC_STAT_LEFT), stats_.at<int>(i, cv::CC_STAT_TOP),
                       stats_.at<int>(i, cv::CC_STAT_WIDTH), stats_.at<int>(i, cv::CC_STAT_HEIGHT));
    cv::Moments m;
    if (kind_ == Kind::kNaive)
    {
      // whole-image mask of this label, luminance inside it
      cv::compare(labels_, i, mask_, cv::CMP_EQ);
      tmp_ = cv::Mat::zeros(rect_.size(), CV_8UC1);
      rect_.copyTo(tmp_, mask_);
      m = cv::moments(tmp_, false);
    }
    else
    {
      cv::compare(labels_(box), i, mask_, cv::CMP_EQ);
      if (params_.morphology_radius > 0)
      {
        cv::erode(mask_, tmp_, kernel_);
        cv::dilate(tmp_, mask_, kernel_);
      }
      tmp_.create(box.size(), CV_8UC1);
      tmp_.setTo(0);
      rect_(box).copyTo(tmp_, mask_);
      m = cv::moments(tmp_, false);
      m.m10 += box.x * m.m00;
      m.m01 += box.y * m.m00;
    }
    if (!(m.m00 > 0))
      continue;
    LampDetection d;
    d.area = static_cast<uint32_t>(area);
    d.u = d.cog_u = m.m10 / m.m00;
    d.v = d.cog_v = m.m01 / m.m00;
    d.theta = wrapAxisAngle(0.5 * std::atan2(2.0 * m.mu11, m.mu20 - m.mu02));
    d.bbox_x = box.x;
    d.bbox_y = box.y;
    d.bbox_w = box.width;
    d.bbox_h = box.height;
    d.partial = box.x <= 0 || box.y <= 0 || box.x + box.width >= camera_.width || box.y + box.height >= camera_.height;
    lamps.push_back(d);
  }
}

}  // namespace ceiling_lamp_nav
