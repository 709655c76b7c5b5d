#include "ceiling_lamp_nav/ros/image_sequence_ros.h"

#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/vision/visp_camera_xml.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/UInt64MultiArray.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace ceiling_lamp_nav
{

void SyntheticCeiling::render(int index, std::mt19937& rng, cv::Mat& out) const
{
  out.create(height, width, CV_8UC1);
  // Ceiling under room light with cos^4-like vignetting.
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1);
  const double r_max2 = cx * cx + cy * cy;
  for (int v = 0; v < height; ++v)
  {
    uint8_t* row = out.ptr<uint8_t>(v);
    for (int u = 0; u < width; ++u)
    {
      const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r_max2;
      row[u] = static_cast<uint8_t>(70.0 * (1.0 - 0.35 * r2));
    }
  }
  // Lamps scrolling along +v; sub-pixel corners (8 fractional bits) and anti-aliased edges.
  const double offset = std::fmod(index * speed_px, spacing_px);
  const double c = std::cos(angle), s = std::sin(angle);
  for (double vc = -spacing_px + offset; vc < height + spacing_px; vc += spacing_px)
  {
    const double uc = cx + 0.15 * width * std::sin(vc / height * 1.3);  // corridor slightly curving
    cv::Point pts[4];
    const double hl = 0.5 * lamp_length_px, hw = 0.5 * lamp_width_px;
    const double du[4] = { -hl, hl, hl, -hl }, dv[4] = { -hw, -hw, hw, hw };
    for (int k = 0; k < 4; ++k)
    {
      const double pu = uc + c * du[k] - s * dv[k], pv = vc + s * du[k] + c * dv[k];
      pts[k] = cv::Point(static_cast<int>(std::lround(pu * 256.0)), static_cast<int>(std::lround(pv * 256.0)));
    }
    cv::fillConvexPoly(out, pts, 4, cv::Scalar(235), cv::LINE_AA, 8);
  }
  if (noise_sigma > 0.0)
  {
    std::normal_distribution<double> noise(0.0, noise_sigma);
    for (int v = 0; v < height; ++v)
    {
      uint8_t* row = out.ptr<uint8_t>(v);
      for (int u = 0; u < width; ++u)
        row[u] = static_cast<uint8_t>(std::clamp(row[u] + noise(rng), 0.0, 255.0));
    }
  }
}

ImageSequenceRos::ImageSequenceRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), it_(nh)
{
  pnh_.getParam("files", files_);
  const std::string pattern = pnh_.param<std::string>("pattern", "");
  if (!pattern.empty())
  {
    std::vector<cv::String> found;
    cv::glob(pattern, found, false);
    std::sort(found.begin(), found.end());
    for (const auto& f : found)
      files_.push_back(f);
    if (found.empty())
      throw std::runtime_error("~pattern '" + pattern + "' matches no file");
  }
  synthetic_ = files_.empty();
  const std::string encoding = pnh_.param<std::string>("encoding", "mono8");
  const auto format = parseEncoding(encoding);
  if (!format)
    throw std::runtime_error("~encoding '" + encoding + "' is not one of " + supportedEncodings());
  format_ = *format;
  row_padding_ = static_cast<uint32_t>(std::max(0, pnh_.param("row_padding", 0)));
  frame_id_ = pnh_.param<std::string>("frame_id", "camera_optical_frame");
  loop_ = pnh_.param("loop", false);
  max_frames_ = pnh_.param("max_frames", 0);
  wait_for_subscribers_ = pnh_.param("wait_for_subscribers", false);
  report_address_ = pnh_.param("report_address", false);
  rng_.seed(static_cast<uint32_t>(pnh_.param("seed", 1)));

  synthetic_scene_.width = pnh_.param("synthetic_width", synthetic_scene_.width);
  synthetic_scene_.height = pnh_.param("synthetic_height", synthetic_scene_.height);
  synthetic_scene_.speed_px = pnh_.param("synthetic_speed", synthetic_scene_.speed_px);
  synthetic_scene_.noise_sigma = pnh_.param("synthetic_noise", synthetic_scene_.noise_sigma);
  const double scale = synthetic_scene_.width / 352.0;
  synthetic_scene_.lamp_length_px *= scale;
  synthetic_scene_.lamp_width_px *= scale;
  synthetic_scene_.spacing_px *= scale;
  if (synthetic_ && (synthetic_scene_.width < 16 || synthetic_scene_.height < 16))
    throw std::runtime_error("~synthetic_width/~synthetic_height must be at least 16 px");

  const std::string camera_file = pnh_.param<std::string>("camera_info_file", "");
  if (!camera_file.empty())
  {
    camera_ = loadCameraFile(camera_file);  // YAML or ViSP XML; throws naming the file and key
    camera_from_file_ = true;
  }
  else if (synthetic_)
  {
    camera_.width = synthetic_scene_.width;
    camera_.height = synthetic_scene_.height;
  }
  const double focal = pnh_.param("focal_px", 0.0);
  if (!camera_from_file_)
  {
    // Distortion-free model; for files the size is taken from the first frame.
    camera_.fx = camera_.fy = camera_.pfx = camera_.pfy = focal;
  }

  if (report_address_)
    address_pub_ = pnh_.advertise<std_msgs::UInt64MultiArray>("published_address", 100);
  camera_pub_ = it_.advertiseCamera("camera/image_raw", 5);
  const double rate = pnh_.param("rate", 10.0);
  if (!(rate > 0.0))
    throw std::runtime_error("~rate must be positive (Hz)");
  timer_ = nh_.createTimer(ros::Duration(1.0 / rate), &ImageSequenceRos::timerCb, this);
  ROS_INFO_STREAM("[" << name_ << "] publishing "
                      << (synthetic_ ? std::string("synthetic ceiling frames")
                                     : std::to_string(files_.size()) + " image file(s)")
                      << " as " << toEncoding(format_) << " on " << camera_pub_.getTopic() << " at " << rate << " Hz");
}

bool ImageSequenceRos::loadFrame(size_t index, cv::Mat& frame)
{
  if (synthetic_)
  {
    synthetic_scene_.render(static_cast<int>(index), rng_, frame);
    return true;
  }
  const std::string& path = files_[index % files_.size()];
  const bool colour = format_ == PixelFormat::Rgb8 || format_ == PixelFormat::Bgr8;
  frame = cv::imread(path, colour ? cv::IMREAD_COLOR : cv::IMREAD_GRAYSCALE);
  if (frame.empty())
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] cannot read image file " << path << "; skipped");
    return false;
  }
  if (camera_from_file_ && (frame.cols != camera_.width || frame.rows != camera_.height))
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << path << " is " << frame.cols << "x" << frame.rows
                                       << " but ~camera_info_file describes " << camera_.width << "x"
                                       << camera_.height << "; skipped");
    return false;
  }
  return true;
}

void ImageSequenceRos::fill(const cv::Mat& src, sensor_msgs::Image& msg) const
{
  const int w = src.cols, h = src.rows;
  msg.width = static_cast<uint32_t>(w);
  msg.height = static_cast<uint32_t>(h);
  msg.encoding = toEncoding(format_);
  msg.is_bigendian = 0;
  msg.step = static_cast<uint32_t>(w * bytesPerPixel(format_)) + row_padding_;
  msg.data.assign(static_cast<size_t>(msg.step) * h, 0);
  cv::Mat grey;
  if (src.channels() == 3 && format_ != PixelFormat::Rgb8 && format_ != PixelFormat::Bgr8)
    cv::cvtColor(src, grey, cv::COLOR_BGR2GRAY);
  else
    grey = src;
  for (int v = 0; v < h; ++v)
  {
    uint8_t* d = msg.data.data() + static_cast<size_t>(v) * msg.step;
    const uint8_t* s = grey.ptr<uint8_t>(v);
    switch (format_)
    {
      case PixelFormat::Mono8:
        std::memcpy(d, s, static_cast<size_t>(w));
        break;
      case PixelFormat::Uyvy:
      case PixelFormat::Yuyv:
      {
        const int y_off = format_ == PixelFormat::Uyvy ? 1 : 0;
        for (int u = 0; u < w; ++u)
        {
          d[2 * u + y_off] = s[u];
          d[2 * u + 1 - y_off] = 128;  // neutral chroma
        }
        break;
      }
      case PixelFormat::Rgb8:
      case PixelFormat::Bgr8:
        for (int u = 0; u < w; ++u)
        {
          const bool rgb = format_ == PixelFormat::Rgb8;
          if (grey.channels() == 3)  // imread gives BGR
          {
            d[3 * u + 0] = s[3 * u + (rgb ? 2 : 0)];
            d[3 * u + 1] = s[3 * u + 1];
            d[3 * u + 2] = s[3 * u + (rgb ? 0 : 2)];
          }
          else
          {
            d[3 * u] = d[3 * u + 1] = d[3 * u + 2] = s[u];
          }
        }
        break;
    }
  }
}

void ImageSequenceRos::timerCb(const ros::TimerEvent&)
{
  if (done_)
    return;
  if (wait_for_subscribers_ && (camera_pub_.getNumSubscribers() == 0))
  {
    ROS_INFO_STREAM_THROTTLE(5.0, "[" << name_ << "] waiting for a subscriber on " << camera_pub_.getTopic());
    return;
  }
  const size_t total = synthetic_ ? std::numeric_limits<size_t>::max() : files_.size();
  if ((!loop_ && next_ >= total) || (max_frames_ > 0 && published_ >= static_cast<uint64_t>(max_frames_)))
  {
    done_ = true;
    timer_.stop();
    ROS_INFO_STREAM("[" << name_ << "] done: " << published_ << " frame(s) published");
    return;
  }
  cv::Mat frame;
  const bool ok = loadFrame(next_, frame);
  ++next_;
  if (!ok)
    return;
  if (!camera_from_file_)
  {
    camera_.width = frame.cols;
    camera_.height = frame.rows;
    if (!(camera_.fx > 0.0))
      camera_.fx = camera_.fy = camera_.pfx = camera_.pfy = 0.8 * frame.cols;
    camera_.cx = camera_.pcx = 0.5 * (frame.cols - 1);
    camera_.cy = camera_.pcy = 0.5 * (frame.rows - 1);
  }

  // Fresh messages per frame: after publish() they belong to the subscribers and stay untouched.
  sensor_msgs::ImagePtr image = boost::make_shared<sensor_msgs::Image>();
  sensor_msgs::CameraInfoPtr info = boost::make_shared<sensor_msgs::CameraInfo>();
  fill(frame, *image);
  cameraModelToMsg(camera_, *info);
  image->header.stamp = ros::Time::now();
  image->header.frame_id = frame_id_;
  info->header = image->header;
  const uint64_t object = reinterpret_cast<uint64_t>(image.get());
  const uint64_t pixels = reinterpret_cast<uint64_t>(image->data.data());
  const uint64_t stamp = image->header.stamp.toNSec();
  camera_pub_.publish(image, info);
  ++published_;
  if (report_address_)
  {
    std_msgs::UInt64MultiArrayPtr a = boost::make_shared<std_msgs::UInt64MultiArray>();
    a->data = { stamp, object, pixels, 0u };
    address_pub_.publish(a);
  }
}

}  // namespace ceiling_lamp_nav
