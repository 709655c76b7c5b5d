#pragma once
//! @file lamp_tracker.h
//! @brief Stable track ids for lamps across frames (paper III-B: "the system is able to
//! recognize when a new lamp appears in the image and when the lamp disappears from it").
//!
//! Association is nearest neighbour in rectified pixels with a gate, after moving the previous
//! tracks by a prediction. The ceiling is a plane parallel to the image plane, so the robot's
//! motion between two frames moves every lamp by the same rigid transform of the rectified image;
//! localization feeds that transform from odometry through setPrediction(). Without it the
//! tracker extrapolates each track's own image velocity. Unmatched tracks coast for a few frames
//! (a lamp missed once, e.g. during an exposure change) and are dropped at once when their
//! predicted position has left the image. No allocation per update once reserve() was called.

#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace ceiling_lamp_nav
{

struct LampTrackerParams
{
  double gate_px = 30.0;          //!< (px, rectified) max distance between prediction and detection
  double partial_gate_px = 60.0;  //!< (px) gate for partial, unrecovered lamps (their centre jumps)
  double max_theta_jump = 0.35;   //!< (rad) max orientation change between prediction and detection
  int max_coast_frames = 2;       //!< frames a track survives without a detection
  double exit_margin_px = 0.0;    //!< (px) a coasting track whose centre is this far outside the image ends
  double velocity_gain = 0.5;     //!< 0..1 smoothing of the per-track image velocity (no prediction given)
};

//! @brief One lamp followed across frames (rectified px, rad).
struct LampTrack
{
  uint32_t id = 0;
  double u = 0.0, v = 0.0, theta = 0.0;  //!< last estimate (predicted while coasting)
  double vel_u = 0.0, vel_v = 0.0;       //!< (px/frame) used when no prediction is given
  double seen_u = 0.0, seen_v = 0.0;     //!< last detected centre (px)
  int hits = 0;                          //!< frames with a detection
  int missed = 0;                        //!< consecutive frames without one
  double first_seen = 0.0, last_seen = 0.0;  //!< stamps (s)
  bool partial = false;                  //!< last detection was partial
};

//! @brief A track takes its matched detection at `stamp`: the image velocity smoothed with
//! `velocity_gain` (over the frames it coasted), the position, axis and partial flag taken, and
//! the detection takes the track's id. Shared by every tracker back end.
void takeDetection(LampTrack& t, LampDetection& l, double stamp, double velocity_gain);

//! @brief Appear / disappear notification.
struct TrackEvent
{
  enum Type : uint8_t
  {
    kAppeared = 0,
    kDisappeared = 1,
  };
  Type type = kAppeared;
  uint32_t track_id = 0;
  double u = 0.0, v = 0.0;  //!< where (px, rectified)
  double stamp = 0.0;       //!< (s)
};

class LampTracker
{
public:
  explicit LampTracker(const LampTrackerParams& params = LampTrackerParams());

  void setParams(const LampTrackerParams& params) { params_ = params; }
  const LampTrackerParams& params() const { return params_; }
  //! @brief Rectified image size (px); tracks predicted outside it end. 0 x 0 = unknown.
  void setImageSize(int width, int height);
  //! @brief Buffers for up to `max_lamps` detections/tracks per frame (allocates).
  void reserve(size_t max_lamps);
  //! @brief Drops every track (ids keep increasing).
  void reset();

  //! @brief Motion of the rectified image plane from the previous processed frame to the next
  //! one: a lamp at p (px) moves to prev_to_current * p. Consumed by the next update().
  void setPrediction(const Eigen::Isometry2d& prev_to_current);
  //! @brief Same, as a 2x3 matrix [R | t] (px).
  void setPrediction(const Eigen::Matrix<double, 2, 3>& prev_to_current);

  //! @brief Associates `lamps` with the tracks, sets their track_id, updates the tracks and
  //! appends appear/disappear events to `events` (cleared first) when given.
  void update(std::vector<LampDetection>& lamps, double stamp, std::vector<TrackEvent>* events = nullptr);

  const std::vector<LampTrack>& tracks() const { return tracks_; }
  //! @brief The track with this id, or nullptr.
  const LampTrack* find(uint32_t id) const;

private:
  struct Pair
  {
    double d2;
    int track;
    int lamp;
  };
  // The steps of update(), in order.
  void predictTracks();
  void associate(const std::vector<LampDetection>& lamps);
  void updateMatchedTracks(std::vector<LampDetection>& lamps, double stamp);
  void endLostTracks(double stamp, std::vector<TrackEvent>* events);
  void startNewTracks(std::vector<LampDetection>& lamps, double stamp, std::vector<TrackEvent>* events);

  LampTrackerParams params_;
  int width_ = 0, height_ = 0;
  bool has_prediction_ = false;
  Eigen::Isometry2d prediction_ = Eigen::Isometry2d::Identity();
  std::vector<LampTrack> tracks_;
  std::vector<Pair> pairs_;
  std::vector<int> lamp_track_;
  std::vector<uint8_t> track_matched_;
  uint32_t next_id_ = 1;
};

}  // namespace ceiling_lamp_nav
