#pragma once
//! @file unicycle_control.h
//! @brief Control laws for the unicycle (differential-drive) base, ROS-free
//! (doc/control.md gives the laws, their references and why they converge):
//! - trajectory tracking: Kanayama, Kimura, Miyazaki, Noguchi, "A stable tracking control method
//!   for an autonomous mobile robot", ICRA 1990;
//! - posture stabilisation for the final approach: Aicardi, Casalino, Bicchi, Balestrino, "Closed
//!   loop steering of unicycle-like vehicles via Lyapunov techniques", IEEE RAM 1995;
//! - the limits (speed, acceleration, angular), applied last to whatever the laws ask for.
//! Units: m, rad, s, m/s, rad/s.

#include "ceiling_lamp_nav/geometry/pose2d.h"

#include <vector>

namespace ceiling_lamp_nav
{

//! @brief A unicycle command: forward speed and yaw rate.
struct UnicycleCommand
{
  double v = 0.0;  //!< (m/s)
  double w = 0.0;  //!< (rad/s), + counter-clockwise
};

//! @brief Kanayama's gains: v = v_r cos(e_th) + kx e_x, w = w_r + v_r (ky e_y + kth sin(e_th)),
//! with (e_x, e_y, e_th) the reference pose in the robot frame.
struct TrackingGains
{
  double kx = 1.0;   //!< (1/s)
  double ky = 6.0;   //!< (1/m^2)
  double kth = 3.0;  //!< (1/m)
};
UnicycleCommand trackingControl(const Pose2d& robot, const Pose2d& reference, double v_ref, double w_ref,
                                const TrackingGains& gains);

//! @brief Aicardi et al.'s gains in polar coordinates (rho, alpha, theta) of the goal:
//! v = gamma cos(alpha) rho, w = k alpha + gamma cos(alpha) sin(alpha) / alpha (alpha + h theta).
struct PostureGains
{
  double gamma = 0.6;  //!< (1/s)
  double k = 2.0;      //!< (1/s)
  double h = 1.5;      //!< (-)
  //! (m) closer than this the position is reached and only the heading is turned to the goal's
  double rho_done = 0.002;
  double yaw_gain = 2.0;  //!< (1/s) of that last pure rotation
};
//! @brief Drives to `goal` (position and heading), forwards or backwards as the law gives.
UnicycleCommand postureControl(const Pose2d& robot, const Pose2d& goal, const PostureGains& gains);

//! @brief The limits of the base (config/navigation.yaml).
struct VelocityLimits
{
  double max_v = 0.8;          //!< (m/s) forward
  double max_reverse_v = 0.1;  //!< (m/s) backward, >= 0
  double max_w = 1.2;          //!< (rad/s)
  double max_accel = 0.5;      //!< (m/s^2) speeding up
  double max_decel = 0.8;      //!< (m/s^2) slowing down (the smooth stop)
  double max_w_accel = 2.0;    //!< (rad/s^2)
};

//! @brief Rate and acceleration limiting of successive commands: the output never exceeds the
//! limits and changes by at most max_accel * dt (max_decel when slowing down) per call.
//! Reversing first stops at 0 (one call), then speeds up the other way. When the limits are
//! lowered below the last command (DEGRADED), the output comes down to them at max_decel
//! (max_w_accel), not at once. A non-finite request is a request to stop.
class CommandLimiter
{
public:
  explicit CommandLimiter(const VelocityLimits& limits = VelocityLimits()) : limits_(limits) {}
  void setLimits(const VelocityLimits& limits) { limits_ = limits; }
  const VelocityLimits& limits() const { return limits_; }
  //! @brief The command to send now, `dt` s after the previous one (dt <= 0: no change allowed).
  UnicycleCommand apply(const UnicycleCommand& desired, double dt);
  //! @brief Forget the previous command (the base is known to stand still).
  void reset(const UnicycleCommand& current = UnicycleCommand()) { last_ = current; }
  const UnicycleCommand& last() const { return last_; }

private:
  VelocityLimits limits_;
  UnicycleCommand last_;
};

//! @brief A reference point of a path, as the navigator sends it.
struct PathPoint
{
  double x = 0.0, y = 0.0, yaw = 0.0;
  double speed = 0.0;  //!< allowed speed there (m/s), >= 0
};

//! @brief What the path tracker asks for at one instant.
struct PathReference
{
  Pose2d pose;            //!< the reference pose on the path
  double v = 0.0;         //!< reference speed (m/s)
  double w = 0.0;         //!< reference yaw rate (rad/s): v times the path's curvature there
  double remaining = 0.0; //!< path length from the reference to the end (m)
  double cross_track = 0.0; //!< robot's distance from the path (m)
  bool turn_in_place = false; //!< the path turns on the spot here: rotate to pose.yaw first
};

//! @brief Follows a polyline of reference points: projects the robot onto it (never going
//! back along it), looks ahead by `lookahead` (m), and shapes the reference speed by the points'
//! speeds, the curvature (w <= max_w) and the stop at the end (v <= sqrt(2 max_decel remaining)).
//! Points closer than 1 mm with different yaws are a turn on the spot: the reference stops
//! there (like at the end), and once the robot's projection is within the turn's position
//! tolerance of it the reference is `turn_in_place` with pose.yaw the new heading, until the
//! robot's heading is within the turn's yaw tolerance; then the path goes on after the turn.
//! The reference yaw and the curvature come from the points' yaws (curvature = yaw change per
//! metre of a segment); a sharp curve or a slow point ahead is braked for at max_decel.
//! On a straight stretch the tracking law commands v_ref + kx * lookahead (the reference pose
//! stays `lookahead` ahead), so the points' speeds should leave that margin.
class PathTracker
{
public:
  void setPath(const std::vector<PathPoint>& points);
  bool empty() const { return points_.size() < 2; }
  PathReference reference(const Pose2d& robot, const VelocityLimits& limits, double lookahead = 0.05);
  double progress() const { return progress_; }  //!< arc length of the robot's projection (m)
  double length() const;                          //!< total arc length (m)
  //! @brief When a turn on the spot starts (projection within `position` m of it) and ends
  //! (heading within `yaw` rad of the new one). Defaults 0.01 m, 0.01 rad.
  void setTurnTolerances(double position, double yaw)
  {
    turn_position_tolerance_ = position;
    turn_yaw_tolerance_ = yaw;
  }

private:
  void project(const Pose2d& robot, PathReference& ref);
  bool turnPending(const Pose2d& robot, PathReference& ref);
  Pose2d poseAt(double s, std::size_t* segment) const;
  double shapedSpeed(double s, std::size_t segment, const VelocityLimits& limits) const;
  std::size_t findTurn(std::size_t from) const;

  std::vector<PathPoint> points_;
  std::vector<double> arc_;  // cumulative arc length at each point
  double progress_ = 0.0;
  std::size_t leg_begin_ = 0;  // the current leg: segments leg_begin_ .. leg_end_ - 1 ...
  std::size_t leg_end_ = 0;    // ... ending at point leg_end_ (a turn on the spot or the end)
  double turn_position_tolerance_ = 0.01, turn_yaw_tolerance_ = 0.01;
  double search_window_ = 1.0;  // (m) the projection looks this far ahead of the last one
};

}  // namespace ceiling_lamp_nav
