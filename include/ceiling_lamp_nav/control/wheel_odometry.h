#pragma once
//! @file wheel_odometry.h
//! @brief Differential-drive (unicycle) odometry from wheel encoder angles, ROS-free.
//! Owner: odometry. The simulator's scenario recorder and the OdometryNodelet both use it.
//!
//! Kinematics: left/right wheel arc lengths s_l = r_l * dphi_l, s_r = r_r * dphi_r give the
//! travelled distance ds = (s_l + s_r) / 2 and the heading change dyaw = (s_r - s_l) / wheel_base.
//! The pose is integrated along the exact circular arc (constant wheel speeds between two
//! readings), which reduces to the midpoint rule for small dyaw.
//!
//! Covariance of (x, y, yaw): P <- F P F^T + Q with F the Jacobian of the motion with respect to
//! the previous pose and Q the process noise of the step (a random walk, so the result does not
//! depend on the encoder rate): isotropic x,y variance k_distance^2 * |ds| (wheel slip along and
//! across the track), yaw variance k_rotation^2 * |dyaw| + k_rot_per_m^2 * |ds|.

#include "ceiling_lamp_nav/geometry/pose2d.h"

#include <Eigen/Core>

#include <string>

namespace ceiling_lamp_nav
{

struct WheelOdometryParams
{
  double wheel_radius_left = 0.05;   //!< (m)
  double wheel_radius_right = 0.05;  //!< (m)
  double wheel_base = 0.40;          //!< distance between the wheel contact points (m)
  double encoder_wrap = 0.0;         //!< (rad) angle at which the encoder reading wraps (0 = never)
  double max_wheel_speed = 60.0;     //!< (rad/s) a larger step between readings is a jump, rejected (3 m/s on 5 cm wheels)
  double stale_timeout = 0.5;        //!< (s) no reading for longer than this: odometry is stale
  double k_distance = 0.01;          //!< x,y variance growth k_distance^2 * |ds| (m^2 per m travelled)
  double k_rotation = 0.02;          //!< yaw variance growth k_rotation^2 * |dyaw| (rad^2 per rad turned)
  double k_rot_per_m = 0.02;         //!< yaw variance growth k_rot_per_m^2 * |ds| (rad^2 per m travelled)
};

//! @brief Checks the parameters; returns an empty string when valid, otherwise every problem
//! found ("wheel_base: must be > 0, got -1; ..."), naming the parameter and the offending value.
std::string validateWheelOdometryParams(const WheelOdometryParams& params);

//! @brief Result of one encoder reading.
enum class OdometryUpdate
{
  Initialized,  //!< first reading: sets the reference, no motion
  Integrated,   //!< motion integrated
  Jump,         //!< implausible step: reading taken as the new reference, motion not integrated
  OutOfOrder,   //!< stamp not newer than the previous reading (or a duplicate): ignored
  Invalid,      //!< non-finite stamp or angle: ignored, the reference is kept
};

//! @brief Human-readable name of an update result ("Integrated", "Jump", ...).
const char* toString(OdometryUpdate update);

class WheelOdometry
{
public:
  //! @throws std::invalid_argument naming the bad parameter(s) (see validateWheelOdometryParams).
  explicit WheelOdometry(const WheelOdometryParams& params = {});
  //! @brief Integrates wheel angles (rad) read at time `t` (s).
  OdometryUpdate update(double t, double left_angle, double right_angle);
  //! @brief Sets the pose, zeroes the covariance and velocities; the encoder reference is kept
  //! (the next reading integrates from the last one).
  void reset(const Pose2d& pose = {});
  //! @brief Forgets the encoder reference and the last stamp (pose, covariance and counters are
  //! kept): the next reading initializes again. For time that went backwards (a bag restarted).
  void clearReference() { initialized_ = false; v_ = w_ = 0.0; vel_cov_.setZero(); }

  const Pose2d& pose() const { return pose_; }
  //! @brief Covariance of (x, y, yaw) in the odom frame (m^2, m*rad, rad^2).
  const Eigen::Matrix3d& covariance() const { return cov_; }
  //! @brief Body-frame velocity estimate from the last step: forward (m/s), yaw rate (rad/s).
  double linearVelocity() const { return v_; }
  double angularVelocity() const { return w_; }
  //! @brief Covariance of (forward speed, yaw rate) of the last step ((m/s)^2, (rad/s)^2), from
  //! the process noise of that step divided by dt^2.
  const Eigen::Matrix2d& velocityCovariance() const { return vel_cov_; }
  //! @brief Stamp (s) of the last accepted reading (Initialized, Integrated or Jump).
  double lastStamp() const { return last_t_; }
  bool initialized() const { return initialized_; }
  //! @brief True when no reading came for longer than stale_timeout before time `now` (s), or
  //! when no reading came at all.
  bool isStale(double now) const;
  int jumps() const { return jumps_; }
  //! @brief Readings ignored because their stamp was not newer than the last one.
  int outOfOrder() const { return out_of_order_; }
  //! @brief Readings ignored because a value was not finite.
  int invalid() const { return invalid_; }
  //! @brief Description of the last jump (stamp, wheel steps and the allowed step), empty if none.
  const std::string& lastJump() const { return last_jump_; }
  //! @brief Total path length integrated (m) and total absolute heading change (rad).
  double distance() const { return distance_; }
  double rotation() const { return rotation_; }
  const WheelOdometryParams& params() const { return params_; }

private:
  double unwrap(double delta) const;

  WheelOdometryParams params_;
  Pose2d pose_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix2d vel_cov_ = Eigen::Matrix2d::Zero();
  bool initialized_ = false;
  double last_t_ = 0.0, last_left_ = 0.0, last_right_ = 0.0;
  double v_ = 0.0, w_ = 0.0;
  double distance_ = 0.0, rotation_ = 0.0;
  int jumps_ = 0, out_of_order_ = 0, invalid_ = 0;
  std::string last_jump_;
};

}  // namespace ceiling_lamp_nav
