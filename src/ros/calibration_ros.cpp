#include "ceiling_lamp_nav/ros/calibration_ros.h"

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"

#include <sensor_msgs/image_encodings.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

namespace
{

std::string slashed(const std::string& name)
{
  return (!name.empty() && name[0] == '/') ? name : "/" + name;
}

std::string sizeText(int width, int height)
{
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string residualText(const char* model, const ModelResiduals& r)
{
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << model << " rms " << r.rms << " px, max " << r.max << " px over "
    << r.nodes << " nodes";
  return s.str();
}

//! The board-plane position (camera optical frame, m) of pixel (u, v) for a pinhole of the
//! given intrinsics at depth z.
geometry_msgs::Point onBoard(double u, double v, double fx, double fy, double cx, double cy, double z)
{
  geometry_msgs::Point p;
  p.x = (u - cx) / fx * z;
  p.y = (v - cy) / fy * z;
  p.z = z;
  return p;
}

//! The pinhole focal length (px) the detection implies: the median distance between found
//! neighbouring nodes (px) times Z / S; 0 when no two neighbours were found.
double focalFromSpacing(const GridDetection& d, const GridSpec& spec)
{
  std::vector<double> steps;
  for (std::size_t i = 0; i < d.nodes.size(); ++i)
  {
    const GridNode& a = d.nodes[i];
    if (!a.found)
      continue;
    for (std::size_t j : { i + 1, i + static_cast<std::size_t>(spec.cols) })
    {
      if (j >= d.nodes.size() || !d.nodes[j].found || (j == i + 1 && a.col + 1 >= spec.cols))
        continue;
      steps.push_back(std::hypot(d.nodes[j].measured.x - a.measured.x, d.nodes[j].measured.y - a.measured.y));
    }
  }
  if (steps.empty())
    return 0.0;
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return steps[steps.size() / 2] * spec.distance / spec.spacing;
}

visualization_msgs::Marker listMarker(const std_msgs::Header& header, const char* ns, int type, double scale,
                                      float r, float g, float b)
{
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = ns;
  m.id = 0;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = scale;
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = 1.0f;
  return m;
}

bool sameNodes(const GridDetection& a, const GridDetection& b, double tolerance_px)
{
  if (a.nodes.size() != b.nodes.size())
    return false;
  for (std::size_t i = 0; i < a.nodes.size(); ++i)
  {
    const GridNode& p = a.nodes[i];
    const GridNode& q = b.nodes[i];
    if (p.found != q.found || (p.found && std::hypot(p.measured.x - q.measured.x, p.measured.y - q.measured.y) >
                                              tolerance_px))
      return false;
  }
  return true;
}

//! The ideal nodes of a frame the running calibration has not seen: the board pose fitted to its
//! nodes corrected through E, and the pinhole image of the grid in that pose.
void idealFromMap(const ErrorMap& map, const GridSpec& spec, GridDetection& detection)
{
  std::vector<Point2d> corrected;
  for (const GridNode& n : detection.nodes)
    if (n.found)
      corrected.push_back(map.rawToIdeal(n.measured.x, n.measured.y));
  const BoardPose pose = fitBoardPose(detection.nodes, corrected, spec, map.fx, map.cx, map.cy);
  for (GridNode& n : detection.nodes)
    n.ideal = n.found ? idealNode(spec, pose, map.fx, map.cx, map.cy, n.row, n.col) : n.measured;
}

}  // namespace

std::string CalibrationNodeParams::validate() const
{
  std::vector<std::string> problems;
  const std::string grid_problem = grid.validate();
  if (!grid_problem.empty())
    problems.push_back("~rows/~cols/~spacing/~distance: " + grid_problem);
  if (max_images < 1)
    problems.push_back("~max_images " + std::to_string(max_images) + " must be at least 1");
  if (min_nodes < 4)
    problems.push_back("~min_nodes " + std::to_string(min_nodes) + " must be at least 4");
  if (!(detect_rate > 0.0) || !std::isfinite(detect_rate))
    problems.push_back("~detect_rate must be a positive number of Hz");
  if (!(calibrate_period >= 0.0) || !std::isfinite(calibrate_period))
    problems.push_back("~calibrate_period must be >= 0 s");
  if (!(arrow_scale > 0.0) || !std::isfinite(arrow_scale))
    problems.push_back("~arrow_scale must be positive");
  if (!(diagnostic_period > 0.0))
    problems.push_back("~diagnostic_period must be positive (s)");
  std::string all;
  for (const std::string& p : problems)
    all += (all.empty() ? "" : "; ") + p;
  return all;
}

std::string expandSizePattern(const std::string& pattern, int width, int height)
{
  std::string out = pattern;
  const std::string key = "{size}";
  for (std::size_t at = out.find(key); at != std::string::npos; at = out.find(key, at))
  {
    const std::string size = sizeText(width, height);
    out.replace(at, key.size(), size);
    at += size.size();
  }
  return out;
}

CalibrationRos::CalibrationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), it_(nh), updater_(nh, pnh, slashed(name))
{
  readParams();
  options_.min_nodes = params_.min_nodes;
  // The running calibration shows residuals of E and plumb_bob; ViSP's model is fitted for the
  // files only (at save).
  running_options_ = options_;
  running_options_.visp = false;

  nodes_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("calibration/nodes", 2);
  status_pub_ = nh_.advertise<std_msgs::String>("calibration/status", 10, true);
  image_pub_ = it_.advertise("calibration/image", 1);
  // calibrate/save calibrates (up to seconds with many views): on its own queue and thread, so
  // that it never holds one of the manager's threads that the other nodelets' callbacks need.
  ros::NodeHandle save_nh(nh_);
  save_nh.setCallbackQueue(&save_queue_);
  save_srv_ = save_nh.advertiseService("calibrate/save", &CalibrationRos::saveCb, this);
  save_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &save_queue_);
  save_spinner_->start();

  updater_.setHardwareID("none");
  updater_.add("Grid calibration", this, &CalibrationRos::diagnose);
  diag_timer_ = nh_.createTimer(ros::Duration(params_.diagnostic_period),
                                [this](const ros::TimerEvent&) { updater_.force_update(); });

  worker_ = std::thread([this] { workerLoop(); });
  image_topic_ = nh_.resolveName("camera/image_raw");
  // Queue 1: a calibration wants the newest frame, never a backlog.
  image_sub_ = it_.subscribe("camera/image_raw", 1, &CalibrationRos::imageCb, this);
  ROS_INFO_STREAM("[" << name_ << "] grid " << params_.grid.rows << " x " << params_.grid.cols << " lines, "
                      << params_.grid.spacing << " m apart at " << params_.grid.distance << " m; frames from "
                      << image_topic_ << " at most " << params_.detect_rate << " Hz; save with "
                      << save_srv_.getService());
}

CalibrationRos::~CalibrationRos()
{
  image_sub_.shutdown();
  save_srv_.shutdown();
  if (save_spinner_)
    save_spinner_->stop();
  diag_timer_.stop();
  {
    std::lock_guard<std::mutex> lock(slot_mutex_);
    stop_ = true;
  }
  slot_cv_.notify_all();
  if (worker_.joinable())
    worker_.join();
}

void CalibrationRos::readParams()
{
  CalibrationNodeParams& p = params_;
  p.grid.rows = pnh_.param("rows", p.grid.rows);
  p.grid.cols = pnh_.param("cols", p.grid.cols);
  p.grid.spacing = pnh_.param("spacing", p.grid.spacing);
  p.grid.distance = pnh_.param("distance", p.grid.distance);
  p.max_images = pnh_.param("max_images", p.max_images);
  p.min_nodes = pnh_.param("min_nodes", p.min_nodes);
  p.detect_rate = pnh_.param("detect_rate", p.detect_rate);
  p.calibrate_period = pnh_.param("calibrate_period", p.calibrate_period);
  p.arrow_scale = pnh_.param("arrow_scale", p.arrow_scale);
  p.error_map_path = pnh_.param("error_map_path", p.error_map_path);
  p.plumb_bob_path = pnh_.param("plumb_bob_path", p.plumb_bob_path);
  p.visp_camera_path = pnh_.param("visp_camera_path", p.visp_camera_path);
  p.diagnostic_period = pnh_.param("diagnostic_period", p.diagnostic_period);
  const std::string problem = p.validate();
  if (!problem.empty())
    throw std::runtime_error(problem);
}

bool CalibrationRos::toGrey(const sensor_msgs::Image& image, cv::Mat& grey)
{
  const auto format = parseEncoding(image.encoding);
  std::string problem;
  if (!format)
    problem = "encoding '" + image.encoding + "' is not supported (expected " + supportedEncodings() + ")";
  else
    problem = checkImageMsg(image, *format);
  if (!problem.empty())
  {
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": " << problem << "; frame dropped");
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.dropped;
    stats_.last_drop = problem;
    return false;
  }
  // The worker outlives the message: one luminance copy per frame handed over (at detect_rate).
  grey.create(static_cast<int>(image.height), static_cast<int>(image.width), CV_8UC1);
  extractLuminance(*format, image.data.data(), grey.cols, grey.rows, image.step, grey.data, grey.step);
  return true;
}

void CalibrationRos::imageCb(const sensor_msgs::ImageConstPtr& image)
{
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.received;
  }
  const ros::WallTime now = ros::WallTime::now();
  {
    std::lock_guard<std::mutex> lock(slot_mutex_);
    if (busy_ || slot_ || (now - last_handed_).toSec() < 1.0 / params_.detect_rate)
    {
      std::lock_guard<std::mutex> stats_lock(stats_mutex_);
      ++stats_.skipped;
      return;
    }
  }
  Frame frame;
  frame.header = image->header;
  if (!toGrey(*image, frame.grey))
    return;
  {
    std::lock_guard<std::mutex> lock(slot_mutex_);
    slot_ = std::move(frame);
    last_handed_ = now;
  }
  slot_cv_.notify_one();
}

void CalibrationRos::workerLoop()
{
  while (true)
  {
    Frame frame;
    {
      std::unique_lock<std::mutex> lock(slot_mutex_);
      slot_cv_.wait(lock, [this] { return stop_ || slot_.has_value(); });
      if (stop_)
        return;
      frame = std::move(*slot_);
      slot_.reset();
      busy_ = true;
    }
    try
    {
      process(frame);
    }
    catch (const std::exception& e)
    {
      ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": grid detection failed: " << e.what());
      std::lock_guard<std::mutex> lock(stats_mutex_);
      stats_.last_problem = e.what();
    }
    std::lock_guard<std::mutex> lock(slot_mutex_);
    busy_ = false;
  }
}

void CalibrationRos::process(const Frame& frame)
{
  const Size size(frame.grey.cols, frame.grey.rows);
  const ros::WallTime t0 = ros::WallTime::now();
  GridDetection detection = detectGrid(frame.grey, params_.grid);
  const double detect_ms = (ros::WallTime::now() - t0).toSec() * 1e3;
  std::string not_kept;
  if (!detection.problem.empty())
    not_kept = detection.problem;
  else if (detection.foundCount() < params_.min_nodes)
    not_kept = std::to_string(detection.foundCount()) + " nodes found, fewer than ~min_nodes " +
               std::to_string(params_.min_nodes);
  const bool kept = not_kept.empty() && keepView(detection, &not_kept);
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    ++stats_.detected;
    stats_.detect_ms_last = detect_ms;
    stats_.detect_ms_sum += detect_ms;
    stats_.last_found = detection.foundCount();
    stats_.last_total = static_cast<int>(detection.nodes.size());
    stats_.last_problem = not_kept;
    if (kept)
      ++stats_.kept;
  }
  if (!detection.problem.empty())
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << image_topic_ << ": " << detection.problem);

  // Error vectors: the running calibration's own for the view it has just included; else against
  // the ideal grid fitted to the nodes corrected through the running E; else none yet.
  const std::optional<GridCalibration> running = runningCalibration(size, kept);
  std::optional<PinholeIntrinsics> ideal;
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    const auto r = running_.find(size);
    if (r != running_.end())
    {
      const ErrorMap& map = r->second.error_map;
      ideal = PinholeIntrinsics{ map.fx, map.fy, map.cx, map.cy };
      if (running && !running->detections.empty())
        detection = running->detections.back();
      else
        idealFromMap(map, params_.grid, detection);
    }
    else
    {
      for (GridNode& n : detection.nodes)
        n.ideal = n.measured;
    }
  }
  publishNodes(frame.header, detection, ideal ? &*ideal : nullptr);
  publishImage(frame.header, frame.grey, detection);
  publishStatus(detection, size);
}

bool CalibrationRos::keepView(const GridDetection& detection, std::string* why)
{
  std::lock_guard<std::mutex> lock(views_mutex_);
  std::vector<View>& views = views_[Size(detection.width, detection.height)];
  const int found = detection.foundCount();
  // The same picture again (image files looping, a frozen camera) adds nothing: every node
  // within 1e-3 px of a kept view's (sensor noise alone moves sub-pixel nodes far more).
  for (const View& v : views)
    if (sameNodes(v.detection, detection, 1e-3))
    {
      *why = "not kept: the same picture as a kept view";
      return false;
    }
  View view{ detection, found, ++view_seq_ };
  if (static_cast<int>(views.size()) < params_.max_images)
  {
    views.push_back(view);
    return true;
  }
  // Full: the new view replaces the poorest kept one (the oldest among equals) unless poorer.
  auto poorest = std::min_element(views.begin(), views.end(), [](const View& a, const View& b) {
    return a.found != b.found ? a.found < b.found : a.seq < b.seq;
  });
  if (found < poorest->found)
  {
    *why = "not kept: fewer nodes than every kept view (~max_images reached)";
    return false;
  }
  *poorest = view;
  return true;
}

std::optional<GridCalibration> CalibrationRos::runningCalibration(const Size& size, bool kept)
{
  std::vector<GridDetection> detections;
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    const auto t = running_time_.find(size);
    const bool due = t == running_time_.end() || (ros::WallTime::now() - t->second).toSec() >= params_.calibrate_period;
    const std::vector<View>& views = views_[size];
    if (!kept || !due || views.empty())
      return std::nullopt;
    // The newest view last, so that detections.back() is the frame just processed.
    std::vector<const View*> order;
    for (const View& v : views)
      order.push_back(&v);
    std::sort(order.begin(), order.end(), [](const View* a, const View* b) { return a->seq < b->seq; });
    for (const View* v : order)
      detections.push_back(v->detection);
  }
  const ros::WallTime t0 = ros::WallTime::now();
  // From the nodes found when the views were kept: no image is searched twice.
  GridCalibration calibration = calibrateDetections(detections, params_.grid, running_options_);
  const double calibrate_ms = (ros::WallTime::now() - t0).toSec() * 1e3;
  std::lock_guard<std::mutex> lock(views_mutex_);
  running_time_[size] = ros::WallTime::now();
  {
    std::lock_guard<std::mutex> stats_lock(stats_mutex_);
    stats_.calibrate_ms_last = calibrate_ms;
  }
  if (!calibration.problem.empty())
  {
    std::lock_guard<std::mutex> stats_lock(stats_mutex_);
    stats_.last_problem = "running calibration: " + calibration.problem;
    return std::nullopt;
  }
  {
    std::lock_guard<std::mutex> stats_lock(stats_mutex_);
    stats_.e_residuals = calibration.error_map_residuals;
    stats_.plumb_residuals = calibration.plumb_bob_residuals;
    stats_.residual_views = static_cast<int>(detections.size());
  }
  running_[size] = calibration;
  return calibration;
}

void CalibrationRos::publishNodes(const std_msgs::Header& header, const GridDetection& detection,
                                  const PinholeIntrinsics* ideal)
{
  if (nodes_pub_.getNumSubscribers() == 0)
    return;
  const GridSpec& spec = params_.grid;
  // The board plane through the running calibration's ideal intrinsics, else a pinhole whose
  // focal length the node spacing implies, centred on the image.
  double fx = ideal ? ideal->fx : focalFromSpacing(detection, spec);
  double fy = ideal ? ideal->fy : fx;
  const double cx = ideal ? ideal->cx : 0.5 * (detection.width - 1);
  const double cy = ideal ? ideal->cy : 0.5 * (detection.height - 1);
  visualization_msgs::MarkerArrayPtr out = boost::make_shared<visualization_msgs::MarkerArray>();
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out->markers.push_back(clear);
  if (fx > 0.0 && fy > 0.0)
  {
    const double dot = 0.2 * spec.spacing;
    auto measured = listMarker(header, "measured", visualization_msgs::Marker::SPHERE_LIST, dot, 0.1f, 0.9f, 0.1f);
    auto ideals = listMarker(header, "ideal", visualization_msgs::Marker::CUBE_LIST, 0.6 * dot, 0.2f, 0.4f, 1.0f);
    auto errors = listMarker(header, "error", visualization_msgs::Marker::LINE_LIST, 0.3 * dot, 1.0f, 0.2f, 0.1f);
    for (const GridNode& n : detection.nodes)
    {
      if (!n.found)
        continue;
      measured.points.push_back(onBoard(n.measured.x, n.measured.y, fx, fy, cx, cy, spec.distance));
      if (!ideal)
        continue;
      const Point2d e = n.error();
      ideals.points.push_back(onBoard(n.ideal.x, n.ideal.y, fx, fy, cx, cy, spec.distance));
      // As drawCalibration draws it: from the measured node toward its ideal place, magnified.
      errors.points.push_back(measured.points.back());
      errors.points.push_back(onBoard(n.measured.x - params_.arrow_scale * e.x,
                                      n.measured.y - params_.arrow_scale * e.y, fx, fy, cx, cy, spec.distance));
    }
    for (auto* m : { &measured, &ideals, &errors })
      if (!m->points.empty())
        out->markers.push_back(*m);
  }
  nodes_pub_.publish(out);
}

void CalibrationRos::publishImage(const std_msgs::Header& header, const cv::Mat& grey, const GridDetection& detection)
{
  if (image_pub_.getNumSubscribers() == 0)
    return;
  const cv::Mat picture = drawCalibration(grey, detection, params_.arrow_scale);
  sensor_msgs::ImagePtr out = boost::make_shared<sensor_msgs::Image>();
  out->header = header;
  out->encoding = picture.channels() == 3 ? sensor_msgs::image_encodings::BGR8 : sensor_msgs::image_encodings::MONO8;
  out->width = static_cast<uint32_t>(picture.cols);
  out->height = static_cast<uint32_t>(picture.rows);
  out->step = static_cast<uint32_t>(picture.cols * picture.elemSize());
  out->is_bigendian = 0;
  out->data.resize(static_cast<std::size_t>(out->step) * out->height);
  cv::Mat into(picture.rows, picture.cols, picture.type(), out->data.data(), out->step);
  picture.copyTo(into);
  image_pub_.publish(out);
}

void CalibrationRos::publishStatus(const GridDetection& detection, const Size& size)
{
  std::ostringstream s;
  s << sizeText(size.first, size.second) << ": " << detection.foundCount() << "/" << detection.nodes.size()
    << " nodes";
  if (!detection.problem.empty())
    s << " (" << detection.problem << ")";
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    s << "; " << views_[size].size() << "/" << params_.max_images << " views kept";
  }
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    if (stats_.e_residuals && stats_.plumb_residuals)
      s << "; running calibration of " << stats_.residual_views << " views: "
        << residualText("E", *stats_.e_residuals) << "; " << residualText("plumb_bob", *stats_.plumb_residuals);
  }
  std_msgs::StringPtr msg = boost::make_shared<std_msgs::String>();
  msg->data = s.str();
  status_pub_.publish(msg);
}

bool CalibrationRos::saveCb(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
{
  const auto [ok, message] = save();
  res.success = ok;
  res.message = message;
  if (ok)
    ROS_INFO_STREAM("[" << name_ << "] " << save_srv_.getService() << ": " << message);
  else
    ROS_ERROR_STREAM("[" << name_ << "] " << save_srv_.getService() << " failed: " << message);
  return true;
}

std::pair<bool, std::string> CalibrationRos::save()
{
  std::lock_guard<std::mutex> save_lock(save_mutex_);
  // The output paths are read again at each save: `rosparam set` redirects the next one.
  OutputPaths patterns;
  patterns.error_map = pnh_.param("error_map_path", params_.error_map_path);
  patterns.plumb_bob = pnh_.param("plumb_bob_path", params_.plumb_bob_path);
  patterns.visp = pnh_.param("visp_camera_path", params_.visp_camera_path);
  std::map<Size, std::vector<GridDetection>> detections;
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    for (const auto& [size, views] : views_)
      for (const View& v : views)
        detections[size].push_back(v.detection);
  }
  bool ok = true;
  std::string message;
  if (detections.empty())
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    std::ostringstream s;
    s << "no view of the grid kept yet: " << stats_.received << " frames received on " << image_topic_ << ", "
      << stats_.detected << " searched for the " << params_.grid.rows << " x " << params_.grid.cols << " grid";
    if (stats_.detected > 0)
      s << "; last: " << stats_.last_found << "/" << stats_.last_total << " nodes"
        << (stats_.last_problem.empty() ? "" : " (" + stats_.last_problem + ")");
    ok = false;
    message = s.str();
  }
  for (const auto& [size, views] : detections)
  {
    bool size_ok = true;
    const std::string part = saveSize(size, views, patterns, &size_ok);
    message += (message.empty() ? "" : "; ") + part;
    ok = ok && size_ok;
  }
  std::lock_guard<std::mutex> lock(stats_mutex_);
  stats_.last_save = message;
  stats_.last_save_ok = ok;
  return { ok, message };
}

std::string CalibrationRos::pathFor(const std::string& configured, const char* default_name, const Size& size,
                                    bool* ok, std::string* problem) const
{
  if (!configured.empty())
  {
    if (configured.find("{size}") == std::string::npos && views_.size() > 1)
    {
      *ok = false;
      *problem = "'" + configured + "' has no {size} but views of several resolutions are kept";
      return "";
    }
    return expandSizePattern(configured, size.first, size.second);
  }
  // The default place: $ROS_HOME (else ~/.ros), created when missing.
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  const std::filesystem::path dir =
      std::filesystem::path(ros_home ? ros_home : std::string(home ? home : ".") + "/.ros") / "ceiling_lamp_nav";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
  {
    *ok = false;
    *problem = "cannot create " + dir.string() + ": " + ec.message();
    return "";
  }
  return (dir / expandSizePattern(default_name, size.first, size.second)).string();
}

std::string CalibrationRos::saveSize(const Size& size, const std::vector<GridDetection>& views,
                                     const OutputPaths& patterns, bool* ok)
{
  const std::string where = sizeText(size.first, size.second);
  const GridCalibration calibration = calibrateDetections(views, params_.grid, options_);
  if (!calibration.problem.empty())
  {
    *ok = false;
    return where + ": calibration from " + std::to_string(views.size()) + " views failed: " + calibration.problem;
  }
  std::string problem;
  OutputPaths paths;
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    paths.error_map = pathFor(patterns.error_map, "error_map_{size}.yaml", size, ok, &problem);
    if (*ok)
      paths.plumb_bob = pathFor(patterns.plumb_bob, "camera_plumb_bob_{size}.yaml", size, ok, &problem);
    if (*ok)
      paths.visp = pathFor(patterns.visp, "camera_visp_{size}.xml", size, ok, &problem);
  }
  if (!*ok)
    return where + ": ~error_map_path/~plumb_bob_path/~visp_camera_path: " + problem;
  std::vector<std::string> written;
  // Each file in turn; the first that cannot be written ends the save, naming its parameter.
  auto write = [&](const char* param, const std::string& path, const std::function<void()>& save) {
    try
    {
      save();
      written.push_back(path);
      return true;
    }
    catch (const std::exception& e)
    {
      *ok = false;
      problem = std::string("not written to ") + param + " '" + path + "': " + e.what();
      return false;
    }
  };
  const bool all = write("~error_map_path", paths.error_map, [&] { saveErrorMap(calibration.error_map, paths.error_map); }) &&
                   write("~plumb_bob_path", paths.plumb_bob,
                         [&] { savePlumbBobYaml(calibration.plumb_bob, "camera", paths.plumb_bob); }) &&
                   (!calibration.visp.problem.empty() ||
                    write("~visp_camera_path", paths.visp, [&] {
                      // vpXmlParserCamera refuses to add a camera the file already holds: a save
                      // replaces the file, as the other two are replaced.
                      std::error_code ec;
                      std::filesystem::remove(paths.visp, ec);
                      saveVispCameraXml(calibration.visp, size.first, size.second, "camera", paths.visp);
                    }));
  if (!all)
  {
    std::string done;
    for (const std::string& w : written)
      done += " " + w;
    return where + ": " + problem + (done.empty() ? "" : " (written:" + done + ")");
  }
  std::ostringstream s;
  s << where << " from " << views.size() << " views: error map " << paths.error_map << " ("
    << residualText("E", calibration.error_map_residuals) << "; ideal fx " << std::fixed << std::setprecision(2)
    << calibration.error_map.fx << " fy " << calibration.error_map.fy << " cx " << calibration.error_map.cx << " cy "
    << calibration.error_map.cy << " px), plumb_bob " << paths.plumb_bob << " ("
    << residualText("plumb_bob", calibration.plumb_bob_residuals) << ")";
  if (calibration.visp.problem.empty())
    s << ", ViSP " << paths.visp << " (rms " << std::setprecision(3) << calibration.visp.rms << " px)";
  else
    s << ", no ViSP file (" << calibration.visp.problem << ")";
  {
    std::lock_guard<std::mutex> lock(stats_mutex_);
    stats_.e_residuals = calibration.error_map_residuals;
    stats_.plumb_residuals = calibration.plumb_bob_residuals;
    stats_.residual_views = static_cast<int>(views.size());
  }
  return s.str();
}

void CalibrationRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::size_t views = 0;
  {
    std::lock_guard<std::mutex> lock(views_mutex_);
    for (const auto& kv : views_)
      views += kv.second.size();
  }
  std::lock_guard<std::mutex> lock(stats_mutex_);
  if (stats_.received == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no image received on " + image_topic_);
  else if (views == 0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN,
                 "no view of the grid kept yet" + (stats_.last_problem.empty() ? "" : ": " + stats_.last_problem));
  else if (!stats_.last_save.empty() && !stats_.last_save_ok)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "last save failed: " + stats_.last_save);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, std::to_string(views) + " views kept");
  stat.add("Image topic", image_topic_);
  stat.add("Grid", std::to_string(params_.grid.rows) + " x " + std::to_string(params_.grid.cols) + " lines");
  stat.add("Frames received", stats_.received);
  stat.add("Frames searched for the grid", stats_.detected);
  stat.add("Frames skipped (detect_rate, worker busy)", stats_.skipped);
  stat.add("Frames dropped", stats_.dropped);
  stat.add("Last drop reason", stats_.last_drop);
  stat.add("Nodes found (last frame)", std::to_string(stats_.last_found) + "/" + std::to_string(stats_.last_total));
  stat.add("Last problem", stats_.last_problem);
  stat.add("Grid detection time last (ms)", stats_.detect_ms_last);
  stat.add("Grid detection time mean (ms)", stats_.detected ? stats_.detect_ms_sum / stats_.detected : 0.0);
  stat.add("Running calibration time last (ms)", stats_.calibrate_ms_last);
  stat.add("Views kept (all resolutions)", views);
  stat.add("Views kept since start", stats_.kept);
  stat.add("E residuals", stats_.e_residuals ? residualText("E", *stats_.e_residuals) : "none yet");
  stat.add("plumb_bob residuals",
           stats_.plumb_residuals ? residualText("plumb_bob", *stats_.plumb_residuals) : "none yet");
  stat.add("Last save", stats_.last_save);
}

}  // namespace ceiling_lamp_nav
