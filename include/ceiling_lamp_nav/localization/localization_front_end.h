#pragma once
//! @file localization_front_end.h
//! @brief What stands between the incoming messages and the estimator (ROS-free): the images
//! waiting for the odometry at their stamp, the start pose, initial poses, and one answer per
//! image. The localization nodelet and the offline pipeline (eval/offline_run.h) both feed it, so
//! they process the same images with the same odometry in the same order.
//!
//! Lamps and odometry come on separate connections, so an image can arrive before the odometry
//! sample that covers its stamp. Such an image waits, rather than being processed with
//! extrapolated odometry, so that the result does not depend on which message came first:
//!  - it is processed as soon as the odometry covers its stamp;
//!  - or when a later image is already waiting (the stream moved on);
//!  - or, once it has waited `odom_wait`, with the odometry extrapolated (up to the localizer's
//!    odom_max_extrapolation) when that reaches its stamp, and on poll() with the newest
//!    odometry pose otherwise ("forced": the odometry stopped, e.g. at the end of a bag).
//! Time (`now`) is passed in by the caller, never read from a clock here: the nodelet passes
//! steady wall time (the wait bounds how long a message is in transit, which takes wall time even
//! when a replay's simulated clock runs fast or stands still); the offline pipeline passes the
//! scenario's time of each event, so that its runs are deterministic. Both run the same decisions.
//! Every image added gets exactly one output, in the order the images were added.
//! Units: s, m, rad.

#include "ceiling_lamp_nav/geometry/pose2d.h"
#include "ceiling_lamp_nav/localization/lamp_localizer.h"
#include "ceiling_lamp_nav/map/map_queries.h"

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <functional>

namespace ceiling_lamp_nav
{

struct LocalizationFrontEndParams
{
  //! (s, the caller's clock) an image whose stamp the odometry does not cover yet waits at most
  //! this long for it
  double odom_wait = 0.3;
  double initial_sigma_xy = 0.02;   //!< (m) 1-sigma of the start pose, floor of an initial pose's
  double initial_sigma_yaw = 0.01;  //!< (rad) same for yaw
  //! no start pose: the localizer starts by localizing globally (LampLocalizer::startGlobalLocalization)
  bool start_global = false;
};

//! @brief The answer for one image.
struct FrontEndOutput
{
  uint64_t sequence = 0;  //!< 0, 1, 2, ... in the order the images were added
  LocalizationResult result;
  //! newer than the odometry: processed with the newest odometry pose
  bool forced = false;
  //! false: the localizer could not process it (no odometry yet); `result` is the current
  //! estimate, no lamp identified
  bool processed = true;
};

//! @brief Counters for diagnostics and the offline pipeline's figures.
struct FrontEndStats
{
  uint64_t images = 0;        //!< outputs given
  uint64_t processed = 0;     //!< of which processed by the localizer
  uint64_t forced = 0;        //!< of which newer than the odometry
  uint64_t unprocessed = 0;   //!< answered with the current estimate (no odometry yet)
  uint64_t odom_refused = 0;  //!< odometry samples older than the newest one
};

class LocalizationFrontEnd
{
public:
  using Sink = std::function<void(const LampImage& image, const FrontEndOutput& output)>;

  //! @brief `queries` (the map) must outlive the front end. The robot stands at `start_pose`
  //! (sigma initial_sigma_*) when the first odometry (or image) arrives, unless an initial pose
  //! came before.
  LocalizationFrontEnd(const MapQueries& queries, const LocalizerParams& params,
                       const LocalizationFrontEndParams& front_end, const Pose2d& start_pose);

  //! @brief Where the outputs go (called synchronously from the methods below).
  void setSink(Sink sink) { sink_ = std::move(sink); }
  //! @brief For odometry from tf: called with an image's stamp before each decision about it,
  //! so that the caller can addOdometry() what it has at that stamp.
  void setOdometryLookup(std::function<void(double stamp)> lookup) { lookup_ = std::move(lookup); }

  //! @brief Odometry: base_link in odom at `t`; then the images it unblocks are processed.
  //! False when refused (older than the newest).
  bool addOdometry(double t, const Pose2d& odom_pose, double now);
  //! @brief Adds odometry without processing (tf lookups from within a decision).
  bool addOdometrySample(double t, const Pose2d& odom_pose);
  //! @brief An image; processed now if it can be, else it waits. Returns its sequence number.
  uint64_t addImage(LampImage image, double now);
  //! @brief Periodic: also forces the images that waited odom_wait and that the odometry does not reach.
  void poll(double now);
  //! @brief End of the input: every waiting image is processed now (forced where needed).
  void flush();
  //! @brief Re-initialises at `pose` (rviz "2D Pose Estimate", a known start). The covariance's
  //! diagonal is floored by initial_sigma_*; `t` older than the current estimate is moved up to it.
  void initialPose(double t, const Pose2d& pose, const Eigen::Matrix3d& covariance);
  //! @brief Forgets the pose and localizes globally (the `global_localization` service); `t`
  //! older than the current estimate is moved up to it.
  void globalLocalization(double t);

  const LampLocalizer& localizer() const { return localizer_; }
  LampLocalizer& localizer() { return localizer_; }
  std::size_t pending() const { return pending_.size(); }
  const FrontEndStats& stats() const { return stats_; }
  const LocalizationFrontEndParams& params() const { return params_; }

private:
  struct Pending
  {
    uint64_t sequence;
    double arrival;
    LampImage image;
  };

  void ensureInitialized(double t);
  void processPending(double now, bool force_old);
  void processFront(bool force);

  LocalizationFrontEndParams params_;
  Pose2d start_pose_;
  LampLocalizer localizer_;
  std::deque<Pending> pending_;
  bool started_ = false;
  uint64_t next_sequence_ = 0;
  FrontEndStats stats_;
  Sink sink_;
  std::function<void(double)> lookup_;
};

}  // namespace ceiling_lamp_nav
