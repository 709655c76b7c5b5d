// mission_runner: sends one goal to the navigator's `navigate` action and reports the mission
// as it goes: behaviour changes, lamps passed (with their ids), resolution switches, stops of the
// base; at the end one line
//   reached lab_door: position error 4 mm, yaw error 0.21 deg, lamps passed 5, mislabelled 0, time 61.2 s
// with the errors measured against the simulator's ground truth (ground_truth/pose) and the
// mislabelled lamps scored like score_run (ground_truth/lamps). Exit status 0 when the goal was
// reached within ~max_position_error and ~max_yaw_error_deg with no mislabelled lamp, else 1;
// also written to ~status_file (status, then the line). Used by demo.launch.
#include "ceiling_lamp_nav/NavigateAction.h"
#include "ceiling_lamp_nav/bag/run_collector.h"
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/map/topological_map.h"

#include <actionlib/client/simple_action_client.h>
#include <ros/ros.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>

namespace
{
using ceiling_lamp_nav::NavigateAction;
using ceiling_lamp_nav::NavigateFeedbackConstPtr;

struct Options
{
  std::string goal = "lab_door", map_file, status_file;
  double server_timeout = 60.0;  // wall s
  double max_position_error = 0.01, max_yaw_error_deg = 1.0;
};

class MissionRunner
{
public:
  MissionRunner(ros::NodeHandle nh, const Options& o) : options_(o), collector_(nh), client_(nh, "navigate", false) {}

  int run()
  {
    std::printf("mission: waiting for the navigate action server\n");
    std::fflush(stdout);
    if (!client_.waitForServer(ros::Duration(options_.server_timeout)))
      return finish(false, "the navigate action server did not come up in " + std::to_string(int(options_.server_timeout)) + " s");
    ceiling_lamp_nav::NavigateGoal goal;
    goal.goal_node = options_.goal;
    start_ = ros::Time::now();
    std::printf("mission: goal %s sent\n", options_.goal.c_str());
    std::fflush(stdout);
    client_.sendGoal(goal, {}, {}, [this](const NavigateFeedbackConstPtr& f) { feedback(*f); });
    while (ros::ok() && !client_.getState().isDone())
      ros::WallDuration(0.05).sleep();
    if (!ros::ok())
      return finish(false, "interrupted");
    const auto result = client_.getResult();
    if (!result || !result->arrived)
      return finish(false, "not arrived: " + (result ? result->message : client_.getState().getText()));
    ros::Duration(0.3).sleep();  // the last ground truth
    return report(*result);
  }

private:
  void feedback(const ceiling_lamp_nav::NavigateFeedback& f)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = (ros::Time::now() - start_).toSec();
    if (f.behaviour != behaviour_)
      std::printf("mission: t=%.1f s behaviour %s -> %s (next node %s)\n", t, behaviour_.empty() ? "(start)" : behaviour_.c_str(),
                  f.behaviour.c_str(), f.next_node.c_str());
    for (std::size_t i = passed_; i < f.lamps_passed.size(); ++i)
      std::printf("mission: t=%.1f s lamp %zu passed: %s (next %s, %.1f m to go, speed limit %.2f m/s)\n", t, i + 1,
                  f.lamps_passed[i].c_str(), f.next_lamp.empty() ? "none" : f.next_lamp.c_str(), f.distance_to_go,
                  f.speed_limit);
    if (f.resolution != resolution_)
      std::printf("mission: t=%.1f s resolution %s -> %s\n", t, resolution_.empty() ? "(start)" : resolution_.c_str(),
                  f.resolution.c_str());
    if (f.stop_reason != stop_reason_)
      std::printf("mission: t=%.1f s base %s%s\n", t, f.stop_reason.empty() ? "driving" : "stopped: ", f.stop_reason.c_str());
    behaviour_ = f.behaviour;
    passed_ = f.lamps_passed.size();
    resolution_ = f.resolution;
    stop_reason_ = f.stop_reason;
    std::fflush(stdout);
  }

  int report(const ceiling_lamp_nav::NavigateResult& r)
  {
    const auto loaded = ceiling_lamp_nav::loadMap(options_.map_file);
    const ceiling_lamp_nav::MapNode* node = loaded.ok() ? loaded.map->node(options_.goal) : nullptr;
    const auto data = collector_.runData();
    if (!node || !node->yaw || data.truth.empty())
      return finish(false, "no ground truth or goal pose to measure the arrival against");
    const auto& truth = data.truth.back();
    const double pos = std::hypot(truth.x - node->x, truth.y - node->y);
    const double yaw = std::fabs(ceiling_lamp_nav::wrapAngle(truth.yaw - *node->yaw)) * 180.0 / M_PI;
    const auto score = ceiling_lamp_nav::scoreRun(data);
    const int wrong = score.lamps.has_truth ? static_cast<int>(score.lamps.wrong) : -1;
    char line[400];
    std::snprintf(line, sizeof line,
                  "reached %s: position error %.1f mm, yaw error %.2f deg, lamps passed %zu, mislabelled %d, time %.1f s",
                  options_.goal.c_str(), pos * 1000.0, yaw, r.lamps_passed.size(), wrong, r.duration);
    std::printf("mission: estimate at the end: %.1f mm, %.2f deg from the goal (sigma %.1f mm), %u of %zu lamps identified, "
                "%.2f m dead-reckoned since the last lamp\n",
                r.position_error * 1000.0, r.yaw_error * 180.0 / M_PI, r.position_sigma * 1000.0, r.lamps_identified,
                r.lamps_passed.size(), r.dead_reckoned_distance);
    std::string failure;
    if (pos > options_.max_position_error)
      failure = "position error above ~max_position_error " + std::to_string(options_.max_position_error * 1000.0) + " mm";
    else if (yaw > options_.max_yaw_error_deg)
      failure = "yaw error above ~max_yaw_error_deg";
    else if (wrong != 0)
      failure = wrong < 0 ? "no lamp ground truth to check the labels" : "mislabelled lamps";
    return finish(failure.empty(), failure, line);
  }

  int finish(bool ok, const std::string& failure, const std::string& line = "")
  {
    const std::string text = line.empty() ? "mission " + options_.goal + " FAILED: " + failure : line;
    std::printf("%s\n", text.c_str());
    if (!ok && !line.empty())
      std::printf("mission: FAILED: %s\n", failure.c_str());
    std::fflush(stdout);
    if (!options_.status_file.empty())
    {
      std::ofstream f(options_.status_file);
      f << (ok ? 0 : 1) << "\n" << text << "\n";
    }
    return ok ? 0 : 1;
  }

  Options options_;
  ceiling_lamp_nav::RunCollector collector_;
  actionlib::SimpleActionClient<NavigateAction> client_;
  ros::Time start_;
  std::mutex mutex_;
  std::string behaviour_, resolution_, stop_reason_ = "";
  std::size_t passed_ = 0;
};

}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "mission_runner");
  ros::NodeHandle nh, pnh("~");
  Options o;
  pnh.param("goal", o.goal, o.goal);
  pnh.param("map_file", o.map_file, o.map_file);
  pnh.param("status_file", o.status_file, o.status_file);
  pnh.param("server_timeout", o.server_timeout, o.server_timeout);
  pnh.param("max_position_error", o.max_position_error, o.max_position_error);
  pnh.param("max_yaw_error_deg", o.max_yaw_error_deg, o.max_yaw_error_deg);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  MissionRunner runner(nh, o);
  const int status = runner.run();
  ros::shutdown();
  return status;
}
