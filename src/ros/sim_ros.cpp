#include "ceiling_lamp_nav/ros/sim_ros.h"

#include "ceiling_lamp_nav/ros/conversions.h"

#include <rosgraph_msgs/Clock.h>

#include <ros/master.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace ceiling_lamp_nav
{

// --- SimRos ------------------------------------------------------------------------------------

SimRos::SimRos(ros::NodeHandle nh, ros::NodeHandle pnh)
  : nh_(nh), pnh_(pnh), it_(nh), diagnostics_(nh, pnh)
{
  pnh_.param("map_frame", names_.map_frame, names_.map_frame);
  pnh_.param("base_frame", names_.base_frame, names_.base_frame);
  pnh_.param("camera_frame", names_.camera_frame, names_.camera_frame);
  pnh_.param("ground_truth_frame", names_.ground_truth_frame, names_.ground_truth_frame);
  pnh_.param("left_wheel_joint", names_.left_joint, names_.left_joint);
  pnh_.param("right_wheel_joint", names_.right_joint, names_.right_joint);
  bool scripted = false;
  pnh_.param("scripted", scripted, false);
  pnh_.param("publish_clock", publish_clock_, false);
  pnh_.param("rate", rate_, 1.0);
  pnh_.param("tick_period", period_, 0.01);
  pnh_.param("cmd_vel_timeout", cmd_timeout_, 0.5);
  std::string scenario_file, package_root;
  pnh_.param("scenario", scenario_file, std::string());
  pnh_.param("package_root", package_root, std::string());
  int seed = -1;
  pnh_.param("seed", seed, -1);
  readWaitParams();
  if (!(rate_ > 0.0) || !std::isfinite(rate_))
  {
    ROS_ERROR("sim: ~rate must be > 0 (sim seconds per wall second), got %g; using 1", rate_);
    rate_ = 1.0;
  }
  if (!(period_ > 0.0) || period_ > 1.0)
  {
    ROS_ERROR("sim: ~tick_period must be in (0, 1] s, got %g; using 0.01", period_);
    period_ = 0.01;
  }
  if (scenario_file.empty())
  {
    ROS_ERROR("sim: ~scenario is not set: give a scenario file (e.g. test/regression/faculty_corridor.yaml); "
              "the simulator does nothing");
    return;
  }
  try
  {
    std::vector<std::string> roots;
    if (!package_root.empty())
      roots.push_back(package_root);
    sim_ = std::make_unique<Simulator>(loadScenario(scenario_file, roots, seed));
  }
  catch (const std::exception& e)
  {
    ROS_ERROR("sim: cannot load ~scenario '%s':\n%s\nthe simulator does nothing", scenario_file.c_str(), e.what());
    return;
  }
  sim_->setScripted(scripted);

  camera_pub_ = it_.advertiseCamera("camera/image_raw", 2);
  joint_pub_ = nh_.advertise<sensor_msgs::JointState>("joint_states", 20);
  truth_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("ground_truth/pose", 20);
  truth_lamps_pub_ = nh_.advertise<LampArray>("ground_truth/lamps", 5);
  if (publish_clock_)
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
  if (!scripted)
    cmd_sub_ = nh_.subscribe("cmd_vel", 5, &SimRos::cmdVelCb, this);
  resolution_srv_ = nh_.advertiseService("camera/set_resolution", &SimRos::setResolutionCb, this);

  diagnostics_.setHardwareID("ceiling_lamp_nav simulator");
  diagnostics_.add("simulated camera", this, &SimRos::diagnose);
  timer_ = nh_.createWallTimer(ros::WallDuration(period_), &SimRos::tickCb, this);
  ROS_INFO("sim: scenario '%s' (map %s, %zu lamps), %s, camera %s %dx%d at %.1f fps, %s",
           sim_->scenario().name.c_str(), sim_->scenario().map_file.c_str(), sim_->scenario().map.lamps.size(),
           scripted ? "scripted path" : "driven by cmd_vel", sim_->camera().mode().name.c_str(),
           sim_->camera().mode().width, sim_->camera().mode().height, sim_->camera().mode().fps,
           publish_clock_ ? "publishing /clock" : "real time");
}

SimRos::~SimRos()
{
  timer_.stop();
}

ros::Time SimRos::toRos(double sim_t) const
{
  if (publish_clock_)
    return ros::Time(sim_t);
  return ros_start_ + ros::Duration(sim_t - sim_start_);
}

void SimRos::cmdVelCb(const geometry_msgs::TwistConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!sim_)
    return;
  if (!std::isfinite(msg->linear.x) || !std::isfinite(msg->angular.z))
  {
    ROS_WARN_THROTTLE(2.0, "sim: cmd_vel with a non-finite velocity ignored");
    return;
  }
  sim_->setCommand(msg->linear.x, msg->angular.z);
  last_cmd_t_ = sim_->time();
}

bool SimRos::setResolutionCb(SetResolution::Request& req, SetResolution::Response& res)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!sim_)
  {
    res.success = false;
    res.message = "simulator has no scenario loaded";
    return true;
  }
  res.success = sim_->camera().setMode(req.mode, sim_->time());
  if (res.success)
    res.message = "mode " + req.mode;
  else
  {
    std::string known;
    for (const CameraMode& m : sim_->camera().modes())
      known += (known.empty() ? "" : ", ") + m.name;
    res.message = "unknown mode '" + req.mode + "' (configured: " + known + ")";
  }
  res.width = static_cast<uint32_t>(sim_->camera().mode().width);
  res.height = static_cast<uint32_t>(sim_->camera().mode().height);
  res.frame_rate = sim_->camera().mode().fps;
  ROS_INFO("sim: camera/set_resolution '%s': %s (%ux%u at %.1f fps)", req.mode.c_str(), res.message.c_str(),
           res.width, res.height, res.frame_rate);
  return true;
}

void SimRos::readWaitParams()
{
  std::string wait_for;
  pnh_.param("wait_for_subscribers", wait_for, std::string());
  std::replace(wait_for.begin(), wait_for.end(), ',', ' ');
  std::istringstream topics(wait_for);
  for (std::string topic; topics >> topic;)
    wait_for_.push_back(nh_.resolveName(topic));
  pnh_.param("wait_timeout", wait_timeout_, 30.0);
  if (!(wait_timeout_ >= 0.0) || !std::isfinite(wait_timeout_))
  {
    ROS_ERROR("sim: ~wait_timeout must be >= 0 (wall s), got %g; using 30", wait_timeout_);
    wait_timeout_ = 30.0;
  }
}

bool SimRos::subscribersReady(std::string* missing) const
{
  missing->clear();
  if (wait_for_.empty())
    return true;
  // The master's view: topic -> nodes subscribed to it.
  std::set<std::string> subscribed;
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  if (ros::master::execute("getSystemState", args, result, payload, false) &&
      payload.getType() == XmlRpc::XmlRpcValue::TypeArray && payload.size() >= 2)
  {
    XmlRpc::XmlRpcValue& subs = payload[1];
    for (int i = 0; i < subs.size(); ++i)
      if (subs[i].getType() == XmlRpc::XmlRpcValue::TypeArray && subs[i].size() >= 2 && subs[i][1].size() > 0)
        subscribed.insert(static_cast<std::string>(subs[i][0]));
  }
  for (const std::string& topic : wait_for_)
  {
    // The sim's own topics need a connection, so that the first message is not lost.
    bool ok;
    if (topic == joint_pub_.getTopic())
      ok = joint_pub_.getNumSubscribers() > 0;
    else if (topic == camera_pub_.getTopic())
      ok = camera_pub_.getNumSubscribers() > 0;
    else
      ok = subscribed.count(topic) > 0;
    if (!ok)
      *missing += (missing->empty() ? "" : ", ") + topic;
  }
  return missing->empty();
}

bool SimRos::readyToStart(const ros::WallTime& now)
{
  if (wait_for_.empty())
    return true;
  if (wait_start_.isZero())
    wait_start_ = now;
  if (!last_wait_check_.isZero() && (now - last_wait_check_).toSec() < 0.1)
    return false;
  last_wait_check_ = now;
  std::string missing;
  if (subscribersReady(&missing))
  {
    ROS_INFO("sim: every topic in ~wait_for_subscribers has a subscriber after %.1f s; the simulation starts",
             (now - wait_start_).toSec());
    return true;
  }
  const double waited = (now - wait_start_).toSec();
  if (waited >= wait_timeout_)
  {
    ROS_WARN("sim: still no subscriber on %s after %.1f s (~wait_timeout); the simulation starts anyway",
             missing.c_str(), waited);
    return true;
  }
  ROS_INFO_THROTTLE(5.0, "sim: waiting for a subscriber on %s before the simulation starts", missing.c_str());
  return false;
}

void SimRos::publishDue(double sim_t)
{
  while (!pending_.empty() && pending_.front().publish_time <= sim_t + 1e-9)
  {
    Pending& p = pending_.front();
    camera_pub_.publish(p.image, p.info);
    truth_lamps_pub_.publish(p.lamps);
    ++frames_published_;
    ++frames_since_diag_;
    pending_.pop_front();
  }
}

void SimRos::tickCb(const ros::WallTimerEvent&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!sim_)
    return;
  const ros::WallTime now = ros::WallTime::now();
  if (!started_)
  {
    if (!readyToStart(now))
      return;
    started_ = true;
    wall_start_ = now;
    sim_start_ = sim_->time();
    ros_start_ = ros::Time::now();
    last_diag_ = now;
    tf_static_.sendTransform(
        isometryToTransform(sim_->camera().baseTCamera(), toRos(sim_start_), names_.base_frame, names_.camera_frame));
  }
  double target = sim_start_ + (now - wall_start_).toSec() * rate_;
  // Never more than half a second of sim time per tick: when rendering cannot keep up the
  // simulation slows down instead of the callback growing without bound.
  const double limit = sim_->time() + 0.5;
  if (target > limit)
  {
    ROS_WARN_THROTTLE(5.0, "sim: rendering cannot keep up with ~rate %.2f; simulated time runs slower", rate_);
    wall_start_ += ros::WallDuration((target - limit) / rate_);
    target = limit;
  }
  while (true)
  {
    const Simulator::NextEvents next = sim_->nextEvents();
    const double tn = next.t;
    if (tn > target)
      break;
    if (!sim_->scripted() && tn - last_cmd_t_ > cmd_timeout_)
      sim_->setCommand(0.0, 0.0);
    sim_->advanceTo(tn);
    publishDue(tn);
    if (publish_clock_)
    {
      rosgraph_msgs::ClockPtr c(new rosgraph_msgs::Clock);
      c->clock = ros::Time(tn);
      clock_pub_.publish(c);
    }
    const ros::Time stamp = toRos(tn);
    if (next.encoder)
    {
      const EncoderSample s = sim_->sampleEncoders();
      sensor_msgs::JointStatePtr js(new sensor_msgs::JointState);
      encoderToMsg(s, stamp, names_, *js);
      joint_pub_.publish(js);
      geometry_msgs::PoseStampedPtr gt(new geometry_msgs::PoseStamped);
      gt->header.stamp = stamp;
      gt->header.frame_id = names_.map_frame;
      poseToMsg(s.truth, gt->pose);
      truth_pub_.publish(gt);
      geometry_msgs::TransformStamped t;
      t.header = gt->header;
      t.child_frame_id = names_.ground_truth_frame;
      t.transform.translation.x = gt->pose.position.x;
      t.transform.translation.y = gt->pose.position.y;
      t.transform.rotation = gt->pose.orientation;
      tf_.sendTransform(t);
    }
    if (next.frame)
    {
      Pending p;
      p.image = newImageMsg(sim_->camera(), names_.camera_frame);
      const FrameInfo f = sim_->captureFrame(p.image->data.data(), p.image->step);
      if (f.dropped)
        continue;  // lost on the camera link
      p.image->header.stamp = toRos(f.capture_time);
      p.image->header.seq = static_cast<uint32_t>(f.seq);
      p.info = cameraInfoMsg(sim_->camera().model(f.mode), p.image->header);
      p.lamps.reset(new LampArray);
      frameTruthToMsg(f, p.image->header, *p.lamps);
      p.publish_time = f.publish_time;
      pending_.push_back(p);
      publishDue(tn);
    }
  }
  sim_->advanceTo(target);
  publishDue(target);
  const double since = (now - last_diag_).toSec();
  if (since >= 1.0)
  {
    measured_fps_ = frames_since_diag_ / since;
    frames_since_diag_ = 0;
    last_diag_ = now;
  }
  diagnostics_.update();
}

void SimRos::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  // Called from diagnostics_.update() inside tickCb, with mutex_ held.
  if (!sim_)
  {
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "no scenario loaded");
    return;
  }
  const CameraMode& m = sim_->camera().mode();
  stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "simulating");
  stat.add("scenario", sim_->scenario().name);
  stat.add("mode", m.name);
  stat.add("resolution", std::to_string(m.width) + "x" + std::to_string(m.height));
  stat.add("configured frame rate (Hz)", m.fps);
  stat.add("published frame rate (Hz, wall)", measured_fps_);
  stat.add("frames published", frames_published_);
  stat.add("frames waiting for their delay", pending_.size());
  stat.add("exposure time (s)", sim_->camera().exposureTime());
  stat.add("sim time (s)", sim_->time());
  stat.add("scripted", sim_->scripted());
  stat.add("path done", sim_->pathDone());
}

}  // namespace ceiling_lamp_nav
