#pragma once
//! @file odometry_buffer.h
//! @brief A short history of odom-frame poses by stamp, interpolated at any time inside it
//! (ROS-free). Lets each image be paired with the odometry at its own stamp, however late the
//! image arrives. Units: seconds, metres, radians.

#include "ceiling_lamp_nav/geometry/pose2d.h"

#include <deque>
#include <optional>
#include <utility>
#include <vector>

namespace ceiling_lamp_nav
{

struct StampedPose
{
  double t = 0.0;  //!< (s)
  Pose2d pose;
};

class OdometryBuffer
{
public:
  //! @param history (s) poses older than newest - history are dropped.
  explicit OdometryBuffer(double history = 10.0) : history_(history) {}

  //! @brief Appends a pose. A stamp not newer than the newest is refused (returns false), except
  //! an equal stamp, which replaces the newest.
  bool add(double t, const Pose2d& pose);
  void clear() { buf_.clear(); }
  bool empty() const { return buf_.empty(); }
  std::size_t size() const { return buf_.size(); }
  double oldest() const { return buf_.front().t; }
  double newest() const { return buf_.back().t; }
  const StampedPose& back() const { return buf_.back(); }

  //! @brief Pose at `t`: linear interpolation (yaw along the shorter arc) between neighbours.
  //! Up to `max_extrapolation` (s) past the newest pose it extrapolates at the last step's
  //! constant body-frame velocity (before the oldest it holds the oldest pose); farther: nullopt.
  std::optional<Pose2d> at(double t, double max_extrapolation = 0.0) const;

  //! @brief The stored poses strictly inside (t0, t1), then the pose at t1 itself; these are the
  //! steps a prediction from t0 to t1 integrates. Empty when t1 is not covered. `hold`: a t1
  //! beyond the extrapolation limit takes the pose extrapolated to that limit (end of data).
  std::vector<StampedPose> stepsBetween(double t0, double t1, double max_extrapolation = 0.0,
                                        bool hold = false) const;

  void setHistory(double h) { history_ = h; }

private:
  double history_;
  std::deque<StampedPose> buf_;
};

}  // namespace ceiling_lamp_nav
