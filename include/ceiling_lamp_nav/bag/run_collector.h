#pragma once
//! @file
//! @brief Collects a run's outputs and ground truth live from topics into the scoring library's
//! RunData (eval/run_score.h). Used by the regression tests and by the demo monitor, so that
//! both score exactly like `score_run` does on a recorded bag.
//!
//! Subscribes (relative names): `vision/lamps`, `lamps` (ceiling_lamp_nav/LampArray),
//! `localization/pose` (geometry_msgs/PoseWithCovarianceStamped), `localization/status`,
//! `ground_truth/pose` (geometry_msgs/PoseStamped), `ground_truth/lamps` (LampArray: the true
//! ids and undistorted centres of the lamps in view of each image).

#include "ceiling_lamp_nav/GraphPosition.h"
#include "ceiling_lamp_nav/LampArray.h"
#include "ceiling_lamp_nav/LocalizationStatus.h"
#include "ceiling_lamp_nav/eval/run_score.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/ros.h>

#include <cstddef>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{
// Message conversions: fromPoseStamped, fromPoseWithCovarianceStamped, fromLampArray in
// ros/bag_trajectories.h (shared with score_run).

//! @brief Thread-safe live collector (see file comment).
class RunCollector
{
public:
  //! @brief Counters and last values, for progress reports.
  struct Counts
  {
    std::size_t vision_lamps = 0;      //!< vision/lamps messages (= images processed by vision)
    std::size_t lamps_msgs = 0;        //!< lamps messages (= images processed by localization)
    std::size_t poses = 0;             //!< localization/pose messages
    std::size_t truth_poses = 0;       //!< ground_truth/pose messages
    std::size_t truth_lamps_msgs = 0;  //!< ground_truth/lamps messages
    std::size_t detections = 0;        //!< lamps in vision/lamps, all images
    std::size_t identified = 0;        //!< lamps with an id in `lamps`, all images
    std::size_t status_msgs = 0;
    uint8_t last_state = 255;          //!< last LocalizationStatus state (255: none yet)
    std::string last_reason;
  };

  //! @brief Called (on the subscriber thread) for every message, after it was stored.
  using VisionHook = std::function<void(const LampArray&)>;
  using PoseHook = std::function<void(const geometry_msgs::PoseWithCovarianceStamped&)>;
  using StatusHook = std::function<void(const LocalizationStatus&)>;

  //! @param nh node handle the topics are resolved in; its callback queue is used
  explicit RunCollector(ros::NodeHandle nh);

  void setVisionHook(VisionHook hook);    //!< on every vision/lamps
  void setLampsHook(VisionHook hook);     //!< on every lamps
  void setPoseHook(PoseHook hook);        //!< on every localization/pose
  void setStatusHook(StatusHook hook);    //!< on every localization/status

  //! @brief The run so far: estimate = localization/pose, lamps = `lamps`, truth from ground truth.
  RunData runData() const;
  //! @brief The vision/lamps so far as ImageLamps (no ids), e.g. to score detection error alone.
  std::vector<ImageLamps> visionLamps() const;
  Counts counts() const;
  //! @brief Interpolated ground truth at t (s), false when not covered (see interpolatePose).
  bool truthAt(double t, StampedPose2d& out) const;

private:
  void visionCb(const LampArray::ConstPtr& msg);
  void lampsCb(const LampArray::ConstPtr& msg);
  void poseCb(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& msg);
  void truthPoseCb(const geometry_msgs::PoseStamped::ConstPtr& msg);
  void truthLampsCb(const LampArray::ConstPtr& msg);
  void statusCb(const LocalizationStatus::ConstPtr& msg);

  ros::NodeHandle nh_;
  std::vector<ros::Subscriber> subs_;
  mutable std::mutex mutex_;
  RunData data_;
  std::vector<ImageLamps> vision_;
  Counts counts_;
  VisionHook vision_hook_, lamps_hook_;
  PoseHook pose_hook_;
  StatusHook status_hook_;
};

}  // namespace ceiling_lamp_nav
