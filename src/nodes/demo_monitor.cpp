// demo_monitor: watches a running stack (the demo, a replay or the robot) and prints what happens:
// lamps seen, lamps identified (corrections), localization state changes and, when ground truth
// is published, the pose error; at the end one summary line
//   demo: 312 frames, 41 lamps identified, 0 wrong, pose error mean 6 mm max 21 mm
// scored with the same library as score_run and the regression tests.
//
// It ends (and with it demo.launch, where it is the required node) when the run is over: no new
// image output for ~idle_timeout wall seconds, the ground truth standing still for ~stop_after sim
// seconds after having moved, or ~max_duration sim seconds. Exit status 0; 1 when the stack
// clearly failed (no frame, no lamp, no pose while localization runs, or a pose error above
// ~max_pose_error); it is also written to ~status_file when given. Parameters: config/demo.yaml.
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/bag/run_collector.h"

#include <ros/ros.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>

namespace
{
using ceiling_lamp_nav::LampArray;

const char* stateName(uint8_t s)
{
  switch (s)
  {
    case ceiling_lamp_nav::LocalizationStatus::OK:
      return "OK";
    case ceiling_lamp_nav::LocalizationStatus::DEGRADED:
      return "DEGRADED";
    case ceiling_lamp_nav::LocalizationStatus::LOST:
      return "LOST";
    default:
      return "?";
  }
}

std::string fmt(const char* f, double a)
{
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

class DemoMonitor
{
public:
  DemoMonitor(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) : collector_(nh)
  {
    pnh.param("max_duration", max_duration_, 0.0);
    pnh.param("idle_timeout", idle_timeout_, 5.0);
    pnh.param("stop_after", stop_after_, 0.0);
    pnh.param("print_period", print_period_, 2.0);
    pnh.param("max_pose_error", max_pose_error_, 1.0);
    pnh.param<std::string>("status_file", status_file_, "");
    pnh.param("verbose_frames", verbose_frames_, false);
    collector_.setVisionHook([this](const LampArray& m) { visionCb(m); });
    collector_.setLampsHook([this](const LampArray& m) { lampsCb(m); });
    collector_.setStatusHook([this](const ceiling_lamp_nav::LocalizationStatus& s) { statusCb(s); });
  }

  //! Runs until the run is over (see file comment); returns the exit status.
  int run()
  {
    ros::AsyncSpinner spinner(2);
    spinner.start();
    const ros::WallTime started = ros::WallTime::now();
    std::printf("demo_monitor: waiting for vision/lamps ...\n");
    std::fflush(stdout);
    while (ros::ok())
    {
      ros::WallDuration(0.05).sleep();
      const auto c = collector_.counts();
      const ros::WallTime now = ros::WallTime::now();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (c.vision_lamps == 0)
        {
          if ((now - started).toSec() > 120.0)
          {
            std::printf("demo_monitor: no vision/lamps within 120 s: is the stack running?\n");
            break;
          }
          continue;
        }
        if ((now - last_frame_wall_).toSec() > idle_timeout_)
        {
          std::printf("demo_monitor: no new frame for %.1f s: run over\n", idle_timeout_);
          break;
        }
        if (max_duration_ > 0.0 && last_stamp_ - first_stamp_ >= max_duration_)
        {
          std::printf("demo_monitor: %.1f s of sim time: run over\n", max_duration_);
          break;
        }
      }
      if (stop_after_ > 0.0 && truthStoodStill())
      {
        std::printf("demo_monitor: ground truth still for %.1f s: run over\n", stop_after_);
        break;
      }
    }
    spinner.stop();
    return summary();
  }

private:
  bool truthStoodStill()
  {
    const auto data = collector_.runData();
    if (data.truth.size() < 2)
      return false;
    const auto& last = data.truth.back();
    if (!moved_)
    {
      const auto& first = data.truth.front();
      moved_ = std::hypot(last.x - first.x, last.y - first.y) > 0.05;
      return false;
    }
    double still_since = last.t;
    for (auto it = data.truth.rbegin(); it != data.truth.rend(); ++it)
    {
      if (std::hypot(it->x - last.x, it->y - last.y) > 1e-3 ||
          std::fabs(ceiling_lamp_nav::wrapAngle(it->yaw - last.yaw)) > 1e-3)
        break;
      still_since = it->t;
    }
    return last.t - still_since >= stop_after_;
  }

  void visionCb(const LampArray& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double t = m.header.stamp.toSec();
    if (frames_ == 0)
      first_stamp_ = t;
    ++frames_;
    last_stamp_ = t;
    last_frame_wall_ = ros::WallTime::now();
    std::set<uint32_t> tracks;
    for (const auto& l : m.lamps)
    {
      tracks.insert(l.track_id);
      all_tracks_.insert(l.track_id);
    }
    const bool changed = tracks != tracks_in_view_;
    tracks_in_view_ = tracks;
    lamps_in_view_ = m.lamps.size();
    if (verbose_frames_ || (changed && !localization_seen_))
    {
      std::ostringstream line;
      line << "t=" << fmt("%.2f", t) << " s frame " << frames_ << ": " << m.lamps.size() << " lamp(s)";
      for (const auto& l : m.lamps)
        line << " [track " << l.track_id << " (" << fmt("%.1f", l.u) << ", " << fmt("%.1f", l.v) << ") px "
             << fmt("%.1f", l.theta * 180.0 / M_PI) << " deg " << l.area << " px2" << (l.partial ? " partial" : "")
             << (l.recovered ? " recovered" : "") << "]";
      std::printf("%s\n", line.str().c_str());
    }
    if (t - last_print_ >= print_period_)
    {
      last_print_ = t;
      printProgress(t);
    }
    std::fflush(stdout);
  }

  void lampsCb(const LampArray& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    localization_seen_ = true;
    const double t = m.header.stamp.toSec();
    for (const auto& l : m.lamps)
    {
      if (l.id.empty())
        continue;
      auto it = track_label_.find(l.track_id);
      if (it != track_label_.end() && it->second == l.id)
        continue;
      track_label_[l.track_id] = l.id;
      ++identifications_;
      std::printf("t=%.2f s lamp %s identified (track %u at %.1f, %.1f px)%s\n", t, l.id.c_str(), l.track_id, l.u,
                  l.v, poseErrorText(t).c_str());
    }
    std::fflush(stdout);
  }

  void statusCb(const ceiling_lamp_nav::LocalizationStatus& s)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (s.state == last_state_)
      return;
    std::printf("t=%.2f s localization %s -> %s%s%s\n", s.header.stamp.toSec(),
                last_state_ == 255 ? "(start)" : stateName(last_state_), stateName(s.state),
                s.reason.empty() ? "" : ": ", s.reason.c_str());
    last_state_ = s.state;
    std::fflush(stdout);
  }

  // The latest pose's error against the truth at its stamp, as text ("" when unknown).
  std::string poseErrorText(double t) const
  {
    const auto data = collector_.runData();
    if (data.estimate.empty())
      return "";
    const auto& e = data.estimate.back();
    ceiling_lamp_nav::StampedPose2d truth;
    if (!collector_.truthAt(e.t, truth))
      return "";
    (void)t;
    return ", pose error " + fmt("%.0f", std::hypot(e.x - truth.x, e.y - truth.y) * 1000.0) + " mm " +
           fmt("%.2f", std::fabs(ceiling_lamp_nav::wrapAngle(e.yaw - truth.yaw)) * 180.0 / M_PI) + " deg";
  }

  void printProgress(double t) const
  {
    const auto c = collector_.counts();
    std::ostringstream line;
    line << "t=" << fmt("%.2f", t) << " s: " << frames_ << " frames, " << lamps_in_view_ << " lamp(s) in view, "
         << c.detections << " detections";
    if (localization_seen_ || c.poses > 0)
    {
      line << ", " << identifications_ << " identified";
      const auto data = collector_.runData();
      if (!data.estimate.empty())
      {
        const auto& e = data.estimate.back();
        line << ", pose (" << fmt("%.3f", e.x) << ", " << fmt("%.3f", e.y) << ") m "
             << fmt("%.1f", e.yaw * 180.0 / M_PI) << " deg";
      }
      line << poseErrorText(t);
      if (last_state_ != 255)
        line << ", " << stateName(last_state_);
    }
    std::printf("%s\n", line.str().c_str());
  }

  int summary()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto c = collector_.counts();
    const auto data = collector_.runData();
    std::ostringstream line;
    std::string failure;
    line << "demo: " << frames_ << " frames";
    if (c.poses > 0 || c.lamps_msgs > 0)
    {
      const auto score = ceiling_lamp_nav::scoreRun(data);
      std::printf("%s", ceiling_lamp_nav::formatReport(score).c_str());
      line << ", " << identifications_ << " lamps identified";
      if (score.lamps.has_truth)
        line << ", " << score.lamps.wrong << " wrong";
      else
        line << " (no lamp truth to check labels)";
      const auto& pos = score.trajectory.position;
      if (score.trajectory.n_matched > 0)
      {
        line << ", pose error mean " << fmt("%.0f", pos.mean * 1000.0) << " mm max " << fmt("%.0f", pos.max_abs * 1000.0)
             << " mm, yaw max " << fmt("%.2f", score.trajectory.yaw.max_abs * 180.0 / M_PI) << " deg";
        if (pos.max_abs > max_pose_error_)
          failure = "pose error " + fmt("%.3f", pos.max_abs) + " m > ~max_pose_error " + fmt("%.3f", max_pose_error_) + " m";
      }
      else
        line << ", " << c.poses << " poses (no ground truth to score them)";
      if (c.poses == 0)
        failure = "localization published no pose";
    }
    else
      line << ", " << c.detections << " lamp detections (" << all_tracks_.size()
           << " tracks), localization not running";
    if (frames_ == 0)
      failure = "no image was processed (vision/lamps never came)";
    else if (c.detections == 0)
      failure = "no lamp was seen in " + std::to_string(frames_) + " frames";
    std::printf("%s\n", line.str().c_str());
    if (!failure.empty())
      std::printf("demo: FAILED: %s\n", failure.c_str());
    std::fflush(stdout);
    const int status = failure.empty() ? 0 : 1;
    if (!status_file_.empty())
    {
      std::ofstream f(status_file_);
      f << status << "\n" << line.str() << "\n";
    }
    return status;
  }

  ceiling_lamp_nav::RunCollector collector_;
  double max_duration_ = 0.0, idle_timeout_ = 5.0, stop_after_ = 0.0, print_period_ = 2.0, max_pose_error_ = 1.0;
  std::string status_file_;
  bool verbose_frames_ = false;

  mutable std::mutex mutex_;
  std::size_t frames_ = 0, lamps_in_view_ = 0, identifications_ = 0;
  double first_stamp_ = 0.0, last_stamp_ = 0.0, last_print_ = -1e9;
  ros::WallTime last_frame_wall_;
  std::set<uint32_t> tracks_in_view_, all_tracks_;
  std::map<uint32_t, std::string> track_label_;
  bool localization_seen_ = false, moved_ = false;
  uint8_t last_state_ = 255;
};
}  // namespace

int main(int argc, char** argv)
{
  ros::init(argc, argv, "demo_monitor");
  ros::NodeHandle nh, pnh("~");
  DemoMonitor monitor(nh, pnh);
  return monitor.run();
}
