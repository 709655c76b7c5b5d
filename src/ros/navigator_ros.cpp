// The navigator: goals in (action, goal_node topic, rviz 2D Nav Goal), mission on the graph,
// hop-by-hop reference out to the base controller, resolution stages, feedback and results.
#include "ceiling_lamp_nav/ros/navigator_ros.h"

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/map/topological_map.h"
#include "ceiling_lamp_nav/ros/param_reader.h"
#include "ceiling_lamp_nav/SetResolution.h"

#include <nav_msgs/Path.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{

const std::size_t kRateWindow = 20;  // processed images the frame rate and delay are measured over
const double kPendingExpiry = 2.0;   // s a goal sent to the server counts as pending (the timer accepts it)

geometry_msgs::Pose2D toPose2D(double x, double y, double yaw)
{
  geometry_msgs::Pose2D p;
  p.x = x;
  p.y = y;
  p.theta = yaw;
  return p;
}

double largestSigma(const boost::array<double, 36>& c)
{
  // largest eigenvalue of the 2x2 position block
  const double a = c[0], b = c[1], d = c[7];
  const double tr = 0.5 * (a + d), det = a * d - b * b;
  const double l = tr + std::sqrt(std::max(0.0, tr * tr - det));
  return std::sqrt(std::max(0.0, l));
}

}  // namespace

NavigatorRos::NavigatorRos(ros::NodeHandle nh, ros::NodeHandle pnh, const std::string& name)
  : nh_(nh), pnh_(pnh), name_(name), updater_(nh, pnh, name)
{
  readParams();
  updater_.setHardwareID("ceiling_lamp_nav navigator");
  updater_.add("navigator", this, &NavigatorRos::diagnose);
  resolution_ = params_.low_resolution;
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_, nh_);
  server_ = std::make_unique<Server>(nh_, "navigate", false);
  server_->start();
  goal_pub_ = nh_.advertise<NavigateActionGoal>("navigate/goal", 5);
  if (!errors_.empty())
  {
    for (const auto& e : errors_)
      ROS_ERROR_STREAM("[" << name_ << "] " << e);
    ROS_ERROR_STREAM("[" << name_ << "] invalid parameters or map: every goal is refused");
  }
  reference_pub_ = nh_.advertise<BaseReference>("navigate/reference", 5);
  path_pub_ = nh_.advertise<nav_msgs::Path>("navigate/path", 1, true);
  markers_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("navigate/markers", 1, true);
  goal_node_sub_ = nh_.subscribe("navigate/goal_node", 5, &NavigatorRos::goalNodeCb, this);
  nav_goal_sub_ = nh_.subscribe("move_base_simple/goal", 5, &NavigatorRos::navGoalCb, this);
  pose_sub_ = nh_.subscribe("localization/pose", 10, &NavigatorRos::poseCb, this);
  status_sub_ = nh_.subscribe("localization/status", 10, &NavigatorRos::statusCb, this);
  lamps_sub_ = nh_.subscribe("lamps", 10, &NavigatorRos::lampsCb, this);
  vision_sub_ = nh_.subscribe("vision/lamps", 10, &NavigatorRos::visionLampsCb, this);
  info_sub_ = nh_.subscribe("camera/camera_info", 2, &NavigatorRos::cameraInfoCb, this);
  base_sub_ = nh_.subscribe("base_controller/status", 5, &NavigatorRos::baseStatusCb, this);
  timer_ = nh_.createTimer(ros::Duration(1.0 / params_.navigator_rate), &NavigatorRos::timerCb, this);
  if (queries_)
    ROS_INFO_STREAM("[" << name_ << "] map " << params_.map_file << ": " << queries_->map().nodes.size()
                        << " nodes; cruise " << params_.hop.cruise_speed << " m/s, " << params_.hop.frames_per_lamp
                        << " images per lamp; waiting for goals on navigate, navigate/goal_node, move_base_simple/goal");
}

NavigatorRos::~NavigatorRos()
{
  timer_.stop();
  if (resolution_thread_.joinable())
    resolution_thread_.join();
}

void NavigatorRos::readParams()
{
  std::vector<std::string> warnings;
  errors_ = ceiling_lamp_nav::readParams(pnh_, navigationParamTable(), params_, &warnings);
  for (const auto& w : warnings)
    ROS_WARN_STREAM("[" << name_ << "] " << w);
  if (params_.map_file.empty())
  {
    errors_.push_back(pnh_.resolveName("map_file") + " is not set: the navigator needs the map");
    return;
  }
  MapLoadResult loaded = loadMap(params_.map_file);
  for (const auto& e : loaded.errors)
    errors_.push_back(e);
  if (loaded.ok())
  {
    queries_ = std::make_unique<MapQueries>(*loaded.map);
    lamp_plane_ = mapLampSizes(queries_->map()).plane_height;
  }
}

// --- inputs ------------------------------------------------------------------------------------

void NavigatorRos::goalNodeCb(const std_msgs::StringConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  sendGoal(msg->data, "navigate/goal_node");
}

void NavigatorRos::sendGoal(const std::string& node, const std::string& via)
{
  const double now = ros::Time::now().toSec();
  const bool pending = !pending_goal_.empty() && now - pending_since_ < kPendingExpiry;
  if (pending ? node == pending_goal_ : active_ && active_->goal == node)
  {
    ROS_INFO_STREAM("[" << name_ << "] goal '" << node << "' from " << via << " again while it is "
                        << (pending ? "pending" : "running") << ": the repeat is ignored");
    return;
  }
  pending_goal_ = node;
  pending_since_ = now;
  NavigateActionGoal g;
  g.header.stamp = ros::Time::now();
  g.goal_id.stamp = g.header.stamp;
  g.goal_id.id = name_ + "/" + via + "/" + std::to_string(++goal_seq_) + "/" + node;
  g.goal.goal_node = node;
  ROS_INFO_STREAM("[" << name_ << "] goal '" << node << "' from " << via);
  goal_pub_.publish(g);
}

void NavigatorRos::navGoalCb(const geometry_msgs::PoseStampedConstPtr& msg)
{
  geometry_msgs::PoseStamped in_map;
  try
  {
    in_map = tf_buffer_.transform(*msg, params_.map_frame, ros::Duration(0.2));
  }
  catch (const tf2::TransformException& e)
  {
    ROS_ERROR_STREAM("[" << name_ << "] move_base_simple/goal refused: no transform " << msg->header.frame_id
                         << " -> " << params_.map_frame << ": " << e.what());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!queries_)
    return;
  const double x = in_map.pose.position.x, y = in_map.pose.position.y;
  const MapNode* best = nullptr;
  double best_d = params_.goal_node_max_distance;
  for (const MapNode& n : queries_->map().nodes)
  {
    const double d = std::hypot(n.x - x, n.y - y);
    if (n.yaw && d <= best_d)
    {
      best = &n;
      best_d = d;
    }
  }
  if (!best)
  {
    ROS_ERROR_STREAM("[" << name_ << "] move_base_simple/goal (" << x << ", " << y << ") refused: no node with a yaw within "
                         << params_.goal_node_max_distance << " m (parameter goal_node_max_distance)");
    return;
  }
  sendGoal(best->id, "move_base_simple/goal, " + std::to_string(best_d).substr(0, 5) + " m from the click");
}

void NavigatorRos::poseCb(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const Pose2d p{ msg->pose.pose.position.x, msg->pose.pose.position.y, tf2::getYaw(msg->pose.pose.orientation) };
  if (prev_pose_)
    last_correction_pose_dist_ += std::hypot(p.x - prev_pose_->x, p.y - prev_pose_->y);
  prev_pose_ = p;
  pose_ = p;
  pose_sigma_ = largestSigma(msg->pose.covariance);
}

void NavigatorRos::statusCb(const LocalizationStatusConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  // a lamp correction resets since_last_lamp
  if (!msg->last_lamp.empty() && (msg->since_last_lamp < prev_since_last_lamp_ || msg->last_lamp != status_.last_lamp))
  {
    correction_ = true;
    last_correction_pose_dist_ = 0.0;
  }
  prev_since_last_lamp_ = msg->since_last_lamp;
  status_ = *msg;
  have_status_ = true;
}

void NavigatorRos::lampsCb(const LampArrayConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Lamp& l : msg->lamps)
    if (!l.id.empty())
      identified_.insert(l.id);
}

void NavigatorRos::visionLampsCb(const LampArrayConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = ros::Time::now().toSec();
  lamp_times_.push_back(now);
  lamp_delays_.push_back(std::max(0.0, now - msg->header.stamp.toSec()));
  while (lamp_times_.size() > kRateWindow)
    lamp_times_.pop_front();
  while (lamp_delays_.size() > kRateWindow)
    lamp_delays_.pop_front();
}

void NavigatorRos::cameraInfoCb(const sensor_msgs::CameraInfoConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (camera_info_ && (camera_info_->width != msg->width || camera_info_->height != msg->height))
  {
    lamp_times_.clear();  // a new resolution: its own frame rate
    lamp_delays_.clear();
  }
  camera_info_ = *msg;
}

void NavigatorRos::baseStatusCb(const BaseControllerStatusConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  base_status_ = *msg;
  have_base_status_ = true;
}

// --- measured camera and image rate ------------------------------------------------------------

CameraView NavigatorRos::cameraView()
{
  CameraView v;
  if (camera_info_)
  {
    const auto& P = camera_info_->P;
    v.width = static_cast<int>(camera_info_->width);
    v.height = static_cast<int>(camera_info_->height);
    if (P[0] > 0.0 && P[5] > 0.0)
    {
      v.fx = P[0];
      v.cx = P[2];
      v.fy = P[5];
      v.cy = P[6];
    }
  }
  double cam_z = 0.4;
  if (camera_info_ && !camera_info_->header.frame_id.empty())
  {
    try
    {
      const geometry_msgs::TransformStamped t =
          tf_buffer_.lookupTransform(params_.base_frame, camera_info_->header.frame_id, ros::Time(0));
      tf2::Quaternion q;
      tf2::fromMsg(t.transform.rotation, q);
      const tf2::Matrix3x3 R(q);
      v.ux_fwd = R[0][0];
      v.ux_left = R[1][0];
      v.vy_fwd = R[0][1];
      v.vy_left = R[1][1];
      v.cam_fwd = t.transform.translation.x;
      v.cam_left = t.transform.translation.y;
      cam_z = t.transform.translation.z;
    }
    catch (const tf2::TransformException& e)
    {
      ROS_WARN_STREAM_THROTTLE(10.0, "[" << name_ << "] no camera mount tf yet (" << e.what()
                                         << "): speed limit with the default mount");
    }
  }
  v.distance = lamp_plane_ - cam_z > 0.5 ? lamp_plane_ - cam_z : 2.5;
  return v;
}

ProcessingRate NavigatorRos::processingRate() const
{
  ProcessingRate r;
  r.frame_rate = params_.default_frame_rate;
  r.processing_delay = params_.default_processing_delay;
  if (lamp_times_.size() >= 5 && lamp_times_.back() > lamp_times_.front())
  {
    r.frame_rate = (lamp_times_.size() - 1) / (lamp_times_.back() - lamp_times_.front());
    r.processing_delay = *std::max_element(lamp_delays_.begin(), lamp_delays_.end());
  }
  return r;
}

// --- the goal ----------------------------------------------------------------------------------

void NavigatorRos::timerCb(const ros::TimerEvent&)
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = ros::Time::now().toSec();
    pollServer(now);
    tick(now);
  }
  updater_.update();
}

void NavigatorRos::pollServer(double now)
{
  if (server_->isNewGoalAvailable())
  {
    // the running goal ends with its own result before acceptNewGoal() cancels it with an empty one
    const std::string preempted = active_ ? active_->goal : "";
    if (active_)
      preemptActive("preempted by a new goal", now);
    const std::string goal = server_->acceptNewGoal()->goal_node;
    if (!preempted.empty())
      ROS_INFO_STREAM("[" << name_ << "] goal '" << preempted << "' preempted by '" << goal << "'");
    pending_goal_.clear();
    startGoal(goal, now);
  }
  if (active_ && server_->isPreemptRequested())
  {
    ROS_INFO_STREAM("[" << name_ << "] goal '" << active_->goal << "' cancelled: stopping");
    preemptActive("cancelled", now);
    publishHold();
  }
}

void NavigatorRos::preemptActive(const std::string& message, double now)
{
  NavigateResult r;
  r.arrived = false;
  r.message = message;
  r.lamps_passed = active_->passed;
  r.duration = now - active_->start;
  server_->setPreempted(r, r.message);
  ++stats_.preempted;
  active_.reset();
}

void NavigatorRos::startGoal(const std::string& goal, double now)
{
  ++stats_.goals;
  active_ = ActiveGoal();
  active_->goal = goal;
  active_->start = now;
  identified_.clear();
  if (!errors_.empty() || !queries_)
  {
    finish(false, "the navigator has no valid map or parameters: " + (errors_.empty() ? "" : errors_.front()), now);
    return;
  }
  if (queries_->map().nodeIndex(goal) < 0)
  {
    finish(false, "goal '" + goal + "' is not a node of the map " + params_.map_file, now);
    return;
  }
  if (!localized())
    ROS_INFO_STREAM("[" << name_ << "] goal '" << goal << "' kept until the robot is localized");
}

bool NavigatorRos::localized() const
{
  return pose_ && have_status_ && status_.state != LocalizationStatus::LOST;
}

void NavigatorRos::tick(double now)
{
  if (!active_)
  {
    if (now - last_hold_ > 0.5)
      publishHold();
    return;
  }
  ActiveGoal& g = *active_;
  if (now - g.start > params_.goal_timeout)
    return finish(false, "goal '" + g.goal + "' timed out after " + std::to_string(int(params_.goal_timeout)) +
                             " s (parameter goal_timeout)", now);
  if (!localized())
  {
    if (g.unlocalized_since < 0.0)
    {
      g.unlocalized_since = now;
      ROS_WARN_STREAM("[" << name_ << "] goal '" << g.goal << "': localization "
                          << (pose_ ? "LOST (" + status_.reason + ")" : std::string("not started"))
                          << "; the base stops, the goal is kept");
    }
    if (now - g.unlocalized_since > params_.lost_abort_time)
      return finish(false, "not localized for " + std::to_string(int(now - g.unlocalized_since)) +
                               " s (parameter lost_abort_time): " + status_.reason, now);
    g.behaviour = "waiting_for_localization";
    publishHold();
    publishFeedback(now);
    return;
  }
  if (g.unlocalized_since >= 0.0)
    ROS_INFO_STREAM("[" << name_ << "] goal '" << g.goal << "': localized, going on");
  g.unlocalized_since = -1.0;
  if (!g.mission && !planMissionNow(now))
    return;
  if (distanceToPath(*queries_, *g.mission, pose_->x, pose_->y) > params_.replan_distance)
  {
    ++stats_.replans;
    ROS_WARN_STREAM("[" << name_ << "] the robot left the planned path by more than " << params_.replan_distance
                        << " m: planning again");
    if (!planMissionNow(now))
      return;
  }
  updateProgress();
  const double to_goal = std::hypot(g.mission->goal.x - pose_->x, g.mission->goal.y - pose_->y);
  if (!g.high_resolution && to_goal < params_.hop.approach_distance)
  {
    g.high_resolution = true;
    requestResolution(params_.high_resolution);
  }
  const bool at_last_step = g.progress.step + 1 >= static_cast<int>(g.mission->steps.size());
  if (!g.approach && (to_goal < params_.fine_approach_distance && at_last_step))
  {
    g.approach = true;
    g.behaviour = toString(Behaviour::Stop);
    ROS_INFO_STREAM("[" << name_ << "] fine approach to '" << g.goal << "' (" << to_goal << " m)");
  }
  if (!g.approach && (!g.trajectory_valid || correction_ || now - g.trajectory_time > 2.0))
    planTrajectory(now);
  correction_ = false;
  publishReference(now);
  if (g.approach && have_base_status_ && base_status_.at_goal)
    return finish(true, "", now);
  publishFeedback(now);
}

bool NavigatorRos::planMissionNow(double now)
{
  ActiveGoal& g = *active_;
  MissionPlan plan = planMission(*queries_, *pose_, g.goal, params_.mission);
  if (!plan.mission)
  {
    finish(false, plan.error, now);
    return false;
  }
  g.mission = std::move(plan.mission);
  g.progress = MissionProgress();
  g.trajectory_valid = false;
  g.approach = false;
  std::string nodes, lamps;
  for (const auto& n : queries_->nodeIds(g.mission->path))
    nodes += (nodes.empty() ? "" : " ") + n;
  for (const auto& l : queries_->lampIds(g.mission->path))
    lamps += (lamps.empty() ? "" : " ") + l;
  ROS_INFO_STREAM("[" << name_ << "] mission to '" << g.goal << "': " << g.mission->path.length << " m via [" << nodes
                      << "], lamps [" << lamps << "], " << g.mission->steps.size() << " steps");
  publishPath();
  return true;
}

void NavigatorRos::updateProgress()
{
  ActiveGoal& g = *active_;
  const MissionProgress before = g.progress;
  advanceProgress(*queries_, *g.mission, *pose_, g.progress);
  const auto& lamps = g.mission->path.lamps;
  for (int i = before.lamps_passed; i < g.progress.lamps_passed && i < static_cast<int>(lamps.size()); ++i)
  {
    const std::string& id = queries_->map().lamps[lamps[i]].id;
    g.passed.push_back(id);
    ROS_INFO_STREAM("[" << name_ << "] lamp passed: " << id << " (" << g.passed.size() << " of " << lamps.size()
                        << (identified_.count(id) ? ", identified)" : ", NOT identified)"));
  }
  if (g.progress.step != before.step && g.progress.step < static_cast<int>(g.mission->steps.size()))
  {
    const MissionStep& s = g.mission->steps[g.progress.step];
    g.behaviour = toString(s.behaviour);
    ROS_INFO_STREAM("[" << name_ << "] behaviour: " << g.behaviour << " to " << queries_->map().nodes[s.node].id);
    g.trajectory_valid = false;
    publishPath();
  }
  else if (before.step == 0 && g.behaviour == "waiting_for_localization" && !g.mission->steps.empty())
    g.behaviour = toString(g.mission->steps[g.progress.step].behaviour);
}

void NavigatorRos::planTrajectory(double now)
{
  ActiveGoal& g = *active_;
  g.trajectory = planHop(*queries_, *g.mission, g.progress, *pose_, cameraView(), processingRate(), params_.hop);
  g.trajectory_valid = g.trajectory.points.size() >= 2;
  g.trajectory_time = now;
  ++stats_.hops;
  if (!g.trajectory.warning.empty())
    ROS_WARN_STREAM_THROTTLE(5.0, "[" << name_ << "] " << g.trajectory.warning);
  if (!g.trajectory_valid)
    g.approach = true;  // nothing left to follow: the fine approach takes over
  publishPath();
}

void NavigatorRos::finish(bool arrived, const std::string& message, double now)
{
  ActiveGoal& g = *active_;
  NavigateResult r;
  r.arrived = arrived;
  r.message = message;
  r.lamps_passed = g.passed;
  for (const auto& id : g.passed)
    r.lamps_identified += identified_.count(id) ? 1 : 0;
  r.duration = now - g.start;
  r.dead_reckoned_distance = last_correction_pose_dist_;
  r.position_sigma = pose_sigma_;
  if (pose_ && queries_)
  {
    const int n = queries_->map().nodeIndex(g.goal);
    if (n >= 0)
    {
      const MapNode& node = queries_->map().nodes[n];
      r.position_error = std::hypot(node.x - pose_->x, node.y - pose_->y);
      r.yaw_error = node.yaw ? wrapAngle(pose_->yaw - *node.yaw) : 0.0;
    }
  }
  stats_.last_result = g.goal + ": " + (arrived ? "arrived" : message);
  if (arrived)
  {
    ++stats_.arrived;
    ROS_INFO_STREAM("[" << name_ << "] arrived at '" << g.goal << "': estimated error " << r.position_error * 1000.0
                        << " mm, " << r.yaw_error * 180.0 / M_PI << " deg, " << r.lamps_passed.size()
                        << " lamps passed in " << r.duration << " s");
    server_->setSucceeded(r);
  }
  else
  {
    ++stats_.aborted;
    ROS_ERROR_STREAM("[" << name_ << "] goal '" << g.goal << "' aborted: " << message);
    server_->setAborted(r, message);
  }
  if (g.high_resolution)
    requestResolution(params_.low_resolution);
  active_.reset();
  publishHold();
}

void NavigatorRos::publishReference(double now)
{
  const ActiveGoal& g = *active_;
  BaseReference ref;
  ref.header.stamp = ros::Time(now);
  ref.header.frame_id = params_.map_frame;
  ref.goal = toPose2D(g.mission->goal.x, g.mission->goal.y, g.mission->goal.yaw);
  ref.position_tolerance = params_.position_tolerance;
  ref.yaw_tolerance = params_.yaw_tolerance;
  if (g.approach)
  {
    ref.mode = BaseReference::APPROACH;
    ref.speed_limit = params_.hop.approach_speed;
  }
  else
  {
    ref.mode = BaseReference::TRACK;
    ref.speed_limit = 0.0;
    for (const TrajectoryPoint& p : g.trajectory.points)
    {
      ref.path.push_back(toPose2D(p.x, p.y, p.yaw));
      ref.speed.push_back(p.speed);
      ref.speed_limit = std::max(ref.speed_limit, p.speed);
    }
  }
  reference_pub_.publish(ref);
}

void NavigatorRos::publishHold()
{
  BaseReference ref;
  ref.header.stamp = ros::Time::now();
  ref.header.frame_id = params_.map_frame;
  ref.mode = BaseReference::HOLD;
  reference_pub_.publish(ref);
  last_hold_ = ref.header.stamp.toSec();
}

void NavigatorRos::publishPath()
{
  nav_msgs::Path path;
  path.header.stamp = ros::Time::now();
  path.header.frame_id = params_.map_frame;
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  markers.markers.push_back(clear);
  if (active_ && active_->mission)
  {
    const ActiveGoal& g = *active_;
    auto add = [&path](double x, double y, double yaw) {
      geometry_msgs::PoseStamped p;
      p.header = path.header;
      p.pose.position.x = x;
      p.pose.position.y = y;
      p.pose.orientation = tf2::toMsg(tf2::Quaternion(tf2::Vector3(0, 0, 1), yaw));
      path.poses.push_back(p);
    };
    for (const TrajectoryPoint& p : g.trajectory.points)
      add(p.x, p.y, p.yaw);
    for (int i : remainingNodes())
    {
      const MapNode& n = queries_->map().nodes[i];
      add(n.x, n.y, n.yaw.value_or(0.0));
    }
    const auto& lamps = g.mission->path.lamps;
    for (std::size_t i = g.progress.lamps_passed; i < lamps.size(); ++i)
    {
      const MapLamp& l = queries_->map().lamps[lamps[i]];
      visualization_msgs::Marker m;
      m.header = path.header;
      m.ns = "lamps_ahead";
      m.id = static_cast<int>(i);
      m.type = visualization_msgs::Marker::CUBE;
      m.pose.position.x = l.x;
      m.pose.position.y = l.y;
      m.pose.position.z = l.z;
      m.pose.orientation = tf2::toMsg(tf2::Quaternion(tf2::Vector3(0, 0, 1), l.yaw));
      m.scale.x = l.length + 0.1;
      m.scale.y = l.width + 0.1;
      m.scale.z = 0.02;
      const bool next = static_cast<int>(i) == g.progress.lamps_passed;
      m.color.r = next ? 1.0f : 0.2f;
      m.color.g = next ? 0.4f : 0.6f;
      m.color.b = next ? 0.0f : 1.0f;
      m.color.a = 0.6f;
      markers.markers.push_back(m);
    }
  }
  path_pub_.publish(path);
  markers_pub_.publish(markers);
}

std::vector<int> NavigatorRos::remainingNodes() const
{
  std::vector<int> nodes;
  const ActiveGoal& g = *active_;
  if (!g.mission)
    return nodes;
  const auto& steps = g.mission->steps;
  for (std::size_t i = g.progress.step; i < steps.size(); ++i)
    if (steps[i].node >= 0 && (nodes.empty() || nodes.back() != steps[i].node))
      nodes.push_back(steps[i].node);
  return nodes;
}

double NavigatorRos::distanceToGo() const
{
  if (!pose_)
    return 0.0;
  double d = 0.0;
  double x = pose_->x, y = pose_->y;
  for (int i : remainingNodes())
  {
    const MapNode& n = queries_->map().nodes[i];
    d += std::hypot(n.x - x, n.y - y);
    x = n.x;
    y = n.y;
  }
  return d;
}

void NavigatorRos::publishFeedback(double now)
{
  if (now - last_feedback_ < 1.0 / params_.feedback_rate)
    return;
  last_feedback_ = now;
  const ActiveGoal& g = *active_;
  NavigateFeedback f;
  f.behaviour = g.behaviour;
  if (g.mission)
  {
    const auto& steps = g.mission->steps;
    if (g.progress.step < static_cast<int>(steps.size()) && steps[g.progress.step].node >= 0)
      f.next_node = queries_->map().nodes[steps[g.progress.step].node].id;
    const auto& lamps = g.mission->path.lamps;
    if (g.progress.lamps_passed < static_cast<int>(lamps.size()))
      f.next_lamp = queries_->map().lamps[lamps[g.progress.lamps_passed]].id;
    f.distance_to_go = distanceToGo();
  }
  f.lamps_passed = g.passed;
  f.resolution = resolution_;
  f.speed_limit = 0.0;
  if (g.approach)
    f.speed_limit = params_.hop.approach_speed;
  else
    for (const TrajectoryPoint& p : g.trajectory.points)
      f.speed_limit = std::max(f.speed_limit, p.speed);
  if (have_base_status_)
  {
    static const char* kStates[] = { "holding", "tracking", "approaching", "stopping" };
    f.base_state = base_status_.state <= 3 ? kStates[base_status_.state] : "unknown";
    f.stop_reason = base_status_.reason == "idle" ? "" : base_status_.reason;
  }
  f.localization_state = have_status_ ? status_.state : static_cast<uint8_t>(LocalizationStatus::LOST);
  server_->publishFeedback(f);
}

void NavigatorRos::requestResolution(const std::string& mode)
{
  if (resolution_busy_.exchange(true))
  {
    ROS_WARN_STREAM("[" << name_ << "] camera/set_resolution still busy: " << mode << " not requested");
    return;
  }
  if (resolution_thread_.joinable())
    resolution_thread_.join();
  const double timeout = params_.resolution_timeout;
  resolution_thread_ = std::thread([this, mode, timeout]() {
    ros::ServiceClient client = nh_.serviceClient<SetResolution>("camera/set_resolution");
    SetResolution srv;
    srv.request.mode = mode;
    std::string problem;
    if (!client.waitForExistence(ros::Duration(timeout)))
      problem = "service " + client.getService() + " not available";
    else if (!client.call(srv))
      problem = "the call failed";
    else if (!srv.response.success)
      problem = srv.response.message;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (problem.empty())
      {
        resolution_ = mode;
        ROS_INFO_STREAM("[" << name_ << "] resolution " << mode << ": " << srv.response.width << "x"
                            << srv.response.height << " at " << srv.response.frame_rate << " fps");
      }
      else
      {
        ++stats_.resolution_failures;
        ROS_WARN_STREAM("[" << name_ << "] camera/set_resolution " << mode << ": " << problem
                            << "; going on at the current resolution (" << resolution_ << ")");
      }
    }
    resolution_busy_ = false;
  });
}

void NavigatorRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!errors_.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "refusing goals: " + errors_.front());
  else if (active_ && active_->unlocalized_since >= 0.0)
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "goal '" + active_->goal + "' waiting for localization");
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, active_ ? "driving to '" + active_->goal + "'" : "idle");
  const ProcessingRate r = processingRate();
  stat.add("processed image rate (Hz)", r.frame_rate);
  stat.add("image to lamps delay (s)", r.processing_delay);
  stat.add("resolution", resolution_);
  stat.add("goals", stats_.goals);
  stat.add("arrived", stats_.arrived);
  stat.add("aborted", stats_.aborted);
  stat.add("preempted or cancelled", stats_.preempted);
  stat.add("re-plans", stats_.replans);
  stat.add("hop trajectories", stats_.hops);
  stat.add("resolution switch failures", stats_.resolution_failures);
  stat.add("last result", stats_.last_result);
}

}  // namespace ceiling_lamp_nav
