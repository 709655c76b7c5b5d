#pragma once
//! @file base_model.h
//! @brief Differential-drive (unicycle) base of the simulator, ROS-free: commanded (v, w) through a
//! first-order lag and acceleration limits, exact arc integration of the true pose, and wheel
//! encoders that see the TRUE wheel rotation of a robot whose wheels differ from the nominal
//! parameters the odometry uses (radius mismatch), with random slip and tick quantisation.
//! Units: m, rad, s.

#include "ceiling_lamp_nav/control/wheel_odometry.h"
#include "ceiling_lamp_nav/geometry/angles.h"

#include <random>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief Kinematics, dynamics and encoder imperfections of the simulated base.
struct BaseModelParams
{
  double wheel_radius = 0.05;        //!< nominal wheel radius (m): what the odometry is told
  double wheel_base = 0.40;          //!< nominal distance between the wheel contact points (m)
  double radius_error_left = 0.0;    //!< relative: true left radius = wheel_radius * (1 + this)
  double radius_error_right = 0.0;   //!< relative: true right radius = wheel_radius * (1 + this)
  double wheel_base_error = 0.0;     //!< relative: true wheel base = wheel_base * (1 + this)
  double slip_sigma = 0.0;           //!< random wheel slip: std dev accumulated over 1 m of wheel travel (m/sqrt(m))
  int ticks_per_rev = 0;             //!< encoder ticks per wheel revolution (0 = no quantisation)
  double max_linear_speed = 1.5;     //!< (m/s), commands are clamped to it
  double max_angular_speed = 2.0;    //!< (rad/s)
  double max_linear_accel = 1.0;     //!< (m/s^2)
  double max_angular_accel = 3.0;    //!< (rad/s^2)
  double time_constant = 0.1;        //!< first-order lag of the velocity loop (s); 0 = none

  //! @brief Empty when usable; otherwise what is wrong (names the field).
  std::string validate() const;
  //! @brief Adds a differential radius error that makes dead reckoning turn by `rad_per_m`
  //! (positive: counter-clockwise) per metre driven straight (first order in the error).
  void addYawDrift(double rad_per_m);
};

//! @brief The true state of the simulated base and its encoders.
class BaseModel
{
public:
  explicit BaseModel(const BaseModelParams& params = {});

  //! @brief Places the robot at `pose` at rest; wheel angles are kept (encoders do not reset).
  void reset(const Pose2d& pose);
  //! @brief Advances by `dt` (s) under the command (v in m/s, w in rad/s). `rng` draws the slip.
  void step(double dt, double v_cmd, double w_cmd, std::mt19937& rng);

  const Pose2d& pose() const { return pose_; }     //!< true pose of base_link in the world
  double linearVelocity() const { return v_; }     //!< true forward speed (m/s)
  double angularVelocity() const { return w_; }    //!< true yaw rate (rad/s)
  double distance() const { return distance_; }    //!< path length driven (m)
  //! @brief Encoder readings (rad): true rotation plus slip, quantised to whole ticks.
  double encoderLeft() const { return quantise(phi_left_); }
  double encoderRight() const { return quantise(phi_right_); }
  //! @brief Unquantised wheel rotation including slip (rad).
  double wheelAngleLeft() const { return phi_left_; }
  double wheelAngleRight() const { return phi_right_; }
  const BaseModelParams& params() const { return params_; }

private:
  double quantise(double phi) const;
  static double approach(double current, double target, double dt, double tau, double max_rate);

  BaseModelParams params_;
  Pose2d pose_;
  double v_ = 0.0, w_ = 0.0;
  double phi_left_ = 0.0, phi_right_ = 0.0;
  double distance_ = 0.0;
  std::normal_distribution<double> normal_{ 0.0, 1.0 };
};

}  // namespace ceiling_lamp_nav
