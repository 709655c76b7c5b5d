#include "ceiling_lamp_nav/ros/vision_ros.h"

#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/map/map_queries.h"
#include "ceiling_lamp_nav/map/topological_map.h"
#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/ros/param_reader.h"
#include "ceiling_lamp_nav/vision/image_motion.h"

#include <image_transport/camera_common.h>
#include <ros/package.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/UInt64MultiArray.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

namespace
{

const char* causeName(DropCause c)
{
  switch (c)
  {
    case DropCause::BadEncoding:
      return "bad encoding";
    case DropCause::Malformed:
      return "malformed image";
    case DropCause::BadCameraInfo:
      return "bad camera_info";
    case DropCause::SizeMismatch:
      return "size differs from camera_info";
    case DropCause::DetectorError:
      return "detector error";
    case DropCause::Superseded:
      return "superseded";
    case DropCause::Count_:
      break;
  }
  return "unknown";
}

LampDetectorParams paramsFromConfig(const VisionConfig& c)
{
  LampDetectorParams p;
  p.threshold = c.threshold;
  p.adaptive_threshold = c.adaptive_threshold;
  p.adaptive_offset = c.adaptive_offset;
  p.adaptive_min = c.adaptive_min;
  p.adaptive_max = c.adaptive_max;
  p.reference_width = c.reference_width;
  p.min_area = c.min_area;
  p.max_area = c.max_area;
  p.recovery_min_area = c.recovery_min_area;
  p.morphology_radius = c.morphology_radius;
  p.border_margin = c.border_margin;
  p.area_from_geometry = c.area_from_geometry;
  p.min_area_factor = c.min_area_factor;
  p.max_area_factor = c.max_area_factor;
  p.recovery_area_fraction = c.recovery_area_fraction;
  p.aspect_tolerance = c.aspect_tolerance;
  p.min_fill = c.min_fill;
  p.edge_slack = c.edge_slack;
  p.pair_tubes = c.pair_tubes;
  return orderedDetectorParams(p);
}

// Same-model test on the fields that define it, so the conversion (and its validation) runs only
// when camera_info changes, not per frame.
bool sameInfo(const sensor_msgs::CameraInfo& a, const sensor_msgs::CameraInfo& b)
{
  return a.width == b.width && a.height == b.height && a.distortion_model == b.distortion_model && a.D == b.D &&
         a.K == b.K && a.P == b.P && a.binning_x == b.binning_x && a.binning_y == b.binning_y &&
         a.roi.x_offset == b.roi.x_offset && a.roi.y_offset == b.roi.y_offset && a.roi.width == b.roi.width &&
         a.roi.height == b.roi.height;
}

//! An error map's location: file:///abs/path, package://pkg/rel/path or a plain path. Empty
//! with the reason in `why` when it cannot be resolved.
std::string resolveMapUrl(const std::string& url, std::string* why)
{
  const std::string file = "file://", package = "package://";
  if (url.compare(0, file.size(), file) == 0)
    return url.substr(file.size());
  if (url.compare(0, package.size(), package) == 0)
  {
    const std::string rest = url.substr(package.size());
    const std::size_t slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    const std::string dir = pkg.empty() ? std::string() : ros::package::getPath(pkg);
    if (dir.empty())
    {
      *why = "'" + url + "': package '" + pkg + "' not found (is it on ROS_PACKAGE_PATH?)";
      return {};
    }
    return slash == std::string::npos ? dir : dir + rest.substr(slash);
  }
  if (url.find("://") != std::string::npos)
  {
    *why = "'" + url + "': only file://, package:// or a plain path are understood";
    return {};
  }
  return url;
}

std::string slashed(const std::string& name)
{
  return (!name.empty() && name[0] == '/') ? name : "/" + name;
}

}  // namespace

VisionRos::VisionRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), it_(nh), updater_(nh, pnh, slashed(name))
{
  // Everything but the detector tunables, which the dynamic_reconfigure server reads below.
  std::vector<std::string> warnings;
  // ~error_map_url may be a list: loadErrorMaps() reads it.
  for (const std::string& e :
       readParams(pnh_, visionParamTable(), params_, &warnings,
                  [](const ParamSpec& spec) { return !spec.dynamic && spec.name != "error_map_url"; }))
    ROS_ERROR_STREAM("[" << name_ << "] " << e << "; the default is used");
  for (const std::string& w : warnings)
    ROS_WARN_STREAM("[" << name_ << "] " << w);
  loadErrorMaps();
  if (!errors_.empty())
    return;  // the nodelet logs every problem (NODELET_FATAL); nothing is subscribed
  // Tracker, fallback shape (the configured lamp size narrows the detector's bounds only with
  // lamp_distance: a default size is no knowledge of this ceiling), plausible ranges; the detector
  // tunables are the dynamic_reconfigure server's below.
  configurePipeline(params_, pipeline_);
  if (!params_.map_file.empty())
    loadMapShape(params_.map_file);
  if (!pipeline_.shapeFromMap() && (params_.lamp_length <= 0.0 || params_.lamp_width <= 0.0))
    ROS_WARN_STREAM("[" << name_ << "] ~lamp_length " << params_.lamp_length << " / ~lamp_width "
                        << params_.lamp_width << " m not positive: partial lamps will not be recovered");
  // tf: the camera height for map lamp sizes, and the odometric prediction of the tracker.
  if (pipeline_.shapeFromMap() || !params_.odom_frame.empty())
  {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);
  }

  // dynamic_reconfigure reads ~threshold, ~min_area, ... from the parameter server (vision.yaml)
  // and calls configCb once right here with the initial values.
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<VisionConfig>>(reconfigure_mutex_, pnh_);
  reconfigure_->setCallback([this](VisionConfig& c, uint32_t level) { configCb(c, level); });
  {
    std::lock_guard<std::mutex> lock(config_mutex_);
    pipeline_.setDetectorParams(pending_params_);
    params_dirty_ = false;
  }
  setUpDiagnostics();
  worker_ = std::thread([this] { processLoop(); });
  advertiseAndSubscribe();
}

void VisionRos::setUpDiagnostics()
{
  min_freq_ = params_.expected_rate_min;
  max_freq_ = params_.expected_rate_max;
  updater_.setHardwareID("none");
  freq_status_ = std::make_unique<diagnostic_updater::FrequencyStatus>(
      diagnostic_updater::FrequencyStatusParam(&min_freq_, &max_freq_, 0.1, 10));
  updater_.add(*freq_status_);
  updater_.add("Lamp detection", this, &VisionRos::diagnose);
  diag_timer_ = nh_.createTimer(ros::Duration(params_.diagnostic_period), &VisionRos::diagTimerCb, this);
}

void VisionRos::advertiseAndSubscribe()
{
  // Outputs before inputs, so that the first frame finds them ready.
  lamps_pub_ = nh_.advertise<ceiling_lamp_nav::LampArray>("vision/lamps", 10);
  dropped_pub_ = nh_.advertise<ceiling_lamp_nav::DroppedFrame>("vision/dropped", 10);
  if (params_.debug_report_image_address)
    address_pub_ = nh_.advertise<std_msgs::UInt64MultiArray>("vision/frame_address", 100);
  {
    // The connect callback may run on another thread before advertise() returns; holding the
    // mutex across advertise makes it wait until debug_pub_ is assigned.
    std::lock_guard<std::mutex> lock(connect_mutex_);
    auto cb = [this](const image_transport::SingleSubscriberPublisher&) { debugConnectCb(); };
    debug_pub_ = it_.advertise("vision/debug_image", 1, cb, cb);
    // Polled per frame (getNumSubscribers) before any work.
    rect_pub_ = it_.advertise("camera/image_rect", 1);
  }
  const uint32_t queue_size = static_cast<uint32_t>(params_.queue_size);
  image_topic_ = nh_.resolveName("camera/image_raw");
  info_topic_ = image_transport::getCameraInfoTopic(image_topic_);
  camera_sub_ = it_.subscribeCamera("camera/image_raw", queue_size, &VisionRos::imageCb, this);
  // Counts every image, matched with camera_info or not (same connection; no extra copy).
  count_sub_ = it_.subscribe("camera/image_raw", queue_size, &VisionRos::imageCountCb, this);
  ROS_INFO_STREAM("[" << name_ << "] lamps from " << image_topic_ << " + " << info_topic_ << " on "
                      << lamps_pub_.getTopic() << " (queue " << queue_size << ")");
}

VisionRos::~VisionRos()
{
  camera_sub_.shutdown();
  count_sub_.shutdown();
  diag_timer_.stop();
  {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    stop_ = true;
  }
  pending_cv_.notify_all();
  if (worker_.joinable())
    worker_.join();
}

void VisionRos::loadMapShape(const std::string& path)
{
  const MapLoadResult r = loadMap(path);
  if (!r.ok())
  {
    std::ostringstream s;
    for (const std::string& e : r.errors)
      s << "\n  " << e;
    ROS_ERROR_STREAM("[" << name_ << "] ~map_file " << path << " is not a valid map; the lamp shape falls back to "
                         << "~lamp_length/~lamp_width/~lamp_distance:" << s.str());
    return;
  }
  // The most common lamp size and lamp height of the map (lamps may override the defaults).
  const MapLampSizes sizes = mapLampSizes(*r.map);
  if (sizes.sizes.empty())
  {
    ROS_WARN_STREAM("[" << name_ << "] map " << path << " has no lamps; lamp shape from parameters");
    return;
  }
  pipeline_.setMapLampSizes(sizes.sizes, sizes.plane_height);
  map_plane_height_ = sizes.plane_height;
  std::ostringstream others;
  for (std::size_t i = 1; i < sizes.sizes.size(); ++i)
    others << ", also " << sizes.sizes[i].first << " x " << sizes.sizes[i].second << " m";
  ROS_INFO_STREAM("[" << name_ << "] lamp shape from " << path << ": " << sizes.sizes.front().first << " x "
                      << sizes.sizes.front().second << " m" << others.str() << " at " << sizes.plane_height
                      << " m; camera height from tf " << params_.base_frame << " -> image frame");
}

void VisionRos::loadErrorMaps()
{
  XmlRpc::XmlRpcValue x;
  if (!pnh_.getParam("error_map_url", x))
    return;
  const std::string where = pnh_.getNamespace() + ": parameter error_map_url: ";
  std::vector<std::string> urls;
  if (x.getType() == XmlRpc::XmlRpcValue::TypeString)
    urls.push_back(static_cast<std::string>(x));
  else if (x.getType() == XmlRpc::XmlRpcValue::TypeArray)
    for (int i = 0; i < x.size(); ++i)
      if (x[i].getType() == XmlRpc::XmlRpcValue::TypeString)
        urls.push_back(static_cast<std::string>(x[i]));
      else
        errors_.push_back(where + "element " + std::to_string(i) + " is not a string: " + x[i].toXml());
  else
    errors_.push_back(where + "expected a URL or a list of URLs (one error map per resolution), got " + x.toXml());
  std::vector<ErrorMap> maps;
  std::vector<std::string> paths;
  for (const std::string& url : urls)
  {
    if (url.empty())
      continue;  // "" = no error map
    std::string why;
    const std::string path = resolveMapUrl(url, &why);
    if (path.empty())
    {
      errors_.push_back(where + why);
      continue;
    }
    try
    {
      maps.push_back(loadErrorMap(path));
      paths.push_back(path);
    }
    catch (const std::exception& e)
    {
      std::istringstream lines(e.what());  // one problem per line, each naming the file
      for (std::string line; std::getline(lines, line);)
        errors_.push_back(where + line);
    }
  }
  if (!errors_.empty())
    return;
  try
  {
    pipeline_.setErrorMaps(maps);
  }
  catch (const std::invalid_argument& e)
  {
    errors_.push_back(where + e.what());
    return;
  }
  error_map_files_ = paths;
  for (std::size_t i = 0; i < maps.size(); ++i)
    ROS_INFO_STREAM("[" << name_ << "] error map " << paths[i] << ": " << maps[i].width << "x" << maps[i].height
                        << " frames are measured through E; their lamps are in the ideal frame fx " << maps[i].fx
                        << ", fy " << maps[i].fy << ", cx " << maps[i].cx << ", cy " << maps[i].cy
                        << " (LampArray.intrinsics), not camera_info's P");
}

void VisionRos::configCb(VisionConfig& config, uint32_t)
{
  std::lock_guard<std::mutex> lock(config_mutex_);
  pending_params_ = paramsFromConfig(config);
  params_dirty_ = true;
}

void VisionRos::debugConnectCb()
{
  std::lock_guard<std::mutex> lock(connect_mutex_);
  debug_wanted_ = debug_pub_.getNumSubscribers() > 0;
}

void VisionRos::imageCountCb(const sensor_msgs::ImageConstPtr&)
{
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.received;
}

void VisionRos::drop(DropCause cause, const std::string& reason, const std_msgs::Header& header)
{
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.dropped[static_cast<int>(cause)];
    stats_.last_drop_reason = std::string(causeName(cause)) + ": " + reason;
  }
  // Announced at once, with the image's header: whoever waits for this image's vision/lamps (the
  // replay player's lock-step) knows that none will come.
  ceiling_lamp_nav::DroppedFramePtr out = boost::make_shared<ceiling_lamp_nav::DroppedFrame>();
  out->header = header;
  out->cause = causeName(cause);
  out->reason = reason;
  dropped_pub_.publish(out);
}

std::optional<double> VisionRos::cameraHeight(const std_msgs::Header& header)
{
  if (!pipeline_.shapeFromMap())
    return std::nullopt;
  // Camera height above the floor (base_link on the floor plane) from tf: at the image time
  // when tf has it, else the latest transform. The mount is rigid, so a fixed joint published
  // on /tf at a low rate (older bags, some robots) serves as well as one on /tf_static.
  std::string why;
  const auto t = lookup(params_.base_frame, header.frame_id, header.stamp, true, &why);
  if (!t)
  {
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": no tf " << params_.base_frame << " -> "
                                      << header.frame_id << " at all (" << why
                                      << "); partial lamps not recovered until the camera mount is published");
    return std::nullopt;
  }
  return t->translation().z();
}

std::optional<Eigen::Isometry3d> VisionRos::lookup(const std::string& target, const std::string& source,
                                                   const ros::Time& stamp, bool latest_ok, std::string* why)
{
  try
  {
    const ros::Time when = (!latest_ok || tf_buffer_->canTransform(target, source, stamp)) ? stamp : ros::Time(0);
    const geometry_msgs::TransformStamped t = tf_buffer_->lookupTransform(target, source, when);
    const auto& q = t.transform.rotation;
    const auto& p = t.transform.translation;
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    out.translation() = Eigen::Vector3d(p.x, p.y, p.z);
    return out;
  }
  catch (const tf2::TransformException& e)
  {
    *why = e.what();
    return std::nullopt;
  }
}

void VisionRos::checkTimeJump(const std_msgs::Header& header)
{
  const std::optional<double> before = time_jump_.newest();
  if (!time_jump_.observe(header.stamp.toSec()))
    return;
  ROS_ERROR_STREAM_THROTTLE(1.0, "[" << name_ << "] " << image_topic_ << ": time went backwards (image stamp "
                                     << header.stamp << ", " << *before - header.stamp.toSec()
                                     << " s older than the newest; bag played again?): tf cleared, odometric "
                                        "prediction restarted");
  prev_odom_base_.reset();
  if (tf_buffer_)
  {
    tf_listener_.reset();
    tf_buffer_->clear();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_);
  }
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.time_jumps;
}

void VisionRos::predictFromOdometry(const std_msgs::Header& header, int width, int height)
{
  if (params_.odom_frame.empty() || !tf_buffer_)
    return;
  std::string why;
  const std::optional<Eigen::Isometry3d> odom_base = lookup(params_.odom_frame, params_.base_frame, header.stamp,
                                                            false, &why);
  const bool have_prev = prev_odom_base_ && prev_stamp_ < header.stamp;
  const std::optional<Eigen::Isometry3d> prev = prev_odom_base_;
  prev_odom_base_ = odom_base;
  prev_stamp_ = header.stamp;
  if (!have_prev || !odom_base)
  {
    if (!odom_base)
      ROS_WARN_STREAM_THROTTLE(10.0, "[" << name_ << "] no tf " << params_.odom_frame << " -> " << params_.base_frame
                                         << " at the image time (" << why
                                         << "); the lamp tracker extrapolates image velocity instead of odometry");
    return;
  }
  const std::optional<Eigen::Isometry3d> mount = lookup(params_.base_frame, header.frame_id, header.stamp, true, &why);
  // Camera to lamp plane: the map's plane height above the camera, or the configured distance.
  const double distance = mount && pipeline_.shapeFromMap() ? map_plane_height_ - mount->translation().z()
                                                            : params_.lamp_distance;
  if (!mount || !(distance > 0.0))
  {
    ROS_WARN_STREAM_THROTTLE(10.0, "[" << name_ << "] no odometric prediction for the lamp tracker: "
                                       << (mount ? "camera-to-lamp-plane distance unknown (no map, ~lamp_distance 0)"
                                                 : "no tf " + params_.base_frame + " -> " + header.frame_id + " (" +
                                                       why + ")")
                                       << "; it extrapolates image velocity");
    return;
  }
  // The pixel frame the lamps of this frame are measured in (the error map's ideal one or P).
  const ErrorMap* map = pipeline_.errorMapFor(width, height);
  const CameraModel frame = map ? map->idealCamera() : *last_camera_;
  pipeline_.setTrackerPrediction(imageMotion(cameraMotion(*prev, *odom_base, *mount), distance, frame.pfx, frame.pfy,
                                             frame.pcx, frame.pcy));
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.odom_predictions;
}

const CameraModel* VisionRos::acceptFrame(const sensor_msgs::Image& image, const sensor_msgs::CameraInfo& info,
                                          PixelFormat* format_out)
{
  const auto format = parseEncoding(image.encoding);
  if (!format)
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": encoding '" << image.encoding
                                       << "' is not supported (expected " << supportedEncodings()
                                       << "); frame dropped. Configure the camera driver for one of those.");
    drop(DropCause::BadEncoding, "'" + image.encoding + "'", image.header);
    return nullptr;
  }
  const std::string geometry = checkImageMsg(image, *format);
  if (!geometry.empty())
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": malformed " << image.encoding
                                       << " image " << image.width << "x" << image.height << ": " << geometry
                                       << "; frame dropped");
    drop(DropCause::Malformed, geometry, image.header);
    return nullptr;
  }
  if (!last_camera_ || !sameInfo(info, last_info_))
  {
    std::string why;
    auto camera = cameraModelFromMsg(info, &why);
    if (!camera)
    {
      ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << info_topic_ << ": " << why << "; frame dropped");
      drop(DropCause::BadCameraInfo, why, image.header);
      return nullptr;
    }
    last_camera_ = camera;
    last_info_ = info;
  }
  const CameraModel& camera = *last_camera_;
  if (static_cast<uint32_t>(camera.width) != image.width || static_cast<uint32_t>(camera.height) != image.height)
  {
    std::ostringstream s;
    s << "image " << image.width << "x" << image.height << " but camera_info " << camera.width << "x"
      << camera.height;
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": " << s.str()
                                       << "; frame dropped (camera_info must describe the image it comes with)");
    drop(DropCause::SizeMismatch, s.str(), image.header);
    return nullptr;
  }
  *format_out = *format;
  return &camera;
}

void VisionRos::imageCb(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info)
{
  freq_status_->tick();
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.matched;
  }
  // One slot for the frame to process next, taken by the processing thread (processLoop). When
  // processing is slower than the camera, a frame still waiting there when a newer one comes is
  // dropped as superseded (counted, announced): the newest frame is always the next processed,
  // nothing queues up behind a busy nodelet, and the callbacks never wait for the processing
  // (so the subscriber queues cannot overflow unseen).
  sensor_msgs::ImageConstPtr superseded;
  {
    std::lock_guard<std::mutex> lock(pending_mutex_);
    superseded = pending_image_;
    pending_image_ = image;
    pending_info_ = info;
  }
  if (superseded)
  {
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": a newer image came while this one waited; "
                                      << "frame dropped (processing is slower than the camera)");
    drop(DropCause::Superseded, "a newer image came while this one waited", superseded->header);
  }
  pending_cv_.notify_one();
}

void VisionRos::processLoop()
{
  for (;;)
  {
    sensor_msgs::ImageConstPtr image;
    sensor_msgs::CameraInfoConstPtr info;
    {
      std::unique_lock<std::mutex> lock(pending_mutex_);
      pending_cv_.wait(lock, [this] { return stop_ || pending_image_; });
      if (stop_)
        return;
      image.swap(pending_image_);
      info.swap(pending_info_);
    }
    std::lock_guard<std::mutex> busy(process_mutex_);
    processFrame(image, info);
  }
}

void VisionRos::processFrame(const sensor_msgs::ImageConstPtr& image, const sensor_msgs::CameraInfoConstPtr& info)
{
  const auto t0 = std::chrono::steady_clock::now();
  checkTimeJump(image->header);
  if (params_.test_processing_delay > 0.0)
    std::this_thread::sleep_for(std::chrono::duration<double>(params_.test_processing_delay));
  PixelFormat format = PixelFormat::Mono8;
  const CameraModel* camera = acceptFrame(*image, *info, &format);
  if (!camera)
    return;
  try
  {
    {
      std::lock_guard<std::mutex> lock(config_mutex_);
      if (params_dirty_)
      {
        pipeline_.setDetectorParams(pending_params_);
        params_dirty_ = false;
      }
    }
    const FrameView frame{ format, image->data.data(), static_cast<int>(image->width), static_cast<int>(image->height),
                           image->step };
    predictFromOdometry(image->header, frame.width, frame.height);
    pipeline_.process(frame, *camera, image->header.stamp.toSec(), cameraHeight(image->header));
    publishLamps(image);
    recordFrame(*image, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  catch (const std::exception& e)
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": " << e.what() << "; frame dropped");
    drop(DropCause::DetectorError, e.what(), image->header);
  }
}

void VisionRos::publishLamps(const sensor_msgs::ImageConstPtr& image)
{
  ceiling_lamp_nav::LampArrayPtr out = boost::make_shared<ceiling_lamp_nav::LampArray>();
  out->header = image->header;
  lampsToMsg(pipeline_.lamps(), *out);
  if (pipeline_.lastFrame().error_map)
  {
    // Lamps measured through E travel with their pixel frame (the map's ideal intrinsics).
    const CameraModel& c = pipeline_.pixelFrame();
    out->intrinsics = { c.pfx, c.pfy, c.pcx, c.pcy };
  }
  lamps_pub_.publish(out);
  if (params_.debug_report_image_address)
  {
    std_msgs::UInt64MultiArrayPtr a = boost::make_shared<std_msgs::UInt64MultiArray>();
    a->data = { image->header.stamp.toNSec(), reinterpret_cast<uint64_t>(image.get()),
                reinterpret_cast<uint64_t>(pipeline_.lastView().data), pipeline_.lastFrame().in_place ? 1u : 0u };
    address_pub_.publish(a);
  }
  const bool rect_wanted = rect_pub_.getNumSubscribers() > 0;
  if (rect_wanted || debug_wanted_)
    publishRectified(pipeline_.lastView(), *image, rect_wanted);
}

void VisionRos::publishRectified(const GrayView& view, const sensor_msgs::Image& image, bool publish)
{
  // Maps built once per lens: the error map of this size, else the frame's camera model.
  const ErrorMap* map = pipeline_.errorMapFor(view.width, view.height);
  if (map)
    rectifier_.build(*map);
  else
    rectifier_.build(pipeline_.pixelFrame());
  // A fresh message per frame: once published it belongs to the subscribers. ViSP writes the
  // rectified pixels straight into its data.
  sensor_msgs::ImagePtr out = boost::make_shared<sensor_msgs::Image>();
  out->header = image.header;
  out->encoding = sensor_msgs::image_encodings::MONO8;
  out->width = static_cast<uint32_t>(rectifier_.width());
  out->height = static_cast<uint32_t>(rectifier_.height());
  out->step = out->width;
  out->is_bigendian = 0;
  out->data.resize(static_cast<size_t>(out->step) * out->height);
  rectifier_.rectify(view, out->data.data());
  if (publish)
  {
    rect_pub_.publish(out);
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.rect_published;
  }
  if (debug_wanted_)
    publishDebug(*out);  // only reads the (now shared, const) message
}

void VisionRos::recordFrame(const sensor_msgs::Image& image, double us)
{
  const PipelineFrameStats& f = pipeline_.lastFrame();
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.processed;
  if (f.in_place)
    ++stats_.in_place;
  ++stats_.window_frames;
  stats_.window_time_sum_us += us;
  stats_.window_time_max_us = std::max(stats_.window_time_max_us, us);
  stats_.total_time_sum_us += us;
  stats_.detector = pipeline_.detector().lastStats();
  stats_.lamps_total += pipeline_.lamps().size();
  stats_.tracks_started += f.tracks_started;
  stats_.tracks_ended += f.tracks_ended;
  stats_.tracks_active = pipeline_.tracks().size();
  stats_.width = static_cast<int>(image.width);
  stats_.height = static_cast<int>(image.height);
  stats_.encoding = image.encoding;
  stats_.recovery_on = f.recovery_on;
  stats_.error_map = f.error_map;
}

void VisionRos::publishDebug(const sensor_msgs::Image& image)
{
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);

  // A fresh message per frame: once published it belongs to the subscribers.
  sensor_msgs::ImagePtr out = boost::make_shared<sensor_msgs::Image>();
  out->header = image.header;
  out->encoding = sensor_msgs::image_encodings::BGR8;
  out->width = static_cast<uint32_t>(w);
  out->height = static_cast<uint32_t>(h);
  out->step = static_cast<uint32_t>(3 * w);
  out->is_bigendian = 0;
  out->data.resize(static_cast<size_t>(out->step) * h);
  // cv::Mat has no const constructor; grey is only read (cvtColor's source).
  const cv::Mat grey(h, w, CV_8UC1, const_cast<uint8_t*>(image.data.data()), image.step);
  cv::Mat bgr(h, w, CV_8UC3, out->data.data(), out->step);
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);

  const double scale = std::max(0.35, w / 640.0);
  const std::vector<LampDetection>& lamps = pipeline_.lamps();
  const std::vector<LampShape>& shapes = pipeline_.currentShapes();
  for (size_t i = 0; i < lamps.size(); ++i)
  {
    const LampDetection& l = lamps[i];
    const cv::Scalar colour = l.recovered ? cv::Scalar(255, 0, 255) : l.partial ? cv::Scalar(0, 200, 255)
                                                                                  : cv::Scalar(0, 255, 0);
    const double len = l.length > 0.0 ? l.length : (shapes.empty() ? 0.0 : shapes.front().length_px);
    const double wid = l.width > 0.0 ? l.width : (shapes.empty() ? 0.0 : shapes.front().width_px);
    const cv::Point2f c(static_cast<float>(l.u), static_cast<float>(l.v));
    if (len > 0.0 && wid > 0.0)
    {
      cv::Point2f corners[4];
      cv::RotatedRect(c, cv::Size2f(static_cast<float>(len), static_cast<float>(wid)),
                      static_cast<float>(l.theta * 180.0 / M_PI))
          .points(corners);
      for (int k = 0; k < 4; ++k)
        cv::line(bgr, corners[k], corners[(k + 1) % 4], colour, 1, cv::LINE_AA);
    }
    const double half = 0.5 * std::max(len, 10.0);
    const cv::Point2f axis(static_cast<float>(half * std::cos(l.theta)), static_cast<float>(half * std::sin(l.theta)));
    cv::line(bgr, c - axis, c + axis, colour, 1, cv::LINE_AA);
    cv::circle(bgr, c, 3, cv::Scalar(0, 0, 255), -1, cv::LINE_AA);
    std::string label = l.track_id ? "#" + std::to_string(l.track_id) : "[" + std::to_string(i) + "]";
    if (l.recovered)
      label += " R";
    else if (l.partial)
      label += " P";
    cv::putText(bgr, label, c + cv::Point2f(5.0f, -5.0f), cv::FONT_HERSHEY_SIMPLEX, 0.5 * scale, colour, 1,
                cv::LINE_AA);
  }
  {
    std::lock_guard<std::mutex> lock(connect_mutex_);
    debug_pub_.publish(out);
  }
  std::lock_guard<std::mutex> lock(stats_mutex_);
  ++stats_.debug_published;
}

void VisionRos::diagTimerCb(const ros::TimerEvent&)
{
  updater_.force_update();
}

void VisionRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(stats_mutex_);
  uint64_t dropped = 0;
  for (uint64_t d : stats_.dropped)
    dropped += d;
  const uint64_t unmatched = stats_.received > stats_.matched ? stats_.received - stats_.matched : 0;
  if (stats_.processed == 0 && stats_.received == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no image received on " + image_topic_);
  else if (stats_.processed == 0 && stats_.matched == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "images arrive but none with a camera_info of the same stamp on " + info_topic_);
  else if (dropped > 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "frames dropped; last: " + stats_.last_drop_reason);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "processing");

  stat.add("Image topic", image_topic_);
  stat.add("Images received", stats_.received);
  stat.add("Images without camera_info (waiting or never matched)", unmatched);
  stat.add("Frames processed", stats_.processed);
  stat.add("Frames read in place (zero copy)", stats_.in_place);
  stat.add("Frames dropped", dropped);
  for (int c = 0; c < static_cast<int>(DropCause::Count_); ++c)
    stat.add(std::string("Dropped: ") + causeName(static_cast<DropCause>(c)), stats_.dropped[c]);
  stat.add("Last drop reason", stats_.last_drop_reason);
  stat.add("Drops announced on", dropped_pub_.getTopic());
  stat.add("Time went backwards (tf cleared)", stats_.time_jumps);
  stat.add("Resolution", std::to_string(stats_.width) + "x" + std::to_string(stats_.height));
  stat.add("Encoding", stats_.encoding);
  const double mean = stats_.window_frames ? stats_.window_time_sum_us / stats_.window_frames : 0.0;
  stat.add("Processing time mean (us)", mean);
  stat.add("Processing time max (us)", stats_.window_time_max_us);
  stat.add("Processing time mean since start (us)",
           stats_.processed ? stats_.total_time_sum_us / stats_.processed : 0.0);
  stat.add("Threshold used", stats_.detector.threshold_used);
  stat.add("Background (grey level)", stats_.detector.background);
  stat.add("Components", stats_.detector.components);
  stat.add("Rejected small (reflections)", stats_.detector.rejected_small);
  stat.add("Rejected large", stats_.detector.rejected_large);
  stat.add("Rejected shape (aspect, fill)", stats_.detector.rejected_shape);
  stat.add("Rejected duplicate (one lamp measured twice)", stats_.detector.rejected_duplicate);
  stat.add("Lamps (last frame)", stats_.detector.lamps);
  stat.add("Partial (last frame)", stats_.detector.partial);
  stat.add("Recovered (last frame)", stats_.detector.recovered);
  stat.add("Lamps total", stats_.lamps_total);
  stat.add("Tracks active", stats_.tracks_active);
  stat.add("Tracks started (lamp appeared)", stats_.tracks_started);
  stat.add("Tracks ended (lamp disappeared)", stats_.tracks_ended);
  stat.add("Debug image subscribed", debug_wanted_ ? "true" : "false");
  stat.add("Debug images published", stats_.debug_published);
  stat.add("Rectified images published (camera/image_rect)", stats_.rect_published);
  stat.add("Tracker predictions from odometry", stats_.odom_predictions);
  stat.add("Partial lamp recovery", stats_.recovery_on ? "on" : "off (no lamp shape)");
  std::string maps;
  for (const std::string& f : error_map_files_)
    maps += (maps.empty() ? "" : ", ") + f;
  stat.add("Error maps (~error_map_url)", maps.empty() ? "none" : maps);
  stat.add("Lens (last frame)", stats_.error_map ? "grid error map (lamps in its ideal frame)" : "camera_info");
  stats_.window_frames = 0;
  stats_.window_time_sum_us = 0.0;
  stats_.window_time_max_us = 0.0;
}

}  // namespace ceiling_lamp_nav
