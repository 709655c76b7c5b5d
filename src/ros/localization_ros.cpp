#include "ceiling_lamp_nav/ros/localization_ros.h"

#include "ceiling_lamp_nav/GraphPosition.h"
#include "ceiling_lamp_nav/LocalizationStatus.h"
#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/ros/map_markers.h"

#include <geometry_msgs/TransformStamped.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>

#include <boost/make_shared.hpp>

#include <cmath>
#include <sstream>

namespace ceiling_lamp_nav
{

namespace
{
template <typename T>
void param(const ros::NodeHandle& pnh, const std::string& name, T& value)
{
  pnh.param(name, value, value);
}

Pose2d poseFromMsg(const geometry_msgs::Pose& p)
{
  return Pose2d{ p.position.x, p.position.y, tf2::getYaw(p.orientation) };
}

void poseToMsg(const Pose2d& p, geometry_msgs::Pose& m)
{
  m.position.x = p.x;
  m.position.y = p.y;
  m.position.z = 0.0;
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, p.yaw);
  m.orientation.x = q.x();
  m.orientation.y = q.y();
  m.orientation.z = q.z();
  m.orientation.w = q.w();
}
}  // namespace

LocalizationRos::LocalizationRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), tf_buffer_(ros::Duration(30.0))
{
  readParams();
  for (const auto& e : LampLocalizer::validate(params_))
    errors_.push_back(pnh_.getNamespace() + ": parameter " + e);
  if (!parseCorrectionMode(pnh_.param<std::string>("mode", "filter"), &params_.mode))
    errors_.push_back(pnh_.getNamespace() + ": parameter mode: must be 'filter' or 'reset', got '" +
                      pnh_.param<std::string>("mode", "") + "'");
  if (odom_source_ != "topic" && odom_source_ != "tf")
    errors_.push_back(pnh_.getNamespace() + ": parameter odom_source: must be 'topic' or 'tf', got '" + odom_source_ +
                      "'");
  if (!(transform_tolerance_ >= 0.0))
    errors_.push_back(pnh_.getNamespace() + ": parameter transform_tolerance: must be >= 0");

  if (map_file_.empty())
    errors_.push_back(pnh_.getNamespace() + ": parameter map_file is empty; give the map (maps/*.yaml)");
  else
  {
    MapLoadResult loaded = loadMap(map_file_);
    for (const auto& e : loaded.errors)
      errors_.push_back(e);
    if (loaded.ok())
    {
      for (const auto& w : loaded.warnings)
        ROS_WARN_STREAM("[" << name_ << "] " << w);
      std::vector<double> start_pose;
      const bool explicit_pose = pnh_.getParam("start_pose", start_pose);
      const std::string bad = explicit_pose ? "" : requireYaw(*loaded.map, start_node_, "start_node");
      if (explicit_pose)
      {
        if (start_pose.size() != 3 || !std::isfinite(start_pose[0]) || !std::isfinite(start_pose[1]) ||
            !std::isfinite(start_pose[2]))
          errors_.push_back(pnh_.getNamespace() + ": parameter start_pose: must be [x, y, yaw] (m, m, rad), finite");
        else
        {
          start_pose_ = Pose2d{ start_pose[0], start_pose[1], start_pose[2] };
          start_node_ = "(start_pose)";
        }
      }
      else if (!bad.empty())
        errors_.push_back(bad + " (parameter " + pnh_.resolveName("start_node") + ")");
      else
      {
        const MapNode* n = loaded.map->node(start_node_);
        start_pose_ = Pose2d{ n->x, n->y, *n->yaw };
      }
      queries_ = std::make_unique<MapQueries>(std::move(*loaded.map));
    }
  }
  if (!errors_.empty())
    return;  // the nodelet logs every problem (NODELET_FATAL) and nothing is subscribed
  localizer_ = std::make_unique<LampLocalizer>(*queries_, params_);
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);

  lamps_pub_ = nh_.advertise<ceiling_lamp_nav::LampArray>("lamps", 10);
  pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("localization/pose", 10);
  graph_pub_ = nh_.advertise<ceiling_lamp_nav::GraphPosition>("localization/graph_position", 10);
  status_pub_ = nh_.advertise<ceiling_lamp_nav::LocalizationStatus>("localization/status", 10);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("localization/markers", 1, true);
  publishMarkers({}, ros::Time(0), true);

  diagnostics_ = std::make_unique<diagnostic_updater::Updater>(nh_, pnh_);
  diagnostics_->setHardwareID("none");
  diagnostics_->add("localization", this, &LocalizationRos::diagnose);

  info_sub_ = nh_.subscribe("camera/camera_info", 20, &LocalizationRos::cameraInfoCb, this);
  if (odom_source_ == "topic")
    odom_sub_ = nh_.subscribe("odom", 200, &LocalizationRos::odomCb, this);
  lamps_sub_ = nh_.subscribe("vision/lamps", 20, &LocalizationRos::lampsCb, this);
  initialpose_sub_ = nh_.subscribe("initialpose", 2, &LocalizationRos::initialPoseCb, this);
  timer_ = nh_.createTimer(ros::Duration(0.05), &LocalizationRos::timerCb, this);
  diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_->update(); });
  ROS_INFO_STREAM("[" << name_ << "] map " << map_file_ << ": " << queries_->map().lamps.size() << " lamps, "
                      << queries_->map().nodes.size() << " nodes; start at " << start_node_ << " (" << start_pose_.x
                      << ", " << start_pose_.y << ", " << start_pose_.yaw << "), mode "
                      << (params_.mode == CorrectionMode::Filter ? "filter" : "reset") << ", odometry from "
                      << odom_source_);
}

LocalizationRos::~LocalizationRos() = default;

void LocalizationRos::readParams()
{
  map_file_ = pnh_.param<std::string>("map_file", "");
  start_node_ = pnh_.param<std::string>("start_node", "home");
  map_frame_ = pnh_.param<std::string>("map_frame", "map");
  odom_frame_ = pnh_.param<std::string>("odom_frame", "odom");
  base_frame_ = pnh_.param<std::string>("base_frame", "base_link");
  odom_source_ = pnh_.param<std::string>("odom_source", "topic");
  param(pnh_, "transform_tolerance", transform_tolerance_);
  param(pnh_, "publish_tf", publish_tf_);
  param(pnh_, "node_radius", node_radius_);
  param(pnh_, "markers_min_period", markers_min_period_);
  param(pnh_, "odom_wait", odom_wait_);
  param(pnh_, "initial_sigma_xy", initial_sigma_xy_);
  param(pnh_, "initial_sigma_yaw", initial_sigma_yaw_);

  LocalizerParams& p = params_;
  param(pnh_, "odom_sigma_along_per_sqrt_m", p.odom_sigma_along_per_sqrt_m);
  param(pnh_, "odom_sigma_cross_per_sqrt_m", p.odom_sigma_cross_per_sqrt_m);
  param(pnh_, "odom_sigma_yaw_per_sqrt_m", p.odom_sigma_yaw_per_sqrt_m);
  param(pnh_, "odom_sigma_yaw_per_sqrt_rad", p.odom_sigma_yaw_per_sqrt_rad);
  param(pnh_, "odom_sigma_xy_per_sqrt_s", p.odom_sigma_xy_per_sqrt_s);
  param(pnh_, "odom_max_extrapolation", p.odom_max_extrapolation);
  param(pnh_, "estimate_odometry_bias", p.estimate_odometry_bias);
  param(pnh_, "bias_yaw_per_m_sigma", p.bias_yaw_per_m_sigma);
  param(pnh_, "bias_scale_sigma", p.bias_scale_sigma);
  param(pnh_, "bias_rot_scale_sigma", p.bias_rot_scale_sigma);
  param(pnh_, "bias_yaw_per_m_walk", p.bias_yaw_per_m_walk);
  param(pnh_, "bias_scale_walk", p.bias_scale_walk);
  param(pnh_, "bias_rot_scale_walk", p.bias_rot_scale_walk);
  param(pnh_, "gate_probability", p.gate_probability);
  param(pnh_, "reacquire_gate_probability", p.reacquire_gate_probability);
  param(pnh_, "candidate_radius", p.candidate_radius);
  param(pnh_, "shape_tolerance", p.shape_tolerance);
  param(pnh_, "shape_tolerance_px", p.shape_tolerance_px);
  param(pnh_, "min_axis_ratio", p.min_axis_ratio);
  param(pnh_, "track_timeout", p.track_timeout);
  param(pnh_, "use_partial_unrecovered", p.use_partial_unrecovered);
  param(pnh_, "min_reliability", p.min_reliability);
  param(pnh_, "iterations", p.iterations);
  param(pnh_, "pose_floor_sigma_xy", p.pose_floor_sigma_xy);
  param(pnh_, "pose_floor_sigma_yaw", p.pose_floor_sigma_yaw);
  param(pnh_, "reset_reliability", p.reset_reliability);
  param(pnh_, "image_margin", p.image_margin);
  param(pnh_, "degraded_distance", p.degraded_distance);
  param(pnh_, "lost_distance", p.lost_distance);
  param(pnh_, "degraded_time", p.degraded_time);
  param(pnh_, "degraded_gate_failures", p.degraded_gate_failures);
  param(pnh_, "lost_gate_failures", p.lost_gate_failures);
  param(pnh_, "degraded_sigma", p.degraded_sigma);
  param(pnh_, "lost_sigma", p.lost_sigma);
  param(pnh_, "lost_inflate_sigma_xy", p.lost_inflate_sigma_xy);
  param(pnh_, "lost_inflate_sigma_yaw", p.lost_inflate_sigma_yaw);
  param(pnh_, "history", p.history);
  param(pnh_, "default_pixel_sigma", p.noise.default_pixel_sigma);
  param(pnh_, "default_theta_sigma", p.noise.default_theta_sigma);
  param(pnh_, "min_pixel_sigma", p.noise.min_pixel_sigma);
  param(pnh_, "min_theta_sigma", p.noise.min_theta_sigma);
  param(pnh_, "height_sigma", p.noise.height_sigma);
  param(pnh_, "tilt_sigma", p.noise.tilt_sigma);
  param(pnh_, "lamp_position_sigma", p.noise.lamp_position_sigma);
  param(pnh_, "lamp_yaw_sigma", p.noise.lamp_yaw_sigma);
  param(pnh_, "recovered_sigma_scale", p.noise.recovered_sigma_scale);
  param(pnh_, "partial_sigma_scale", p.noise.partial_sigma_scale);
  param(pnh_, "reliability_floor", p.noise.min_reliability);
}

void LocalizationRos::ensureInitialized(double t)
{
  if (started_)
    return;
  // The robot stands at the start node when its odometry begins.
  const Eigen::Matrix3d P0 =
      Eigen::Vector3d(initial_sigma_xy_ * initial_sigma_xy_, initial_sigma_xy_ * initial_sigma_xy_,
                      initial_sigma_yaw_ * initial_sigma_yaw_)
          .asDiagonal();
  localizer_->initialize(t, start_pose_, P0);
  started_ = true;
}

void LocalizationRos::odomCb(const nav_msgs::OdometryConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const double t = msg->header.stamp.toSec();
  ensureInitialized(t);
  if (!localizer_->addOdometry(t, poseFromMsg(msg->pose.pose)))
  {
    ++odom_refused_;
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << nh_.resolveName("odom") << ": odometry stamped "
                                      << msg->header.stamp << " is older than the last one; ignored (bag looped or "
                                         "clock jumped back? restart the node)");
  }
  processPending(false);
}

void LocalizationRos::addOdomFromTf(const ros::Time& stamp)
{
  if (stamp.toSec() <= last_odom_from_tf_)
    return;
  try
  {
    const auto tf = tf_buffer_.lookupTransform(odom_frame_, base_frame_, stamp);
    const Pose2d p{ tf.transform.translation.x, tf.transform.translation.y, tf2::getYaw(tf.transform.rotation) };
    ensureInitialized(stamp.toSec());
    if (localizer_->addOdometry(stamp.toSec(), p))
      last_odom_from_tf_ = stamp.toSec();
  }
  catch (const tf2::TransformException&)
  {
    // not there yet: the image waits (timerCb retries)
  }
}

void LocalizationRos::cameraInfoCb(const sensor_msgs::CameraInfoConstPtr& msg)
{
  std::string error;
  auto model = cameraModelFromMsg(*msg, &error);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!model)
  {
    last_problem_ = nh_.resolveName("camera/camera_info") + ": " + error;
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << last_problem_ << "; lamps of this image are not used");
    return;
  }
  cameras_.push_back({ msg->header.stamp, msg->header.frame_id, *model });
  while (cameras_.size() > 50)
    cameras_.pop_front();
}

bool LocalizationRos::cameraFor(const std_msgs::Header& header, CameraGeometry* cam)
{
  // Intrinsics: the camera_info of this very image (same stamp), else the newest of that frame.
  const StampedCamera* found = nullptr;
  for (auto it = cameras_.rbegin(); it != cameras_.rend(); ++it)
    if (it->stamp == header.stamp)
    {
      found = &*it;
      break;
    }
  if (!found)
    for (auto it = cameras_.rbegin(); it != cameras_.rend(); ++it)
      if (it->frame_id == header.frame_id || header.frame_id.empty())
      {
        found = &*it;
        break;
      }
  if (!found)
  {
    ++no_camera_;
    last_problem_ = "no camera_info received on " + nh_.resolveName("camera/camera_info") + " for frame '" +
                    header.frame_id + "'";
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << nh_.resolveName("vision/lamps") << ": " << last_problem_
                                      << "; the image is used for prediction only");
    return false;
  }
  cam->intrinsics = found->model;
  // Extrinsics: tf base_link -> camera optical frame at the image stamp (static in practice).
  const std::string frame = header.frame_id.empty() ? found->frame_id : header.frame_id;
  try
  {
    geometry_msgs::TransformStamped tf;
    if (tf_buffer_.canTransform(base_frame_, frame, header.stamp))
      tf = tf_buffer_.lookupTransform(base_frame_, frame, header.stamp);
    else
      tf = tf_buffer_.lookupTransform(base_frame_, frame, ros::Time(0));
    const auto& tr = tf.transform.translation;
    const auto& q = tf.transform.rotation;
    cam->base_T_camera.setIdentity();
    cam->base_T_camera.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    cam->base_T_camera.translation() = Eigen::Vector3d(tr.x, tr.y, tr.z);
  }
  catch (const tf2::TransformException& e)
  {
    ++no_extrinsics_;
    last_problem_ = std::string("no tf ") + base_frame_ + " -> " + frame + ": " + e.what();
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << nh_.resolveName("vision/lamps") << ": " << last_problem_
                                      << "; publish the camera mounting (static transform) — the image is used for "
                                         "prediction only");
    return false;
  }
  return true;
}

void LocalizationRos::lampsCb(const ceiling_lamp_nav::LampArrayConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  Pending p;
  p.msg = msg;
  p.arrival = ros::WallTime::now();
  p.image.stamp = msg->header.stamp.toSec();
  if (cameraFor(msg->header, &p.image.camera))
  {
    p.image.lamps.reserve(msg->lamps.size());
    for (const auto& l : msg->lamps)
      p.image.lamps.push_back(lampFromMsg(l));
  }
  pending_.push_back(std::move(p));
  processPending(false);
}

void LocalizationRos::initialPoseCb(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!msg->header.frame_id.empty() && msg->header.frame_id != map_frame_)
  {
    ROS_ERROR_STREAM("[" << name_ << "] " << nh_.resolveName("initialpose") << ": pose in frame '"
                         << msg->header.frame_id << "', expected '" << map_frame_ << "'; ignored");
    return;
  }
  const auto& c = msg->pose.covariance;
  Eigen::Matrix3d P;
  P << c[0], c[1], c[5], c[6], c[7], c[11], c[30], c[31], c[35];
  // rviz sends 0.25 m^2 and 0.07 rad^2; a zero covariance would make the filter deaf.
  for (int i = 0; i < 3; ++i)
    P(i, i) = std::max(P(i, i), i < 2 ? initial_sigma_xy_ * initial_sigma_xy_ : initial_sigma_yaw_ * initial_sigma_yaw_);
  const double t = msg->header.stamp.isZero() ? localizer_->stamp() : msg->header.stamp.toSec();
  const Pose2d pose = poseFromMsg(msg->pose.pose);
  localizer_->initialize(std::max(t, localizer_->stamp()), pose, P);
  started_ = true;
  ROS_INFO_STREAM("[" << name_ << "] re-initialised from " << nh_.resolveName("initialpose") << " at (" << pose.x
                      << ", " << pose.y << ", " << pose.yaw << ")");
}

void LocalizationRos::timerCb(const ros::TimerEvent&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  processPending(true);
  if (markers_dirty_ && (ros::Time::now() - last_markers_).toSec() >= markers_min_period_)
    publishMarkers(markers_pending_, ros::Time::now(), false);
}

void LocalizationRos::processPending(bool force_old)
{
  while (!pending_.empty())
  {
    Pending& p = pending_.front();
    if (odom_source_ == "tf")
      addOdomFromTf(p.msg->header.stamp);
    const bool waited = (ros::WallTime::now() - p.arrival).toSec() >= odom_wait_;
    // A later image already waiting means the stream moved on: do not hold this one back.
    const bool later_ready = pending_.size() > 1;
    const bool ready = localizer_->canProcess(p.image.stamp);
    // Odometry and lamps come on separate connections, so an image can overtake the odometry
    // sample that covers its stamp: wait for it (odomCb calls back here, bounded by odom_wait)
    // rather than extrapolate, so that the result does not depend on which message came first.
    if (!(ready && localizer_->odometryCovers(p.image.stamp)) && !waited && !later_ready)
      return;
    if (!ready && !((force_old && waited) || later_ready))
      return;
    processOne(p, !ready);
    pending_.pop_front();
  }
}

void LocalizationRos::processOne(Pending& p, bool force)
{
  LocalizationResult r;
  if (!localizer_->initialized())
    ensureInitialized(p.image.stamp);
  if (force)
  {
    ++forced_;
    ROS_WARN_STREAM_THROTTLE(10.0, "[" << name_ << "] " << nh_.resolveName("vision/lamps") << ": image at "
                                       << p.msg->header.stamp << " is newer than the odometry ("
                                       << (odom_source_ == "tf" ? "tf " + odom_frame_ + " -> " + base_frame_
                                                                : nh_.resolveName("odom"))
                                       << "); using its newest pose");
  }
  if (!localizer_->processImage(p.image, &r, force))
  {
    // No odometry at all yet: still answer the image (contract: one output per image), with
    // the current estimate and no ids.
    r.stamp = p.image.stamp;
    r.pose = localizer_->pose();
    r.covariance = localizer_->covariance();
    r.state = localizer_->state();
    r.reason = "no odometry received yet";
    r.labels.assign(p.image.lamps.size(), LampLabel{});
    r.map_T_odom = localizer_->mapToOdom();
  }
  ++images_;
  publish(p, r);
}

void LocalizationRos::publish(const Pending& p, const LocalizationResult& r)
{
  const std_msgs::Header& header = p.msg->header;
  // lamps: a new message, the same header and lamps, ids filled (the input is never modified).
  auto lamps = boost::make_shared<ceiling_lamp_nav::LampArray>();
  lamps->header = header;
  lamps->lamps = p.msg->lamps;
  std::set<std::string> highlighted;
  for (std::size_t i = 0; i < lamps->lamps.size() && i < r.labels.size(); ++i)
  {
    lamps->lamps[i].id = r.labels[i].id;
    if (!r.labels[i].id.empty())
      highlighted.insert(r.labels[i].id);
  }
  lamps_pub_.publish(lamps);

  auto pose = boost::make_shared<geometry_msgs::PoseWithCovarianceStamped>();
  pose->header.stamp = header.stamp;
  pose->header.frame_id = map_frame_;
  poseToMsg(r.pose, pose->pose.pose);
  const int idx[3] = { 0, 1, 5 };
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      pose->pose.covariance[idx[i] * 6 + idx[j]] = r.covariance(i, j);
  pose_pub_.publish(pose);

  auto graph = boost::make_shared<ceiling_lamp_nav::GraphPosition>();
  graph->header.stamp = header.stamp;
  graph->header.frame_id = map_frame_;
  const GraphLocation loc = queries_->locate(r.pose.x, r.pose.y, node_radius_);
  graph->node = loc.node;
  graph->edge_from = loc.edge_from;
  graph->edge_to = loc.edge_to;
  graph->progress = loc.progress;
  graph_pub_.publish(graph);

  auto status = boost::make_shared<ceiling_lamp_nav::LocalizationStatus>();
  status->header.stamp = header.stamp;
  status->header.frame_id = map_frame_;
  status->state = static_cast<uint8_t>(r.state);
  status->last_lamp = r.last_lamp;
  status->since_last_lamp = r.since_last_lamp;
  status->reason = r.reason;
  status_pub_.publish(status);

  if (r.state != last_state_)
  {
    if (r.state == LocalizationState::Lost)
      ROS_ERROR_STREAM("[" << name_ << "] LOST at " << header.stamp << ": " << r.reason
                           << " (the published covariance is inflated)");
    else if (r.state == LocalizationState::Degraded)
      ROS_WARN_STREAM("[" << name_ << "] DEGRADED at " << header.stamp << ": " << r.reason);
    else
      ROS_INFO_STREAM("[" << name_ << "] OK again at " << header.stamp << " (lamp " << r.last_lamp << ")");
    last_state_ = r.state;
  }

  // map -> odom, stamped like amcl: image time + tolerance, so it stays valid until the next image.
  if (publish_tf_ && !r.out_of_order && r.stamp > last_tf_stamp_)
  {
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = header.stamp + ros::Duration(transform_tolerance_);
    tf.header.frame_id = map_frame_;
    tf.child_frame_id = odom_frame_;
    tf.transform.translation.x = r.map_T_odom.x;
    tf.transform.translation.y = r.map_T_odom.y;
    tf2::Quaternion q;
    q.setRPY(0.0, 0.0, r.map_T_odom.yaw);
    tf.transform.rotation.x = q.x();
    tf.transform.rotation.y = q.y();
    tf.transform.rotation.z = q.z();
    tf.transform.rotation.w = q.w();
    tf_broadcaster_.sendTransform(tf);
    last_tf_stamp_ = r.stamp;
  }

  if (highlighted != last_highlighted_)
  {
    last_highlighted_ = highlighted;
    markers_pending_ = highlighted;
    markers_dirty_ = true;
    if ((header.stamp - last_markers_).toSec() >= markers_min_period_ || header.stamp < last_markers_)
      publishMarkers(highlighted, header.stamp, false);
  }
  last_result_ = r;
  have_result_ = true;
}

void LocalizationRos::publishMarkers(const std::set<std::string>& highlighted, const ros::Time& stamp, bool force)
{
  if (!force && !markers_dirty_)
    return;
  MapMarkerOptions options;
  options.frame_id = map_frame_;
  auto markers = boost::make_shared<visualization_msgs::MarkerArray>(buildMapMarkers(queries_->map(), highlighted, options));
  markers_pub_.publish(markers);
  last_markers_ = stamp;
  markers_dirty_ = false;
}

void LocalizationRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const LocalizerStats& s = localizer_->stats();
  const LocalizationState st = have_result_ ? last_result_.state : LocalizationState::Ok;
  if (!have_result_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no image processed yet");
  else if (st == LocalizationState::Lost)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "LOST: " + last_result_.reason);
  else if (st == LocalizationState::Degraded)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "DEGRADED: " + last_result_.reason);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "OK");
  stat.add("state", toString(st));
  stat.add("images processed", images_);
  stat.add("images pending", pending_.size());
  stat.add("corrections", s.corrections);
  stat.add("lamps matched", s.matched);
  stat.add("ambiguous", s.ambiguous);
  stat.add("gate failures", s.gate_failed);
  stat.add("not map lamps (no candidate)", s.no_candidate);
  stat.add("wrong shape", s.shape_mismatch);
  stat.add("conflicts", s.conflicts);
  stat.add("out-of-order images (not applied)", s.out_of_order_images);
  stat.add("images newer than odometry (forced)", forced_);
  stat.add("odometry refused (older stamp)", odom_refused_);
  stat.add("images without camera_info", no_camera_);
  stat.add("images without camera tf", no_extrinsics_);
  stat.add("lost events", s.lost_events);
  if (have_result_)
  {
    stat.add("last lamp", last_result_.last_lamp);
    stat.add("since last lamp (s)", last_result_.since_last_lamp);
    stat.add("sigma x (m)", std::sqrt(last_result_.covariance(0, 0)));
    stat.add("sigma y (m)", std::sqrt(last_result_.covariance(1, 1)));
    stat.add("sigma yaw (rad)", std::sqrt(last_result_.covariance(2, 2)));
  }
  const Eigen::Vector3d b = localizer_->odometryBias();
  stat.add("odometry heading drift (deg/m)", b(0) * 180.0 / M_PI);
  stat.add("odometry distance scale error", b(1));
  stat.add("odometry rotation scale error", b(2));
  if (!last_problem_.empty())
    stat.add("last problem", last_problem_);
}

}  // namespace ceiling_lamp_nav
