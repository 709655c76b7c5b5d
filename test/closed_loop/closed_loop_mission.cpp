// Closed-loop missions on the simulator: robot.launch capture:=false (vision, localization,
// odometry, navigator, base controller) drives the SimNodelet through cmd_vel. One gtest node,
// configured by its .test file:
//   ~goal                 goal node; ~send_via: action (default), topic (navigate/goal_node) or
//                         move_base_simple (rviz's 2D Nav Goal: a click 0.5 m from the node)
//   ~send_early           send the goal before the localization publishes (it must be kept)
//   ~expect_arrived       true: the goal must end arrived within ~max_position_error (m) and
//                         ~max_yaw_error_deg of the goal node's pose, measured on ground truth,
//                         with 0 mislabelled lamps and every lamp of the path identified at least once
//                         false: it must end not arrived, the message containing ~expect_message
//   ~event                none | preempt | cancel | emergency_stop | stale_localization (the
//                         localization unloaded, then loaded again: the goal must resume), after
//                         ~event_after_lamps lamps passed (feedback); preempt sends ~preempt_goal
//   ~map_file             the map of the navigator (for the goal poses)
//   ~time_limit           sim seconds for the whole mission
#include "ceiling_lamp_nav/NavigateAction.h"
#include "ceiling_lamp_nav/bag/run_collector.h"
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/map/topological_map.h"

#include <actionlib/client/simple_action_client.h>
#include <gtest/gtest.h>
#include <nodelet/NodeletLoad.h>
#include <nodelet/NodeletUnload.h>
#include <ros/ros.h>
#include <geometry_msgs/PoseStamped.h>
#include <std_msgs/Bool.h>
#include <std_msgs/String.h>

#include <cmath>
#include <functional>
#include <mutex>
#include <set>

namespace
{
using namespace ceiling_lamp_nav;
using Client = actionlib::SimpleActionClient<NavigateAction>;
ros::AsyncSpinner* g_spinner = nullptr;  // stopped before the fixture goes: no callback into a dead object

struct Config
{
  std::string goal, send_via = "action", expect_message, event = "none", preempt_goal, map_file, manager;
  bool expect_arrived = true, send_early = false;
  int event_after_lamps = 1;
  double max_position_error = 0.01, max_yaw_error_deg = 1.0, time_limit = 400.0;
};

Config readConfig()
{
  ros::NodeHandle p("~");
  Config c;
  p.getParam("goal", c.goal);
  p.param("send_via", c.send_via, c.send_via);
  p.param("send_early", c.send_early, c.send_early);
  p.param("expect_arrived", c.expect_arrived, c.expect_arrived);
  p.param("expect_message", c.expect_message, c.expect_message);
  p.param("event", c.event, c.event);
  p.param("event_after_lamps", c.event_after_lamps, c.event_after_lamps);
  p.param("preempt_goal", c.preempt_goal, c.preempt_goal);
  p.param("map_file", c.map_file, c.map_file);
  p.param("manager", c.manager, std::string("robot_manager"));
  p.param("max_position_error", c.max_position_error, c.max_position_error);
  p.param("max_yaw_error_deg", c.max_yaw_error_deg, c.max_yaw_error_deg);
  p.param("time_limit", c.time_limit, c.time_limit);
  return c;
}

class ClosedLoop : public ::testing::Test
{
protected:
  ClosedLoop() : collector_(nh_), client_(nh_, "navigate", false)
  {
    result_sub_ = nh_.subscribe("navigate/result", 10, &ClosedLoop::resultCb, this);
    feedback_sub_ = nh_.subscribe("navigate/feedback", 50, &ClosedLoop::feedbackCb, this);
    lamps_sub_ = nh_.subscribe("lamps", 50, &ClosedLoop::lampsCb, this);
    goal_pub_ = nh_.advertise<std_msgs::String>("navigate/goal_node", 2, true);
    click_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("move_base_simple/goal", 2, true);
    estop_pub_ = nh_.advertise<std_msgs::Bool>("emergency_stop", 2, true);
  }

  ~ClosedLoop() override
  {
    if (g_spinner)
      g_spinner->stop();
  }

  void resultCb(const NavigateActionResultConstPtr& r)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    results_.push_back(*r);
  }
  void feedbackCb(const NavigateActionFeedbackConstPtr& f)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    feedback_ = f->feedback;
    ++feedbacks_;
  }
  void lampsCb(const LampArrayConstPtr& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& l : m->lamps)
      if (!l.id.empty())
        identified_.insert(l.id);
  }

  //! Waits (sim time) until `done` holds or `limit` s passed; false on timeout.
  bool waitFor(const std::function<bool()>& done, double limit)
  {
    const ros::Time end = ros::Time::now() + ros::Duration(limit);
    while (ros::ok() && ros::Time::now() < end)
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (done())
          return true;
      }
      ros::WallDuration(0.02).sleep();
    }
    return false;
  }

  void send(const std::string& goal, const std::string& via)
  {
    if (via == "move_base_simple")
    {
      const auto loaded = loadMap(map_file_);
      ASSERT_TRUE(loaded.ok() && loaded.map->node(goal)) << "no node " << goal << " in " << map_file_;
      geometry_msgs::PoseStamped click;
      click.header.frame_id = "map";
      click.header.stamp = ros::Time(0);
      click.pose.position.x = loaded.map->node(goal)->x + 0.3;
      click.pose.position.y = loaded.map->node(goal)->y - 0.4;
      click.pose.orientation.w = 1.0;
      click_pub_.publish(click);
    }
    else if (via == "topic")
    {
      std_msgs::String s;
      s.data = goal;
      goal_pub_.publish(s);
    }
    else
    {
      NavigateGoal g;
      g.goal_node = goal;
      client_.sendGoal(g);
    }
  }

  //! Ground-truth speed (m/s) over the last `window` s.
  double truthSpeed(double window)
  {
    const auto data = collector_.runData();
    if (data.truth.size() < 2)
      return 0.0;
    const auto& b = data.truth.back();
    for (auto it = data.truth.rbegin(); it != data.truth.rend(); ++it)
      if (b.t - it->t >= window)
        return std::hypot(b.x - it->x, b.y - it->y) / (b.t - it->t);
    return 0.0;
  }

  void unloadLocalization(const std::string& manager)
  {
    nodelet::NodeletUnload srv;
    srv.request.name = "/localization";
    ASSERT_TRUE(ros::service::call("/" + manager + "/unload_nodelet", srv) && srv.response.success)
        << "could not unload /localization from /" << manager;
  }

  //! Loads the localization nodelet again, started at the ground truth's pose (the robot stood
  //! still since it went away, so that is where it is).
  void reloadLocalization(const std::string& manager)
  {
    const auto data = collector_.runData();
    ASSERT_FALSE(data.truth.empty());
    const auto& t = data.truth.back();
    ros::param::set("/localization/start_pose", std::vector<double>{ t.x, t.y, t.yaw });
    nodelet::NodeletLoad srv;
    srv.request.name = "/localization";
    srv.request.type = "ceiling_lamp_nav/LocalizationNodelet";
    ASSERT_TRUE(ros::service::call("/" + manager + "/load_nodelet", srv) && srv.response.success)
        << "could not load /localization into /" << manager;
  }

  void stopEvent(const Config& c);
  bool runEvent(const Config& c);
  void checkArrival(const Config& c, const NavigateResult& r, double t0);

  ros::NodeHandle nh_;
  RunCollector collector_;
  Client client_;
  ros::Subscriber result_sub_, feedback_sub_, lamps_sub_;
  ros::Publisher goal_pub_, click_pub_, estop_pub_;
  std::string map_file_;
  std::mutex mutex_;
  std::vector<NavigateActionResult> results_;
  NavigateFeedback feedback_;
  std::size_t feedbacks_ = 0;
  std::set<std::string> identified_;
};

//! The stop events: the robot must stop and stay stopped, the goal must stay active.
void ClosedLoop::stopEvent(const Config& c)
{
  if (c.event == "emergency_stop")
  {
    std_msgs::Bool b;
    b.data = true;
    estop_pub_.publish(b);
  }
  else
    unloadLocalization(c.manager);
  // the stop: localization_timeout (1.5 s) for a stale status, then 0.8 m/s at 0.8 m/s^2 in 1 s,
  // plus the base's lag
  ros::Duration(4.0).sleep();
  EXPECT_LT(truthSpeed(1.0), 0.01) << c.event << ": the robot did not stop";
  ros::Duration(2.0).sleep();
  EXPECT_LT(truthSpeed(2.0), 0.005) << c.event << ": the robot moved while stopped";
  std::lock_guard<std::mutex> lock(mutex_);
  EXPECT_FALSE(feedback_.stop_reason.empty()) << "the feedback does not report the stop";
  EXPECT_TRUE(results_.empty()) << "the goal ended on the stop: " << results_.front().result.message;
}

//! Runs ~event once enough lamps are passed; true when the test ends with it.
bool ClosedLoop::runEvent(const Config& c)
{
  EXPECT_TRUE(waitFor([&] { return static_cast<int>(feedback_.lamps_passed.size()) >= c.event_after_lamps; },
                      c.time_limit))
      << "never passed " << c.event_after_lamps << " lamps; behaviour " << feedback_.behaviour;
  if (c.event == "preempt")
    send(c.preempt_goal, "action");
  else if (c.event == "cancel")
  {
    client_.cancelAllGoals();
    EXPECT_TRUE(waitFor([&] { return !results_.empty(); }, 10.0)) << "no result after cancel";
    EXPECT_TRUE(results_.empty() || !results_.back().result.arrived);
    ros::Duration(3.0).sleep();
    EXPECT_LT(truthSpeed(1.0), 0.01) << "the robot did not stop after cancel";
    return true;
  }
  else if (c.event == "emergency_stop" || c.event == "stale_localization")
  {
    stopEvent(c);
    if (c.event == "stale_localization")
      reloadLocalization(c.manager);  // the goal resumes once localized again
    else
    {
      std_msgs::Bool b;
      b.data = false;
      estop_pub_.publish(b);
    }
  }
  return false;
}

//! The arrival: final pose on ground truth, labels, every lamp of the path identified.
void ClosedLoop::checkArrival(const Config& c, const NavigateResult& r, double t0)
{
  const std::string goal = c.event == "preempt" ? c.preempt_goal : c.goal;
  ros::Duration(0.5).sleep();
  const auto loaded = loadMap(c.map_file);
  ASSERT_TRUE(loaded.ok());
  const MapNode* node = loaded.map->node(goal);
  ASSERT_TRUE(node && node->yaw);
  const auto data = collector_.runData();
  ASSERT_FALSE(data.truth.empty());
  const auto& truth = data.truth.back();
  const double pos = std::hypot(truth.x - node->x, truth.y - node->y);
  const double yaw = std::fabs(wrapAngle(truth.yaw - *node->yaw)) * 180.0 / M_PI;
  const auto score = scoreRun(data);
  std::printf("closed loop %s: position error %.1f mm, yaw error %.2f deg, lamps passed %zu, mislabelled %zu, "
              "time %.1f s (estimate says %.1f mm, %.1f m dead-reckoned)\n",
              goal.c_str(), pos * 1000.0, yaw, r.lamps_passed.size(), score.lamps.wrong, ros::Time::now().toSec() - t0,
              r.position_error * 1000.0, r.dead_reckoned_distance);
  EXPECT_LE(pos, c.max_position_error);
  EXPECT_LE(yaw, c.max_yaw_error_deg);
  if (!r.lamps_passed.empty())
  {
    EXPECT_TRUE(score.lamps.has_truth) << "no ground_truth/lamps to check the labels against";
  }
  EXPECT_EQ(score.lamps.wrong, 0u);
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& id : r.lamps_passed)
    EXPECT_TRUE(identified_.count(id)) << "lamp " << id << " on the path was never identified";
}

TEST_F(ClosedLoop, Mission)
{
  const Config c = readConfig();
  ASSERT_FALSE(c.goal.empty()) << "~goal not set";
  map_file_ = c.map_file;
  ASSERT_TRUE(client_.waitForServer(ros::Duration(60.0))) << "no navigate action server";
  if (!c.send_early)
  {
    ASSERT_TRUE(waitFor([&] { return collector_.counts().poses > 3; }, 60.0)) << "the localization publishes no pose";
  }
  send(c.goal, c.send_via);
  const double t0 = ros::Time::now().toSec();
  if (c.event != "none" && runEvent(c))
    return;
  ASSERT_FALSE(HasFatalFailure());
  const std::size_t expected_results = c.event == "preempt" ? 2 : 1;
  ASSERT_TRUE(waitFor([&] { return results_.size() >= expected_results; }, c.time_limit))
      << "no result within " << c.time_limit << " s; behaviour " << feedback_.behaviour << ", " << feedback_.distance_to_go
      << " m to go";
  const NavigateResult r = results_.back().result;
  if (c.event == "preempt")
  {
    EXPECT_FALSE(results_.front().result.arrived) << "the preempted goal did not end preempted";
  }
  if (!c.expect_arrived)
  {
    EXPECT_FALSE(r.arrived);
    EXPECT_NE(r.message.find(c.expect_message), std::string::npos) << "message: " << r.message;
    return;
  }
  ASSERT_TRUE(r.arrived) << r.message;
  checkArrival(c, r, t0);
}

}  // namespace

int main(int argc, char** argv)
{
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "closed_loop_mission");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  g_spinner = &spinner;
  const int rc = RUN_ALL_TESTS();
  ros::shutdown();
  return rc;
}
