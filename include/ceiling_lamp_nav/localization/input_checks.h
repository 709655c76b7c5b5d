#pragma once
//! @file input_checks.h
//! @brief Checks of what reaches the localization from outside (ROS-free), so that a broken
//! message is refused with a reason naming the field, time going backwards is noticed, and an
//! odometry jump does not reach the filter. The localization nodelet calls these on every
//! `vision/lamps`, `odom` and clock tick; the unit tests drive them directly. Units: s, m, rad.

#include "ceiling_lamp_nav/geometry/pose2d.h"
#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Why a lamps message of `count` entries must be dropped whole (more than `max_lamps`),
//! or empty (checked before the lamps are converted, so a huge message costs nothing).
std::string checkLampCount(std::size_t count, std::size_t max_lamps);

//! @brief Why a lamps message must be dropped whole, or empty when it is usable: more than
//! `max_lamps` entries, or a non-finite field (names the lamp index and the field).
std::string checkLampDetections(const std::vector<LampDetection>& lamps, std::size_t max_lamps);

//! @brief Why an odometry sample is unusable, or empty: a non-finite stamp, position or
//! orientation, or an orientation quaternion of (near) zero norm. (x, y, z, w) is the quaternion.
std::string checkOdometrySample(double t, double x, double y, double qx, double qy, double qz, double qw);

//! @brief Notices time going backwards (a bag played again, `/clock` reset): a time older than
//! the newest seen by more than `threshold` (s). Smaller steps back are reordering, not a jump.
class TimeJumpDetector
{
public:
  explicit TimeJumpDetector(double threshold) : threshold_(threshold) {}
  //! @brief True when `t` jumped back; the newest time is then `t` (the new epoch starts there).
  bool observe(double t);
  //! @brief Forgets every time seen (the next observe() never jumps).
  void reset() { newest_.reset(); }
  std::optional<double> newest() const { return newest_; }
  uint64_t jumps() const { return jumps_; }
  double threshold() const { return threshold_; }

private:
  double threshold_;
  std::optional<double> newest_;
  uint64_t jumps_ = 0;
};

//! @brief Removes odometry jumps before they reach the filter: a step whose speed exceeds
//! `max_speed` (m/s) or `max_turn_rate` (rad/s) over its time step, and that is longer than
//! `min_step` (m) or rad, is not motion (a driver reset, a re-initialised odometry, a teleport in
//! a simulator): the output continues from the last pose and the offset is kept for what follows,
//! as the odometry nodelet does with an encoder jump.
class OdometryJumpFilter
{
public:
  OdometryJumpFilter(double max_speed, double max_turn_rate, double min_step)
    : max_speed_(max_speed), max_turn_rate_(max_turn_rate), min_step_(min_step)
  {
  }
  //! @brief The pose to give the filter for the raw odometry pose `raw` at `t` (s); `jumped` (may
  //! be null) tells whether this sample was a jump. A sample not newer than the last one leaves the
  //! state alone (the caller refuses it).
  Pose2d apply(double t, const Pose2d& raw, bool* jumped);
  //! @brief Forgets the last sample and the offset (time went backwards: a new start).
  void reset();
  uint64_t jumps() const { return jumps_; }
  //! @brief "0.52 m, 0.10 rad in 0.020 s" of the last jump (empty before any).
  const std::string& lastJump() const { return last_jump_; }

private:
  double max_speed_, max_turn_rate_, min_step_;
  std::optional<double> last_t_;
  Pose2d last_raw_, last_out_;
  Pose2d offset_{ 0.0, 0.0, 0.0 };  //!< out = offset_ o raw
  uint64_t jumps_ = 0;
  std::string last_jump_;
};

}  // namespace ceiling_lamp_nav
