#include "ceiling_lamp_nav/vision/lamp_tracker.h"

#include "ceiling_lamp_nav/vision/shape_recovery.h"

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

LampTracker::LampTracker(const LampTrackerParams& params) : params_(params)
{
  reserve(16);
}

void LampTracker::setImageSize(int width, int height)
{
  width_ = std::max(0, width);
  height_ = std::max(0, height);
}

void LampTracker::reserve(size_t max_lamps)
{
  tracks_.reserve(max_lamps);
  pairs_.reserve(max_lamps * max_lamps);
  lamp_track_.reserve(max_lamps);
  track_matched_.reserve(max_lamps);
}

void LampTracker::reset()
{
  tracks_.clear();
  has_prediction_ = false;
}

void LampTracker::setPrediction(const Eigen::Isometry2d& prev_to_current)
{
  prediction_ = prev_to_current;
  has_prediction_ = true;
}

void LampTracker::setPrediction(const Eigen::Matrix<double, 2, 3>& m)
{
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.linear() = m.leftCols<2>();
  t.translation() = m.col(2);
  setPrediction(t);
}

const LampTrack* LampTracker::find(uint32_t id) const
{
  for (const LampTrack& t : tracks_)
    if (t.id == id)
      return &t;
  return nullptr;
}

void LampTracker::update(std::vector<LampDetection>& lamps, double stamp, std::vector<TrackEvent>* events)
{
  if (events)
    events->clear();
  predictTracks();
  associate(lamps);
  updateMatchedTracks(lamps, stamp);
  endLostTracks(stamp, events);
  startNewTracks(lamps, stamp, events);
}

//! Moves every track into this frame: by the given prediction (consumed), else by its own
//! image velocity.
void LampTracker::predictTracks()
{
  const double rot = has_prediction_ ? std::atan2(prediction_.linear()(1, 0), prediction_.linear()(0, 0)) : 0.0;
  for (LampTrack& t : tracks_)
  {
    if (has_prediction_)
    {
      const Eigen::Vector2d p = prediction_ * Eigen::Vector2d(t.u, t.v);
      t.u = p.x();
      t.v = p.y();
      t.theta = wrapAxisAngle(t.theta + rot);
    }
    else
    {
      t.u += t.vel_u;
      t.v += t.vel_v;
    }
  }
  has_prediction_ = false;
}

//! Global greedy nearest neighbour: all gated pairs, shortest first. Fills lamp_track_ (track
//! index per lamp, -1 = none) and track_matched_.
void LampTracker::associate(const std::vector<LampDetection>& lamps)
{
  pairs_.clear();
  if (pairs_.capacity() < tracks_.size() * lamps.size())
    pairs_.reserve(tracks_.size() * lamps.size());  // grows only beyond every earlier frame
  for (size_t ti = 0; ti < tracks_.size(); ++ti)
    for (size_t li = 0; li < lamps.size(); ++li)
    {
      const LampDetection& l = lamps[li];
      const LampTrack& t = tracks_[ti];
      const bool loose = (l.partial && !l.recovered) || t.partial;
      const double gate = loose ? params_.partial_gate_px : params_.gate_px;
      const double du = l.u - t.u, dv = l.v - t.v;
      const double d2 = du * du + dv * dv;
      if (d2 > gate * gate)
        continue;
      if (!loose && std::abs(wrapAxisAngle(l.theta - t.theta)) > params_.max_theta_jump)
        continue;
      pairs_.push_back(Pair{ d2, static_cast<int>(ti), static_cast<int>(li) });
    }
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) { return a.d2 < b.d2; });
  lamp_track_.assign(lamps.size(), -1);
  track_matched_.assign(tracks_.size(), 0);
  for (const Pair& p : pairs_)
  {
    if (track_matched_[p.track] || lamp_track_[p.lamp] >= 0)
      continue;
    track_matched_[p.track] = 1;
    lamp_track_[p.lamp] = p.track;
  }
}

void takeDetection(LampTrack& t, LampDetection& l, double stamp, double velocity_gain)
{
  const double g = std::clamp(velocity_gain, 0.0, 1.0);
  const int frames = std::max(1, t.missed + 1);
  if (t.hits > 0)
  {
    t.vel_u = (1.0 - g) * t.vel_u + g * (l.u - t.seen_u) / frames;
    t.vel_v = (1.0 - g) * t.vel_v + g * (l.v - t.seen_v) / frames;
  }
  t.seen_u = t.u = l.u;
  t.seen_v = t.v = l.v;
  t.theta = l.theta;
  t.partial = l.partial && !l.recovered;
  ++t.hits;
  t.missed = 0;
  t.last_seen = stamp;
  l.track_id = t.id;
}

//! Matched tracks take their detection (and smooth their image velocity); the detections take
//! the track ids.
void LampTracker::updateMatchedTracks(std::vector<LampDetection>& lamps, double stamp)
{
  for (size_t li = 0; li < lamps.size(); ++li)
  {
    const int ti = lamp_track_[li];
    if (ti < 0)
      continue;
    LampTrack& t = tracks_[ti];
    LampDetection& l = lamps[li];
    takeDetection(t, l, stamp, params_.velocity_gain);
  }
}

//! Unmatched tracks coast, or end (missed too often, or predicted out of the image).
void LampTracker::endLostTracks(double stamp, std::vector<TrackEvent>* events)
{
  size_t keep = 0;
  for (size_t ti = 0; ti < tracks_.size(); ++ti)
  {
    LampTrack& t = tracks_[ti];
    bool alive = true;
    if (!track_matched_[ti])
    {
      ++t.missed;
      const double m = params_.exit_margin_px;
      const bool outside = width_ > 0 && height_ > 0 &&
                           (t.u < -m - 0.5 || t.v < -m - 0.5 || t.u > width_ - 0.5 + m || t.v > height_ - 0.5 + m);
      alive = t.missed <= params_.max_coast_frames && !outside;
      if (!alive && events)
        events->push_back(TrackEvent{ TrackEvent::kDisappeared, t.id, t.u, t.v, stamp });
    }
    if (alive)
      tracks_[keep++] = t;
  }
  tracks_.resize(keep);
}

//! New tracks for the unmatched detections.
void LampTracker::startNewTracks(std::vector<LampDetection>& lamps, double stamp, std::vector<TrackEvent>* events)
{
  for (size_t li = 0; li < lamps.size(); ++li)
  {
    if (lamp_track_[li] >= 0)
      continue;
    LampDetection& l = lamps[li];
    LampTrack t;
    t.id = next_id_++;
    t.u = l.u;
    t.v = l.v;
    t.seen_u = l.u;
    t.seen_v = l.v;
    t.theta = l.theta;
    t.partial = l.partial && !l.recovered;
    t.hits = 1;
    t.first_seen = t.last_seen = stamp;
    l.track_id = t.id;
    tracks_.push_back(t);
    if (events)
      events->push_back(TrackEvent{ TrackEvent::kAppeared, t.id, t.u, t.v, stamp });
  }
}

}  // namespace ceiling_lamp_nav
