// LampTracker on synthetic detection sequences: stable ids, appear/disappear events, odometric
// prediction (rigid motion of the rectified image), coasting over missed frames, exits.

#include "ceiling_lamp_nav/vision/lamp_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
LampDetection lamp(double u, double v, double theta = 0.3)
{
  LampDetection d;
  d.u = u;
  d.v = v;
  d.theta = theta;
  return d;
}

int count(const std::vector<TrackEvent>& ev, TrackEvent::Type t)
{
  int n = 0;
  for (const TrackEvent& e : ev)
    n += e.type == t ? 1 : 0;
  return n;
}

Eigen::Isometry2d rotationAbout(double cu, double cv, double angle)
{
  Eigen::Isometry2d t = Eigen::Isometry2d::Identity();
  t.translate(Eigen::Vector2d(cu, cv));
  t.rotate(angle);
  t.translate(Eigen::Vector2d(-cu, -cv));
  return t;
}
}  // namespace

TEST(LampTracker, StableIdsWhileLampsMoveWithPrediction)
{
  LampTracker tr;
  tr.setImageSize(352, 288);
  std::vector<TrackEvent> ev;
  std::vector<LampDetection> lamps = { lamp(100, 50), lamp(250, 60) };
  tr.update(lamps, 0.0, &ev);
  EXPECT_EQ(count(ev, TrackEvent::kAppeared), 2);
  const uint32_t id0 = lamps[0].track_id, id1 = lamps[1].track_id;
  EXPECT_NE(id0, 0u);
  EXPECT_NE(id0, id1);
  // robot drives: lamps move 40 px down per frame (beyond the gate without prediction)
  for (int k = 1; k <= 4; ++k)
  {
    Eigen::Isometry2d m = Eigen::Isometry2d::Identity();
    m.translation() = Eigen::Vector2d(0, 40);
    tr.setPrediction(m);
    // detections listed in the other order: association must not depend on it
    lamps = { lamp(250.3, 60 + 40 * k), lamp(99.8, 50 + 40 * k) };
    tr.update(lamps, 0.1 * k, &ev);
    EXPECT_TRUE(ev.empty());
    EXPECT_EQ(lamps[0].track_id, id1);
    EXPECT_EQ(lamps[1].track_id, id0);
  }
}

TEST(LampTracker, WithoutPredictionFastMotionBreaksTracksButVelocityKeepsSteadyOnes)
{
  LampTrackerParams p;
  p.gate_px = 15.0;
  LampTracker tr(p);
  std::vector<TrackEvent> ev;
  std::vector<LampDetection> lamps = { lamp(100, 20) };
  tr.update(lamps, 0, &ev);
  const uint32_t id = lamps[0].track_id;
  lamps = { lamp(100, 32) };  // 12 px: inside the gate
  tr.update(lamps, 1, &ev);
  EXPECT_EQ(lamps[0].track_id, id);
  // the velocity estimate keeps the track when it speeds up to 20 px/frame (beyond the gate)
  for (int k = 2; k < 8; ++k)
  {
    lamps = { lamp(100, 32 + 20 * (k - 1)) };
    tr.update(lamps, k, &ev);
    EXPECT_EQ(lamps[0].track_id, id) << "frame " << k;
  }
  // a jump far outside the gate is a new lamp
  lamps = { lamp(300, 250) };
  tr.update(lamps, 9, &ev);
  EXPECT_NE(lamps[0].track_id, id);
  EXPECT_EQ(count(ev, TrackEvent::kAppeared), 1);
}

TEST(LampTracker, RotationPredictionKeepsIdsOfFarLamps)
{
  LampTracker tr;
  tr.setImageSize(352, 288);
  std::vector<LampDetection> lamps = { lamp(300, 144, 0.0), lamp(60, 144, 0.0) };
  tr.update(lamps, 0, nullptr);
  const uint32_t a = lamps[0].track_id, b = lamps[1].track_id;
  double ang = 0.0;
  for (int k = 1; k <= 6; ++k)
  {
    const double step = 0.15;  // rad per frame: far lamps move ~19 px, and they rotate
    ang += step;
    tr.setPrediction(rotationAbout(176, 144, step));
    const Eigen::Vector2d pa = rotationAbout(176, 144, ang) * Eigen::Vector2d(300, 144);
    const Eigen::Vector2d pb = rotationAbout(176, 144, ang) * Eigen::Vector2d(60, 144);
    lamps = { lamp(pb.x(), pb.y(), ang), lamp(pa.x(), pa.y(), ang) };
    tr.update(lamps, k, nullptr);
    EXPECT_EQ(lamps[0].track_id, b);
    EXPECT_EQ(lamps[1].track_id, a);
    const LampTrack* t = tr.find(a);
    ASSERT_NE(t, nullptr);
    EXPECT_NEAR(t->theta, ang, 1e-9);
  }
  // the 2x3 matrix form gives the same association
  Eigen::Matrix<double, 2, 3> m;
  const Eigen::Isometry2d r = rotationAbout(176, 144, 0.15);
  m.leftCols<2>() = r.linear();
  m.col(2) = r.translation();
  tr.setPrediction(m);
  ang += 0.15;
  const Eigen::Vector2d pa = rotationAbout(176, 144, ang) * Eigen::Vector2d(300, 144);
  lamps = { lamp(pa.x(), pa.y(), ang) };
  tr.update(lamps, 7, nullptr);
  EXPECT_EQ(lamps[0].track_id, a);
}

TEST(LampTracker, CoastsOverShortGapsAndEndsAfterLongOnes)
{
  LampTrackerParams p;
  p.max_coast_frames = 2;
  LampTracker tr(p);
  tr.setImageSize(352, 288);
  std::vector<TrackEvent> ev;
  std::vector<LampDetection> lamps = { lamp(170, 140) };
  tr.update(lamps, 0, &ev);
  const uint32_t id = lamps[0].track_id;
  std::vector<LampDetection> none;
  tr.update(none, 1, &ev);  // missed once
  tr.update(none, 2, &ev);  // twice
  EXPECT_EQ(count(ev, TrackEvent::kDisappeared), 0);
  lamps = { lamp(171, 141) };
  tr.update(lamps, 3, &ev);
  EXPECT_EQ(lamps[0].track_id, id);
  EXPECT_TRUE(ev.empty());
  for (int k = 4; k <= 6; ++k)
    tr.update(none, k, &ev);
  EXPECT_EQ(tr.tracks().size(), 0u);
  lamps = { lamp(171, 141) };
  tr.update(lamps, 7, &ev);
  EXPECT_NE(lamps[0].track_id, id);
}

TEST(LampTracker, LampLeavingTheImageEndsAtOnceAndEnteringOneAppears)
{
  LampTracker tr;
  tr.setImageSize(352, 288);
  std::vector<TrackEvent> ev;
  Eigen::Isometry2d down = Eigen::Isometry2d::Identity();
  down.translation() = Eigen::Vector2d(0, 30);
  std::vector<LampDetection> lamps = { lamp(176, 260) };
  lamps[0].partial = true;
  tr.update(lamps, 0, &ev);
  const uint32_t id = lamps[0].track_id;
  // the lamp leaves at the bottom while a new one enters at the top, cut by the border
  tr.setPrediction(down);
  lamps = { lamp(176, 5) };
  lamps[0].partial = true;
  tr.update(lamps, 1, &ev);
  EXPECT_NE(lamps[0].track_id, id);
  EXPECT_EQ(count(ev, TrackEvent::kAppeared), 1);
  EXPECT_EQ(count(ev, TrackEvent::kDisappeared), 1);  // predicted at v = 290: outside, no coasting
  ASSERT_EQ(ev.size(), 2u);
  for (const TrackEvent& e : ev)
    if (e.type == TrackEvent::kDisappeared)
    {
      EXPECT_EQ(e.track_id, id);
      EXPECT_NEAR(e.v, 290.0, 1e-9);
    }
  EXPECT_EQ(tr.tracks().size(), 1u);
}

TEST(LampTracker, NearbyLampsDoNotSwapIds)
{
  LampTracker tr;
  std::vector<LampDetection> lamps = { lamp(100, 100), lamp(130, 100) };
  tr.update(lamps, 0, nullptr);
  const uint32_t a = lamps[0].track_id, b = lamps[1].track_id;
  for (int k = 1; k < 5; ++k)
  {
    lamps = { lamp(130 + k, 100), lamp(100 + k, 100) };
    tr.update(lamps, k, nullptr);
    EXPECT_EQ(lamps[0].track_id, b);
    EXPECT_EQ(lamps[1].track_id, a);
  }
}
