#pragma once
//! @file path_follower.h
//! @brief Scripted path for the simulated base (until the navigation stack drives it), ROS-free:
//! waypoints with speeds, turns in place and pauses, followed with a carrot-on-the-line pursuit
//! law on the TRUE pose. Units: m, rad, s.

#include "ceiling_lamp_nav/control/wheel_odometry.h"

#include <cstddef>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief One step of a scripted path.
struct PathSegment
{
  enum class Kind
  {
    Waypoint,  //!< drive to (x, y) at `speed`, along the line from where the segment starts
    Turn,      //!< turn in place to `yaw` (absolute) or by `yaw` (relative) at up to `rate`
    Pause,     //!< stand still for `duration`
  };
  Kind kind = Kind::Waypoint;
  double x = 0.0, y = 0.0;  //!< waypoint (m, world frame)
  double speed = 0.5;       //!< cruise speed toward the waypoint (m/s)
  double yaw = 0.0;         //!< turn target or amount (rad)
  bool relative = false;    //!< turn: `yaw` is an amount added to the heading at the segment's start
  double rate = 0.5;        //!< turn: maximum yaw rate (rad/s)
  double duration = 0.0;    //!< pause (s)
  std::string label;        //!< where it came from (scenario file, for messages)
};

//! @brief Gains and tolerances of the pursuit law.
struct FollowerParams
{
  double lookahead = 0.4;               //!< carrot distance ahead on the segment line (m)
  double heading_gain = 2.5;            //!< yaw rate per rad of heading error (1/s)
  double max_angular_speed = 1.0;       //!< (rad/s) while driving
  double turn_in_place_threshold = 0.6; //!< heading error beyond which the base turns in place first (rad)
  double position_tolerance = 0.02;     //!< waypoint reached (m)
  double yaw_tolerance = 0.005;         //!< turn done (rad)
  double linear_decel = 0.4;            //!< planned deceleration before a stop (m/s^2)
  double angular_decel = 1.0;           //!< planned angular deceleration at the end of a turn (rad/s^2)
  double min_speed = 0.03;              //!< creep speed so that a stop is actually reached (m/s)
  double min_rate = 0.03;               //!< creep yaw rate (rad/s)
  double pass_through_angle = 0.35;     //!< heading change at a waypoint below which the base does not stop (rad)
};

//! @brief (v, w) command (m/s, rad/s).
struct BaseCommand
{
  double v = 0.0, w = 0.0;
};

class PathFollower
{
public:
  PathFollower(std::vector<PathSegment> path, const FollowerParams& params = {});

  //! @brief The command at time `t` (s) for the true pose; advances through the segments.
  BaseCommand update(double t, const Pose2d& pose);
  bool done() const { return index_ >= path_.size(); }
  //! @brief Index of the segment being executed (== size() when done).
  size_t currentSegment() const { return index_; }
  const std::vector<PathSegment>& path() const { return path_; }

private:
  void begin(double t, const Pose2d& pose);
  bool stopsAtEnd(size_t i) const;

  std::vector<PathSegment> path_;
  FollowerParams params_;
  size_t index_ = 0;
  bool started_ = false;
  double start_t_ = 0.0;
  double start_x_ = 0.0, start_y_ = 0.0;  //!< line origin of the current waypoint segment
  double turn_target_ = 0.0;
  bool turning_first_ = false;  //!< waypoint segment: aligning in place before driving
};

}  // namespace ceiling_lamp_nav
