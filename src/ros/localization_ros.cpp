#include "ceiling_lamp_nav/ros/localization_ros.h"

#include "ceiling_lamp_nav/GraphPosition.h"
#include "ceiling_lamp_nav/LocalizationStatus.h"
#include "ceiling_lamp_nav/ros/conversions.h"
#include "ceiling_lamp_nav/ros/map_markers.h"
#include "ceiling_lamp_nav/ros/param_reader.h"

#include <geometry_msgs/TransformStamped.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>

#include <boost/make_shared.hpp>

#include <cmath>
#include <algorithm>
#include <sstream>

namespace ceiling_lamp_nav
{

namespace
{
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
  if (params_.map_file.empty())
    errors_.push_back(pnh_.getNamespace() + ": parameter map_file is empty; give the map (maps/*.yaml)");
  else if (errors_.empty())
    loadMap();
  if (!errors_.empty())
    return;  // the nodelet logs every problem (NODELET_FATAL) and nothing is subscribed
  makeFrontEnd();
  odom_jump_ = std::make_unique<OdometryJumpFilter>(params_.odom_max_speed, params_.odom_max_turn_rate,
                                                    params_.odom_jump_min);
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  advertiseAndSubscribe();
  std::ostringstream start;
  if (params_.front_end.start_global)
    start << "no start pose (global localization)";
  else
    start << "start at " << start_name_ << " (" << start_pose_.x << ", " << start_pose_.y << ", " << start_pose_.yaw << ")";
  ROS_INFO_STREAM("[" << name_ << "] map " << params_.map_file << ": " << queries_->map().lamps.size() << " lamps, "
                      << queries_->map().nodes.size() << " nodes; " << start.str() << ", mode "
                      << toString(params_.filter.mode) << ", odometry from " << params_.odom_source);
}

LocalizationRos::~LocalizationRos() = default;

void LocalizationRos::makeFrontEnd()
{
  front_end_ = std::make_unique<LocalizationFrontEnd>(*queries_, params_.filter, params_.front_end, start_pose_);
  front_end_->setSink([this](const LampImage&, const FrontEndOutput& out) { outputCb(out); });
  if (params_.odom_source == "tf")
    front_end_->setOdometryLookup([this](double) {
      if (!pending_msgs_.empty())
        addOdomFromTf(pending_msgs_.front()->header.stamp);
    });
}

void LocalizationRos::checkTimeJump(double t, const char* source)
{
  TimeJumpDetector& detector = time_jumps_.try_emplace(source, params_.time_jump_back).first->second;
  const std::optional<double> before = detector.newest();
  if (!detector.observe(t))
    return;
  // A new epoch for every source: each one's next time starts afresh.
  for (auto& kv : time_jumps_)
    if (&kv.second != &detector)
      kv.second.reset();
  restartAfterTimeJump(source, *before, t);
}

void LocalizationRos::restartAfterTimeJump(const std::string& what, double from, double to)
{
  ++time_resets_;
  std::ostringstream s;
  s << what << " went back from " << from << " s to " << to << " s";
  last_time_reset_ = s.str();
  ROS_ERROR_STREAM_THROTTLE(1.0, "[" << name_ << "] time went backwards: " << last_time_reset_
                                     << " (bag played again? clock reset?); buffers and tf cleared, re-initialised "
                                     << (params_.front_end.start_global ? "globally (no start pose)"
                                                                        : "at the start pose " + start_name_));
  front_end_->flush();  // the images waiting get their answers (from the old epoch's estimate)
  makeFrontEnd();
  odom_jump_->reset();
  cameras_.clear();
  tf_buffer_.clear();
  // /tf_static is latched once: a new subscription receives the camera mount again.
  tf_listener_.reset();
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  last_tf_stamp_ = -1.0;
  last_odom_from_tf_ = -1.0;
  last_markers_ = ros::Time(0);
  force_diagnostics_ = true;
}

std::vector<LampDetection> LocalizationRos::checkedLamps(const ceiling_lamp_nav::LampArray& msg)
{
  const auto max_lamps = static_cast<std::size_t>(params_.max_lamps);
  std::vector<LampDetection> lamps;
  std::string bad = checkLampCount(msg.lamps.size(), max_lamps);  // before converting anything
  if (bad.empty())
  {
    lamps.reserve(msg.lamps.size());
    for (const auto& l : msg.lamps)
      lamps.push_back(lampFromMsg(l));
    bad = checkLampDetections(lamps, max_lamps);
  }
  if (bad.empty())
    return lamps;
  ++(msg.lamps.size() > max_lamps ? lamps_too_many_ : lamps_non_finite_);
  last_problem_ = nh_.resolveName("vision/lamps") + ": " + bad;
  ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << last_problem_ << " (image at " << msg.header.stamp
                                     << "): the message is dropped whole (" << lamps_non_finite_ << " non-finite, "
                                     << lamps_too_many_ << " too many so far); the image is used for prediction only");
  return {};
}

void LocalizationRos::checkOdomStall(double now_wall)
{
  if (params_.odom_source != "topic" || last_odom_wall_ < 0.0 || last_image_wall_ < 0.0)
    return;
  const double age = now_wall - last_odom_wall_;
  // Images keep coming while odom does not (the end of a bag, where both stop, is no stall).
  const bool images_coming =
      last_image_wall_ - last_odom_wall_ > params_.odom_stall && now_wall - last_image_wall_ < params_.odom_stall;
  if (!odom_stalled_ && images_coming && age > params_.odom_stall)
  {
    odom_stalled_ = true;
    ++odom_stalls_;
    last_problem_ = "odometry stall: no " + nh_.resolveName("odom") + " for " + std::to_string(age) + " s";
  }
  if (odom_stalled_ && images_coming)
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] odometry stall: no " << nh_.resolveName("odom") << " for "
                                       << age << " s while images come; images use the newest odometry pose");
}

void LocalizationRos::readParams()
{
  std::vector<std::string> warnings;
  errors_ = ceiling_lamp_nav::readParams(pnh_, localizationParamTable(), params_, &warnings);
  for (const auto& w : warnings)
    ROS_WARN_STREAM("[" << name_ << "] " << w);
}

void LocalizationRos::loadMap()
{
  MapLoadResult loaded = ceiling_lamp_nav::loadMap(params_.map_file);
  for (const auto& e : loaded.errors)
    errors_.push_back(e);
  if (!loaded.ok())
    return;
  for (const auto& w : loaded.warnings)
    ROS_WARN_STREAM("[" << name_ << "] " << w);
  if (params_.front_end.start_global)
    start_name_ = "(global localization)";  // start_node and start_pose are not used
  else if (!params_.start_pose.empty())
  {
    start_pose_ = Pose2d{ params_.start_pose[0], params_.start_pose[1], params_.start_pose[2] };
    start_name_ = "(start_pose)";
  }
  else
  {
    const std::string bad = requireYaw(*loaded.map, params_.start_node, "start_node");
    if (!bad.empty())
      errors_.push_back(bad + " (parameter " + pnh_.resolveName("start_node") + ")");
    else
    {
      const MapNode* n = loaded.map->node(params_.start_node);
      start_pose_ = Pose2d{ n->x, n->y, *n->yaw };
      start_name_ = params_.start_node;
    }
  }
  queries_ = std::make_unique<MapQueries>(std::move(*loaded.map));
}

void LocalizationRos::advertiseAndSubscribe()
{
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
  if (params_.odom_source == "topic")
    odom_sub_ = nh_.subscribe("odom", 200, &LocalizationRos::odomCb, this);
  lamps_sub_ = nh_.subscribe("vision/lamps", 20, &LocalizationRos::lampsCb, this);
  initialpose_sub_ = nh_.subscribe("initialpose", 2, &LocalizationRos::initialPoseCb, this);
  global_srv_ = nh_.advertiseService("global_localization", &LocalizationRos::globalLocalizationCb, this);
  timer_ = nh_.createWallTimer(ros::WallDuration(0.05), &LocalizationRos::timerCb, this);
  diag_timer_ = nh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
    // After time went backwards the updater's own schedule lies in the future: publish now.
    if (force_diagnostics_.exchange(false))
      diagnostics_->force_update();
    else
      diagnostics_->update();
  });
}

void LocalizationRos::odomCb(const nav_msgs::OdometryConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const double t = msg->header.stamp.toSec();
  const geometry_msgs::Pose& p = msg->pose.pose;
  const std::string bad = checkOdometrySample(t, p.position.x, p.position.y, p.orientation.x, p.orientation.y,
                                              p.orientation.z, p.orientation.w);
  if (!bad.empty())
  {
    ++odom_invalid_;
    last_problem_ = nh_.resolveName("odom") + ": " + bad;
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << last_problem_ << " (stamp " << msg->header.stamp
                                       << "): ignored (" << odom_invalid_ << " so far)");
    return;
  }
  checkTimeJump(t, "odom stamp");
  if (odom_stalled_)
  {
    ROS_INFO_STREAM("[" << name_ << "] " << nh_.resolveName("odom") << " is back after a stall");
    odom_stalled_ = false;
  }
  last_odom_wall_ = now();
  bool jumped = false;
  const Pose2d pose = odom_jump_->apply(t, poseFromMsg(p), &jumped);
  if (jumped)
  {
    last_problem_ = nh_.resolveName("odom") + ": jump of " + odom_jump_->lastJump();
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] odometry jump on " << nh_.resolveName("odom") << ": "
                                       << odom_jump_->lastJump() << " (faster than odom_max_speed "
                                       << params_.odom_max_speed << " m/s): not motion, the odometry continues from "
                                       << "its last pose (" << odom_jump_->jumps() << " so far)");
  }
  if (!front_end_->addOdometry(t, pose, now()))
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << nh_.resolveName("odom") << ": odometry stamped "
                                      << msg->header.stamp << " is older than the last one; ignored (bag looped or "
                                         "clock jumped back? restart the node)");
}

void LocalizationRos::addOdomFromTf(const ros::Time& stamp)
{
  if (stamp.toSec() <= last_odom_from_tf_)
    return;
  try
  {
    const auto tf = tf_buffer_.lookupTransform(params_.odom_frame, params_.base_frame, stamp);
    const Pose2d p{ tf.transform.translation.x, tf.transform.translation.y, tf2::getYaw(tf.transform.rotation) };
    if (front_end_->addOdometrySample(stamp.toSec(), p))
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
    if (tf_buffer_.canTransform(params_.base_frame, frame, header.stamp))
      tf = tf_buffer_.lookupTransform(params_.base_frame, frame, header.stamp);
    else
      tf = tf_buffer_.lookupTransform(params_.base_frame, frame, ros::Time(0));
    const auto& tr = tf.transform.translation;
    const auto& q = tf.transform.rotation;
    cam->base_T_camera.setIdentity();
    cam->base_T_camera.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
    cam->base_T_camera.translation() = Eigen::Vector3d(tr.x, tr.y, tr.z);
  }
  catch (const tf2::TransformException& e)
  {
    ++no_extrinsics_;
    last_problem_ = std::string("no tf ") + params_.base_frame + " -> " + frame + ": " + e.what();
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
  LampImage image;
  image.stamp = msg->header.stamp.toSec();
  checkTimeJump(image.stamp, "vision/lamps stamp");
  last_image_wall_ = now();
  std::vector<LampDetection> lamps = checkedLamps(*msg);  // none when dropped whole (logged)
  std::string why;
  const bool have_camera = cameraFor(msg->header, &image.camera);  // else prediction only (logged)
  if (have_camera && !applyLampIntrinsics(*msg, image.camera.intrinsics, &why))
  {
    // Lamps measured through a grid error map carry their own pixel frame; a broken one is unusable.
    last_problem_ = nh_.resolveName("vision/lamps") + ": " + why;
    ROS_ERROR_STREAM_THROTTLE(5.0, "[" << name_ << "] " << last_problem_ << "; the image is used for prediction only");
  }
  else if (have_camera)
    image.lamps = std::move(lamps);
  pending_msgs_.push_back(msg);
  front_end_->addImage(std::move(image), now());
}

void LocalizationRos::initialPoseCb(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!msg->header.frame_id.empty() && msg->header.frame_id != params_.map_frame)
  {
    ROS_ERROR_STREAM("[" << name_ << "] " << nh_.resolveName("initialpose") << ": pose in frame '"
                         << msg->header.frame_id << "', expected '" << params_.map_frame << "'; ignored");
    return;
  }
  const auto& c = msg->pose.covariance;
  Eigen::Matrix3d P;
  P << c[0], c[1], c[5], c[6], c[7], c[11], c[30], c[31], c[35];
  const double t = msg->header.stamp.isZero() ? front_end_->localizer().stamp() : msg->header.stamp.toSec();
  const Pose2d pose = poseFromMsg(msg->pose.pose);
  front_end_->initialPose(t, pose, P);
  ROS_INFO_STREAM("[" << name_ << "] re-initialised from " << nh_.resolveName("initialpose") << " at (" << pose.x
                      << ", " << pose.y << ", " << pose.yaw << ")");
}

bool LocalizationRos::globalLocalizationCb(std_srvs::Empty::Request&, std_srvs::Empty::Response&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  front_end_->globalLocalization(front_end_->localizer().stamp());
  ROS_INFO_STREAM("[" << name_ << "] " << nh_.resolveName("global_localization")
                      << ": pose forgotten, localizing globally from the ceiling");
  return true;
}

void LocalizationRos::timerCb(const ros::WallTimerEvent&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const ros::Time clock = ros::Time::now();
  if (!clock.isZero())
    checkTimeJump(clock.toSec(), "ROS clock");
  checkOdomStall(now());
  front_end_->poll(now());
  if (markers_dirty_ && (ros::Time::now() - last_markers_).toSec() >= params_.markers_min_period)
    publishMarkers(markers_pending_, ros::Time::now(), false);
}

void LocalizationRos::outputCb(const FrontEndOutput& out)
{
  const ceiling_lamp_nav::LampArrayConstPtr msg = pending_msgs_.front();
  pending_msgs_.pop_front();
  if (out.forced)
    ROS_WARN_STREAM_THROTTLE(10.0, "[" << name_ << "] " << nh_.resolveName("vision/lamps") << ": image at "
                                       << msg->header.stamp << " is newer than the odometry ("
                                       << (params_.odom_source == "tf" ? "tf " + params_.odom_frame + " -> " + params_.base_frame
                                                                       : nh_.resolveName("odom"))
                                       << "); using its newest pose");
  publishOutputs(msg, out.result);
}

void LocalizationRos::publishOutputs(const ceiling_lamp_nav::LampArrayConstPtr& msg, const LocalizationResult& r)
{
  const std_msgs::Header& header = msg->header;
  // lamps: a new message, the same header and lamps, ids filled (the input is never modified).
  auto lamps = boost::make_shared<ceiling_lamp_nav::LampArray>();
  lamps->header = header;
  lamps->lamps = msg->lamps;
  lamps->intrinsics = msg->intrinsics;  // the lamps keep their pixel frame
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
  pose->header.frame_id = params_.map_frame;
  poseToMsg(r.pose, pose->pose.pose);
  const int idx[3] = { 0, 1, 5 };
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      pose->pose.covariance[idx[i] * 6 + idx[j]] = r.covariance(i, j);
  pose_pub_.publish(pose);

  auto graph = boost::make_shared<ceiling_lamp_nav::GraphPosition>();
  graph->header.stamp = header.stamp;
  graph->header.frame_id = params_.map_frame;
  const GraphLocation loc = queries_->locate(r.pose.x, r.pose.y, params_.node_radius);
  graph->node = loc.node;
  graph->edge_from = loc.edge_from;
  graph->edge_to = loc.edge_to;
  graph->progress = loc.progress;
  graph_pub_.publish(graph);

  auto status = boost::make_shared<ceiling_lamp_nav::LocalizationStatus>();
  status->header.stamp = header.stamp;
  status->header.frame_id = params_.map_frame;
  status->state = static_cast<uint8_t>(r.state);
  status->last_lamp = r.last_lamp;
  status->since_last_lamp = r.since_last_lamp;
  status->reason = r.reason;
  status_pub_.publish(status);

  logState(header, r);
  publishTf(header, r);

  if (highlighted != last_highlighted_)
  {
    last_highlighted_ = highlighted;
    markers_pending_ = highlighted;
    markers_dirty_ = true;
    if ((header.stamp - last_markers_).toSec() >= params_.markers_min_period || header.stamp < last_markers_)
      publishMarkers(highlighted, header.stamp, false);
  }
  last_result_ = r;
  have_result_ = true;
}

void LocalizationRos::logState(const std_msgs::Header& header, const LocalizationResult& r)
{
  if (r.state == last_state_)
    return;
  if (r.state == LocalizationState::Lost)
    ROS_ERROR_STREAM("[" << name_ << "] LOST at " << header.stamp << ": " << r.reason
                         << " (the published covariance is inflated)");
  else if (r.state == LocalizationState::Degraded)
    ROS_WARN_STREAM("[" << name_ << "] DEGRADED at " << header.stamp << ": " << r.reason);
  else
    ROS_INFO_STREAM("[" << name_ << "] OK again at " << header.stamp << " (lamp " << r.last_lamp << ")");
  last_state_ = r.state;
}

void LocalizationRos::publishTf(const std_msgs::Header& header, const LocalizationResult& r)
{
  // map -> odom, stamped like amcl: image time + tolerance, so it stays valid until the next image.
  if (params_.publish_tf && !r.out_of_order && r.stamp > last_tf_stamp_)
  {
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = header.stamp + ros::Duration(params_.transform_tolerance);
    tf.header.frame_id = params_.map_frame;
    tf.child_frame_id = params_.odom_frame;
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
}

void LocalizationRos::publishMarkers(const std::set<std::string>& highlighted, const ros::Time& stamp, bool force)
{
  if (!force && !markers_dirty_)
    return;
  MapMarkerOptions options;
  options.frame_id = params_.map_frame;
  auto markers = boost::make_shared<visualization_msgs::MarkerArray>(buildMapMarkers(queries_->map(), highlighted, options));
  markers_pub_.publish(markers);
  last_markers_ = stamp;
  markers_dirty_ = false;
}

void LocalizationRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const LocalizerStats& s = front_end_->localizer().stats();
  const FrontEndStats& f = front_end_->stats();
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
  stat.add("images processed", f.images);
  stat.add("images pending", front_end_->pending());
  stat.add("corrections", s.corrections);
  stat.add("global localizations (started / committed)",
           std::to_string(s.global_starts) + " / " + std::to_string(s.global_commits));
  stat.add("pose hypotheses", front_end_->localizer().hypotheses());
  stat.add("lamps learnt dark", std::count(front_end_->localizer().darkLamps().begin(),
                                           front_end_->localizer().darkLamps().end(), 1));
  stat.add("lamps matched", s.matched);
  stat.add("ambiguous", s.ambiguous);
  stat.add("gate failures", s.gate_failed);
  stat.add("not map lamps (no candidate)", s.no_candidate);
  stat.add("wrong shape", s.shape_mismatch);
  stat.add("conflicts", s.conflicts);
  stat.add("out-of-order images (not applied)", s.out_of_order_images);
  stat.add("images newer than odometry (forced)", f.forced);
  stat.add("odometry refused (older stamp)", f.odom_refused);
  stat.add("images without camera_info", no_camera_);
  stat.add("images without camera tf", no_extrinsics_);
  stat.add("lost events", s.lost_events);
  stat.add("lamps messages dropped (non-finite field)", lamps_non_finite_);
  stat.add("lamps messages dropped (more than max_lamps)", lamps_too_many_);
  stat.add("odometry ignored (non-finite)", odom_invalid_);
  stat.add("odometry jumps (removed)", odom_jump_->jumps());
  stat.add("odometry stalls", odom_stalls_);
  stat.add("odometry stalled", odom_stalled_);
  stat.add("time went backwards (restarts)", time_resets_);
  stat.add("last time jump", last_time_reset_);
  if (have_result_)
  {
    stat.add("last lamp", last_result_.last_lamp);
    stat.add("since last lamp (s)", last_result_.since_last_lamp);
    stat.add("sigma x (m)", std::sqrt(last_result_.covariance(0, 0)));
    stat.add("sigma y (m)", std::sqrt(last_result_.covariance(1, 1)));
    stat.add("sigma yaw (rad)", std::sqrt(last_result_.covariance(2, 2)));
  }
  const Eigen::Vector3d b = front_end_->localizer().odometryBias();
  stat.add("odometry heading drift (deg/m)", b(0) * 180.0 / M_PI);
  stat.add("odometry distance scale error", b(1));
  stat.add("odometry rotation scale error", b(2));
  if (!last_problem_.empty())
    stat.add("last problem", last_problem_);
}

}  // namespace ceiling_lamp_nav
