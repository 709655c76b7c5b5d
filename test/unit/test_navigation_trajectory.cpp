// The hop-by-hop reference path: pass points at the lateral offset with a camera mount offset,
// the fallback when the lamp would leave the image, speeds never above the limits, the stop at
// the goal, turns on the spot and on arcs, obstacles avoided with the clearance, and
// advanceProgress driving a whole mission hop by hop.

#include "ceiling_lamp_nav/navigation/trajectory.h"

#include "ceiling_lamp_nav/control/unicycle_control.h"
#include "ceiling_lamp_nav/geometry/angles.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

MapQueries loadQueries(const std::string& path)
{
  MapLoadResult r = loadMap(path);
  if (!r.ok())
    throw std::runtime_error(path + " does not load");
  return MapQueries(*r.map);
}

const MapQueries& faculty()
{
  static const MapQueries q = loadQueries(std::string(CLN_SOURCE_DIR) + "/maps/faculty.yaml");
  return q;
}

const MapQueries& boxCorridor()
{
  static const MapQueries q = loadQueries(std::string(CLN_TEST_DATA_DIR) + "/maps/obstacle_corridor.yaml");
  return q;
}

Mission missionTo(const MapQueries& q, const Pose2d& robot, const std::string& goal)
{
  const MissionPlan p = planMission(q, robot, goal);
  if (!p.mission)
    throw std::runtime_error(p.error);
  return *p.mission;
}

bool hasPointNear(const Trajectory& t, double x, double y, double tol = 1e-6)
{
  return std::any_of(t.points.begin(), t.points.end(),
                     [&](const TrajectoryPoint& p) { return std::hypot(p.x - x, p.y - y) < tol; });
}

double segmentDistance(double px, double py, double ax, double ay, double bx, double by)
{
  const double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy;
  const double t = l2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(px - ax - t * dx, py - ay - t * dy);
}

//! Distance between a segment and a polygon's outline (the segments cross: 0).
double distanceToPolygon(const std::vector<std::pair<double, double>>& poly, double ax, double ay, double bx,
                         double by)
{
  double d = 1e9;
  for (std::size_t i = 0; i < poly.size(); ++i)
  {
    const auto& c = poly[i];
    const auto& e = poly[(i + 1) % poly.size()];
    d = std::min({ d, segmentDistance(ax, ay, c.first, c.second, e.first, e.second),
                   segmentDistance(bx, by, c.first, c.second, e.first, e.second),
                   segmentDistance(c.first, c.second, ax, ay, bx, by), segmentDistance(e.first, e.second, ax, ay, bx, by) });
    const double d1 = (bx - ax) * (c.second - ay) - (by - ay) * (c.first - ax);
    const double d2 = (bx - ax) * (e.second - ay) - (by - ay) * (e.first - ax);
    const double d3 = (e.first - c.first) * (ay - c.second) - (e.second - c.second) * (ax - c.first);
    const double d4 = (e.first - c.first) * (by - c.second) - (e.second - c.second) * (bx - c.first);
    if (d1 * d2 < 0 && d3 * d4 < 0)
      return 0.0;
  }
  return d;
}

double spacingMax(const Trajectory& t)
{
  double m = 0.0;
  for (std::size_t i = 1; i < t.points.size(); ++i)
    m = std::max(m, std::hypot(t.points[i].x - t.points[i - 1].x, t.points[i].y - t.points[i - 1].y));
  return m;
}

//! Drives a mission hop by hop: plans, moves the robot `advance` points along the reference (or to
//! its end), updates the progress; returns every hop planned.
std::vector<Trajectory> driveMission(const MapQueries& q, const Mission& m, const CameraView& cam,
                                     const ProcessingRate& rate, const HopParams& hp, int advance = 40)
{
  std::vector<Trajectory> hops;
  MissionProgress progress;
  Pose2d robot = m.start;
  for (int hop = 0; hop < 400; ++hop)
  {
    hops.push_back(planHop(q, m, progress, robot, cam, rate, hp));
    const Trajectory& t = hops.back();
    if (t.points.size() < 2 || !t.warning.empty())
      break;
    const std::size_t i = std::min<std::size_t>(advance, t.points.size() - 1);
    robot = Pose2d{ t.points[i].x, t.points[i].y, t.points[i].yaw };
    advanceProgress(q, m, robot, progress);
    if (t.ends_at_goal && i == t.points.size() - 1)
      break;
  }
  return hops;
}

}  // namespace

// Camera 0.15 m ahead and 0.05 m left of the robot origin, lamps to be passed with the camera
// 0.2 m left of their centres: the robot path runs 0.15 m left of the edge line and the pass
// point is 0.15 m before each lamp.
TEST(Trajectory, PassPointsAtTheLateralOffsetWithTheCameraMount)
{
  const MapQueries& q = faculty();
  const Mission m = missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "robotics_lab");
  CameraView cam;
  cam.cam_fwd = 0.15;
  cam.cam_left = 0.05;
  HopParams hp;
  hp.lamp_lateral_offset = 0.2;
  const Trajectory t = planHop(q, m, MissionProgress{}, m.start, cam, ProcessingRate{}, hp);
  ASSERT_GE(t.points.size(), 2u);
  EXPECT_EQ(t.next_lamp, q.map().lampIndex("L01"));
  EXPECT_FALSE(t.ends_at_goal);
  EXPECT_TRUE(t.warning.empty()) << t.warning;
  EXPECT_DOUBLE_EQ(t.points.front().x, 0.0);
  EXPECT_DOUBLE_EQ(t.points.front().y, 0.0);
  EXPECT_TRUE(hasPointNear(t, 1.2 - 0.15, 0.15)) << "pass point of L01";
  // The hop ends at the pass point of the lamp after (L02), standing still there.
  EXPECT_NEAR(t.points.back().x, 3.6 - 0.15, 1e-9);
  EXPECT_NEAR(t.points.back().y, 0.15, 1e-9);
  EXPECT_DOUBLE_EQ(t.points.back().speed, 0.0);
  EXPECT_LE(spacingMax(t), hp.point_spacing + 1e-9);
  // At the pass point the lamp is fully in view, near the principal point.
  LampPass pass;
  pass.relative_yaw = M_PI / 2;
  pass.lateral = -0.15;
  EXPECT_TRUE(lampVisibilityWindow(cam, pass).visible);
  for (const TrajectoryPoint& p : t.points)
  {
    EXPECT_EQ(p.step, 0);
    EXPECT_GE(p.speed, 0.0);
    EXPECT_LE(p.speed, hp.cruise_speed);
  }
}

TEST(Trajectory, ShiftClampedAndInfeasibleOffsetFallsBackTowardsTheEdgeLine)
{
  const MapQueries& q = faculty();
  const Mission m = missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "lab_door");
  CameraView cam;
  HopParams hp;
  hp.lamp_lateral_offset = 0.5;
  hp.max_lateral_shift = 0.3;
  const Trajectory clamped = planHop(q, m, MissionProgress{}, m.start, cam, ProcessingRate{}, hp);
  EXPECT_TRUE(hasPointNear(clamped, 1.2, 0.3));
  // 0.95 m off the centre the 1.2 m lamp sticks out of the 2.9 m wide image: the nearest
  // feasible offset to the edge line is the edge line itself.
  hp.lamp_lateral_offset = 0.95;
  hp.max_lateral_shift = 1.0;
  LampPass pass;
  pass.relative_yaw = M_PI / 2;
  pass.lateral = -0.95;
  ASSERT_FALSE(lampVisibilityWindow(cam, pass).visible);
  const Trajectory fallback = planHop(q, m, MissionProgress{}, m.start, cam, ProcessingRate{}, hp);
  EXPECT_TRUE(hasPointNear(fallback, 1.2, 0.0));
  EXPECT_FALSE(hasPointNear(fallback, 1.2, 0.95, 1e-3));
}

// Low frame rate and many frames per lamp so the lamp limit binds; every point of every hop
// of the paper's mission obeys the behaviour's speed, the lamp windows and the stop.
TEST(Trajectory, SpeedsNeverAboveTheLimitsAndZeroAtTheGoal)
{
  const MapQueries& q = faculty();
  const Mission m = missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "robotics_lab");
  CameraView cam;
  cam.cam_fwd = 0.1;
  ProcessingRate rate;
  rate.frame_rate = 1.0;
  rate.processing_delay = 0.3;
  HopParams hp;
  hp.frames_per_lamp = 5;
  const std::vector<Trajectory> hops = driveMission(q, m, cam, rate, hp);
  ASSERT_GT(hops.size(), 5u);
  const Trajectory& last = hops.back();
  ASSERT_TRUE(last.ends_at_goal);
  EXPECT_TRUE(last.warning.empty()) << last.warning;
  EXPECT_NEAR(last.points.back().x, 12.0, 1e-9);
  EXPECT_NEAR(last.points.back().y, -6.0, 1e-9);
  EXPECT_NEAR(last.points.back().yaw, -M_PI / 2, 1e-6);
  EXPECT_DOUBLE_EQ(last.points.back().speed, 0.0);
  EXPECT_EQ(last.next_lamp, q.map().lampIndex("L22"));  // hangs over the goal: still ahead
  bool lamp_binding = false;
  for (const Trajectory& t : hops)
  {
    EXPECT_DOUBLE_EQ(t.points.back().speed, 0.0);
    for (const TrajectoryPoint& p : t.points)
    {
      ASSERT_GE(p.step, 0);
      ASSERT_LT(p.step, static_cast<int>(m.steps.size()));
      EXPECT_LE(p.speed, hp.cruise_speed + 1e-12);
      if (m.steps[p.step].behaviour == Behaviour::EnterDoor)
      {
        EXPECT_LE(p.speed, hp.cruise_speed * hp.door_speed_factor + 1e-12);
      }
      if (std::hypot(p.x - 12.0, p.y) < 0.45)  // lab_junction, where the path turns right
      {
        EXPECT_LE(p.speed, hp.cruise_speed * hp.turn_speed_factor + 1e-12);
      }
      if (std::hypot(p.x - m.goal.x, p.y - m.goal.y) < hp.approach_distance)
      {
        EXPECT_LE(p.speed, hp.approach_speed + 1e-12);
      }
      // Under a corridor lamp's window (robot on the edge line, lamp across it).
      for (const char* id : { "L01", "L02", "L03", "L04", "L05" })
      {
        const MapLamp& l = *q.map().lamp(id);
        LampPass pass;
        pass.length = l.length;
        pass.width = l.width;
        pass.relative_yaw = wrapAngle(l.yaw - 0.0);
        pass.lateral = l.y - p.y;
        const VisibilityWindow w = lampVisibilityWindow(cam, pass);
        const double s = p.x - l.x;
        if (p.step == 0 && w.visible && s > w.s_begin + 1e-6 && s < w.s_end - 1e-6)
        {
          const double limit = lampSpeedLimit(cam, pass, rate, hp.frames_per_lamp);
          EXPECT_LE(p.speed, limit + 1e-9) << id << " at x " << p.x;
          lamp_binding = lamp_binding || std::abs(p.speed - limit) < 1e-9;
        }
      }
    }
  }
  EXPECT_TRUE(lamp_binding) << "the lamp limit never applied";
}

TEST(Trajectory, TurnsOnTheSpotOrOnAnArc)
{
  const MapQueries& q = faculty();
  // On the step into the junction, after L05: the hop turns at lab_junction towards lab_door.
  const Mission m = missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "robotics_lab");
  MissionProgress progress;
  progress.lamps_passed = 5;
  const Pose2d robot{ 11.0, 0.0, 0.0 };
  HopParams hp;
  const Trajectory spot = planHop(q, m, progress, robot, CameraView{}, ProcessingRate{}, hp);
  bool turned = false;
  for (std::size_t i = 1; i < spot.points.size(); ++i)
  {
    const TrajectoryPoint& a = spot.points[i - 1];
    const TrajectoryPoint& b = spot.points[i];
    if (std::hypot(a.x - 12.0, a.y) < 1e-9 && std::hypot(b.x - 12.0, b.y) < 1e-9 &&
        std::abs(a.yaw) < 1e-9 && std::abs(b.yaw + M_PI / 2) < 1e-9)
    {
      turned = true;
      EXPECT_EQ(m.steps[b.step].behaviour, Behaviour::TurnRight);
    }
  }
  EXPECT_TRUE(turned) << "no turn on the spot at lab_junction";
  EXPECT_EQ(spot.next_lamp, q.map().lampIndex("L21"));
  hp.corner_radius = 0.5;
  const Trajectory arc = planHop(q, m, progress, robot, CameraView{}, ProcessingRate{}, hp);
  EXPECT_FALSE(hasPointNear(arc, 12.0, 0.0, 0.1)) << "the arc cuts the corner";
  EXPECT_TRUE(hasPointNear(arc, 11.5, 0.0, 1e-6));   // tangent points 0.5 m before ...
  EXPECT_TRUE(hasPointNear(arc, 12.0, -0.5, 1e-6));  // ... and after the node
  for (std::size_t i = 1; i < arc.points.size(); ++i)
  {
    EXPECT_LT(std::abs(wrapAngle(arc.points[i].yaw - arc.points[i - 1].yaw)), 0.3) << i;
    EXPECT_LE(std::hypot(arc.points[i].x - arc.points[i - 1].x, arc.points[i].y - arc.points[i - 1].y),
              hp.point_spacing + 1e-9);
  }
}

// On an edge facing the wrong way: the hop turns on the spot first, then passes L02 and L01
// going backwards along the edge (travel heading pi: the camera 0.2 m ahead is at smaller x, the
// camera 0.1 m to the left is at smaller y).
TEST(Trajectory, StartOnAnEdgeFacingAwayTurnsFirst)
{
  const MapQueries& q = faculty();
  const Mission m = missionTo(q, Pose2d{ 5.0, 0.0, 0.0 }, "home");
  CameraView cam;
  cam.cam_fwd = 0.2;
  cam.cam_left = 0.1;
  const Trajectory t = planHop(q, m, MissionProgress{}, m.start, cam, ProcessingRate{}, HopParams{});
  ASSERT_GE(t.points.size(), 3u);
  EXPECT_DOUBLE_EQ(t.points[0].yaw, 0.0);
  EXPECT_DOUBLE_EQ(t.points[1].x, 5.0);
  EXPECT_GT(std::abs(t.points[1].yaw), 2.5);
  EXPECT_EQ(t.next_lamp, q.map().lampIndex("L02"));
  EXPECT_TRUE(hasPointNear(t, 3.6 + 0.2, 0.1));  // robot 0.1 m right of travel: camera over the lamp
  EXPECT_TRUE(hasPointNear(t, 1.2 + 0.2, 0.1));
  EXPECT_TRUE(t.ends_at_goal);  // the last stretch: on to the goal
}

// The camera turned by 90 degrees on the robot: the image's long side along the travel. The
// corridor lamps (1.2 m across the corridor) then lie along the short side; still passed under
// the camera, and in view over a longer stretch of the travel.
TEST(Trajectory, RotatedCameraMountStillPassesUnderTheCamera)
{
  const MapQueries& q = faculty();
  const Mission m = missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "lab_door");
  CameraView rotated;
  rotated.ux_fwd = 1.0;
  rotated.ux_left = 0.0;
  rotated.vy_fwd = 0.0;
  rotated.vy_left = 1.0;
  rotated.cam_fwd = -0.1;
  const Trajectory t = planHop(q, m, MissionProgress{}, m.start, rotated, ProcessingRate{}, HopParams{});
  EXPECT_TRUE(hasPointNear(t, 1.3, 0.0));
  LampPass pass;
  pass.relative_yaw = M_PI / 2;
  const VisibilityWindow along = lampVisibilityWindow(rotated, pass);
  const VisibilityWindow straight = lampVisibilityWindow(CameraView{}, pass);
  ASSERT_TRUE(along.visible);
  ASSERT_TRUE(straight.visible);
  EXPECT_GT(along.length(), straight.length());  // 352 px along the travel instead of 288
}

TEST(Trajectory, GoalHereIsATurnOnTheSpotToTheGoalYaw)
{
  const MapQueries& q = faculty();
  const Mission m = missionTo(q, Pose2d{ 0.1, 0.0, 1.0 }, "home");
  const Trajectory t = planHop(q, m, MissionProgress{}, m.start, CameraView{}, ProcessingRate{}, HopParams{});
  ASSERT_TRUE(t.ends_at_goal);
  EXPECT_NEAR(t.points.back().x, 0.0, 1e-12);
  EXPECT_NEAR(t.points.back().yaw, 0.0, 1e-12);
  for (const TrajectoryPoint& p : t.points)
    EXPECT_LE(p.speed, HopParams{}.approach_speed);
  EXPECT_DOUBLE_EQ(t.points.back().speed, 0.0);
}

TEST(Trajectory, AvoidObstaclesDirect)
{
  const std::vector<MapObstacle> box = { { "box", { { 4.5, -0.25 }, { 5.1, -0.25 }, { 5.1, 0.15 }, { 4.5, 0.15 } }, {} } };
  const auto free = avoidObstacles(box, 0.35, 0.0, 1.0, 10.0, 1.0);
  ASSERT_EQ(free.size(), 2u);
  EXPECT_DOUBLE_EQ(free[1].first, 10.0);
  const auto around = avoidObstacles(box, 0.35, 0.0, 0.0, 10.0, 0.0);
  ASSERT_GE(around.size(), 3u);
  double length = 0.0;
  for (std::size_t i = 1; i < around.size(); ++i)
  {
    EXPECT_GE(distanceToPolygon(box[0].polygon, around[i - 1].first, around[i - 1].second, around[i].first,
                                around[i].second),
              0.35 - 1e-9);
    length += std::hypot(around[i].first - around[i - 1].first, around[i].second - around[i - 1].second);
  }
  EXPECT_GT(around[1].second, 0.0) << "round the nearer (left) side";
  EXPECT_LT(length, 10.3);
  EXPECT_TRUE(avoidObstacles(box, 0.35, 0.0, 0.0, 4.8, 0.4).empty());  // b within the clearance
  EXPECT_TRUE(avoidObstacles(box, 0.35, 4.8, 0.0, 0.0, 0.0).empty());  // a inside
  // Clockwise winding and a sharp triangle: still clear by the clearance.
  const std::vector<MapObstacle> needle = { { "n", { { 5.0, 1.0 }, { 5.2, -1.0 }, { 4.8, -1.0 } }, {} } };
  const auto past = avoidObstacles(needle, 0.3, 0.0, 0.8, 10.0, 0.8);
  ASSERT_GE(past.size(), 3u);
  for (std::size_t i = 1; i < past.size(); ++i)
    EXPECT_GE(distanceToPolygon(needle[0].polygon, past[i - 1].first, past[i - 1].second, past[i].first,
                                past[i].second),
              0.3 - 1e-9);
  // A wall with the way closed on both sides: none.
  // A ring of walls round a: no way out.
  const std::vector<MapObstacle> walls = { { "w", { { -2.2, -2.2 }, { -2, -2.2 }, { -2, 2.2 }, { -2.2, 2.2 } }, {} },
                                           { "e", { { 2, -2.2 }, { 2.2, -2.2 }, { 2.2, 2.2 }, { 2, 2.2 } }, {} },
                                           { "n", { { -2.2, 2 }, { 2.2, 2 }, { 2.2, 2.2 }, { -2.2, 2.2 } }, {} },
                                           { "s", { { -2.2, -2.2 }, { 2.2, -2.2 }, { 2.2, -2 }, { -2.2, -2 } }, {} } };
  EXPECT_TRUE(avoidObstacles(walls, 0.3, 0.0, 0.0, 10.0, 0.0).empty());
  EXPECT_EQ(avoidObstacles(walls, 0.3, 0.0, 0.0, 1.0, 1.0).size(), 2u);  // inside the ring: free
}

// Random star-shaped (often non-convex) polygons and random ends: every route returned starts at
// a, ends at b and keeps the clearance from every polygon; a U-shaped obstacle's pocket is given
// up (the convex hull is grown), never entered.
TEST(Trajectory, AvoidObstaclesRandomPolygonsKeepTheClearance)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int routed = 0, detours = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    std::vector<MapObstacle> obstacles;
    const int n_obstacles = 1 + trial % 3;
    for (int k = 0; k < n_obstacles; ++k)
    {
      MapObstacle o;
      o.id = "o" + std::to_string(k);
      const double cx = 2.0 + 6.0 * u(rng), cy = -2.0 + 4.0 * u(rng);
      const int n = 3 + static_cast<int>(6 * u(rng));
      for (int i = 0; i < n; ++i)
      {
        const double a = 2.0 * M_PI * (i + 0.8 * u(rng)) / n, r = 0.2 + 0.8 * u(rng);
        o.polygon.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
      }
      obstacles.push_back(o);
    }
    const double c = 0.1 + 0.4 * u(rng);
    const double ax = 0.0, ay = -3.0 + 6.0 * u(rng), bx = 10.0, by = -3.0 + 6.0 * u(rng);
    const auto route = avoidObstacles(obstacles, c, ax, ay, bx, by);
    if (route.empty())
      continue;
    ++routed;
    detours += route.size() > 2;
    EXPECT_DOUBLE_EQ(route.front().first, ax);
    EXPECT_DOUBLE_EQ(route.back().second, by);
    for (std::size_t i = 1; i < route.size(); ++i)
      for (const MapObstacle& o : obstacles)
        ASSERT_GE(distanceToPolygon(o.polygon, route[i - 1].first, route[i - 1].second, route[i].first,
                                    route[i].second),
                  c - 1e-9)
            << "trial " << trial;
  }
  EXPECT_GT(routed, 250);
  EXPECT_GT(detours, 100);
  // A U open towards a: its 1 m wide pocket is not a way through, nor a place to stop.
  const std::vector<MapObstacle> u_shape = { { "u", { { 4, -1 }, { 6, -1 }, { 6, 1 }, { 4, 1 }, { 4, 0.5 }, { 5.5, 0.5 },
                                                      { 5.5, -0.5 }, { 4, -0.5 } }, {} } };
  EXPECT_TRUE(avoidObstacles(u_shape, 0.2, 0.0, 0.0, 5.0, 0.0).empty());
  const auto round = avoidObstacles(u_shape, 0.2, 0.0, 0.0, 10.0, 0.0);
  ASSERT_GE(round.size(), 3u);
  for (const auto& v : round)
    EXPECT_FALSE(v.first > 4.0 && v.first < 5.5 && std::abs(v.second) < 0.5);
  EXPECT_NEAR(distanceToObstacles(u_shape, 5.0, 0.0), 0.5, 1e-12);  // in the pocket: outside the polygon
  EXPECT_DOUBLE_EQ(distanceToObstacles(u_shape, 5.8, 0.0), 0.0);
}

TEST(Trajectory, BoxInTheCorridorAvoidedWithClearance)
{
  const MapQueries& q = boxCorridor();
  const Mission m = missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "east");
  HopParams hp;
  const std::vector<Trajectory> hops = driveMission(q, m, CameraView{}, ProcessingRate{}, hp);
  ASSERT_TRUE(hops.back().ends_at_goal);
  EXPECT_NEAR(hops.back().points.back().x, 12.0, 1e-9);
  double max_y = 0.0;
  for (const Trajectory& t : hops)
  {
    EXPECT_TRUE(t.warning.empty()) << t.warning;
    for (std::size_t i = 1; i < t.points.size(); ++i)
    {
      const TrajectoryPoint& a = t.points[i - 1];
      const TrajectoryPoint& b = t.points[i];
      for (const MapObstacle& o : q.map().obstacles)
        ASSERT_GE(distanceToPolygon(o.polygon, a.x, a.y, b.x, b.y), hp.obstacle_clearance - 1e-9)
            << o.id << " at (" << a.x << ", " << a.y << ")";
      max_y = std::max(max_y, b.y);
      EXPECT_LE(std::hypot(b.x - a.x, b.y - a.y), hp.point_spacing + 1e-9);
    }
  }
  EXPECT_GT(max_y, 0.15 + hp.obstacle_clearance - 1e-9) << "went round the box";
  EXPECT_LT(max_y, hp.max_lateral_shift);
}

TEST(Trajectory, ImpossibleWayIsAWarningAndAStop)
{
  TopologicalMap map = boxCorridor().map();
  map.obstacles.push_back({ "wall", { { 7.0, -20.0 }, { 7.2, -20.0 }, { 7.2, 20.0 }, { 7.0, 20.0 } }, {} });
  const MapQueries q(map);
  const Mission m = missionTo(q, Pose2d{ 6.0, 0.0, 0.0 }, "east");
  const Trajectory t = planHop(q, m, MissionProgress{}, m.start, CameraView{}, ProcessingRate{}, HopParams{});
  EXPECT_NE(t.warning.find("keeps 0.35 m from the map's obstacles within max_lateral_shift 1.00 m"),
            std::string::npos)
      << t.warning;
  EXPECT_FALSE(t.ends_at_goal);
  EXPECT_DOUBLE_EQ(t.points.back().speed, 0.0);
  EXPECT_LT(t.points.back().x, 7.0 - 0.35);
}

TEST(Trajectory, AdvanceProgressCountsLampsAndSteps)
{
  const MapQueries& q = faculty();
  const Mission m = missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "robotics_lab");
  MissionProgress p;
  EXPECT_FALSE(advanceProgress(q, m, Pose2d{ 1.0, 0.0, 0.0 }, p));
  EXPECT_EQ(p.lamps_passed, 0);
  EXPECT_TRUE(advanceProgress(q, m, Pose2d{ 1.2, 0.05, 0.0 }, p));  // abreast of L01
  EXPECT_EQ(p.lamps_passed, 1);
  EXPECT_EQ(p.step, 0);
  EXPECT_TRUE(advanceProgress(q, m, Pose2d{ 7.0, 0.0, 0.0 }, p));  // beyond L02, L03
  EXPECT_EQ(p.lamps_passed, 3);
  EXPECT_TRUE(advanceProgress(q, m, Pose2d{ 11.95, 0.0, 0.0 }, p));  // at lab_junction
  EXPECT_EQ(p.lamps_passed, 5);
  EXPECT_EQ(p.step, 1);  // the turn
  EXPECT_FALSE(advanceProgress(q, m, Pose2d{ 12.0, 0.0, -0.5 }, p));  // still turning
  EXPECT_TRUE(advanceProgress(q, m, Pose2d{ 12.0, 0.0, -1.5 }, p));   // turned
  EXPECT_EQ(p.step, 2);
  EXPECT_TRUE(advanceProgress(q, m, Pose2d{ 12.0, -3.7, -M_PI / 2 }, p));  // through the door, past L21
  EXPECT_EQ(p.step, 3);
  EXPECT_EQ(p.lamps_passed, 6);
  EXPECT_TRUE(advanceProgress(q, m, Pose2d{ 12.0, -6.0, -M_PI / 2 }, p));
  EXPECT_EQ(p.step, 4);  // Stop: stays
  EXPECT_EQ(p.lamps_passed, 7);
  EXPECT_FALSE(advanceProgress(q, m, Pose2d{ 12.0, -6.0, -M_PI / 2 }, p));
  // Far ahead at once (after a kidnap): every step and lamp behind is counted.
  MissionProgress jump;
  EXPECT_TRUE(advanceProgress(q, m, Pose2d{ 12.0, -5.0, -M_PI / 2 }, jump));
  EXPECT_EQ(jump.step, 3);
  EXPECT_EQ(jump.lamps_passed, 6);  // L21 behind, L22 ahead
}

namespace
{

struct ClosedLoop
{
  bool arrived = false;
  double time = 0.0;
  double max_cross_track = 0.0;
  double min_clearance = 1e9;
  Pose2d robot;
};

//! The base controller's path tracker (control library) following the hops on a perfect
//! unicycle, re-planned every 0.5 s and whenever the progress moves, until the fine approach
//! distance (0.3 m) of the goal on the hop that ends there.
ClosedLoop followMission(const MapQueries& q, const Mission& m, const HopParams& hp)
{
  ClosedLoop out;
  const VelocityLimits limits;
  CommandLimiter limiter(limits);
  PathTracker tracker;
  MissionProgress progress;
  Pose2d robot = m.start;
  Trajectory hop;
  const double dt = 0.05;
  for (int tick = 0; tick < 8000; ++tick)
  {
    if (advanceProgress(q, m, robot, progress) || tick % 10 == 0)
    {
      hop = planHop(q, m, progress, robot, CameraView{}, ProcessingRate{}, hp);
      std::vector<PathPoint> pts;
      for (const TrajectoryPoint& p : hop.points)
        pts.push_back({ p.x, p.y, p.yaw, p.speed });
      tracker.setPath(pts);
    }
    if (hop.ends_at_goal && std::hypot(robot.x - m.goal.x, robot.y - m.goal.y) < 0.3)
    {
      out.arrived = true;
      break;
    }
    const PathReference ref = tracker.reference(robot, limits, 0.1);
    UnicycleCommand cmd;
    if (ref.turn_in_place)
      cmd.w = std::clamp(2.0 * wrapAngle(ref.pose.yaw - robot.yaw), -limits.max_w, limits.max_w);
    else
      cmd = trackingControl(robot, ref.pose, ref.v, ref.w, TrackingGains{});
    cmd = limiter.apply(cmd, dt);
    robot.x += cmd.v * std::cos(robot.yaw) * dt;
    robot.y += cmd.v * std::sin(robot.yaw) * dt;
    robot.yaw = wrapAngle(robot.yaw + cmd.w * dt);
    out.time += dt;
    out.max_cross_track = std::max(out.max_cross_track, distanceToPath(q, m, robot.x, robot.y));
    for (const MapObstacle& o : q.map().obstacles)
      out.min_clearance = std::min(out.min_clearance, distanceToPolygon(o.polygon, robot.x, robot.y, robot.x, robot.y));
  }
  out.robot = robot;
  return out;
}

}  // namespace

// The hops and the tracker together: the paper's run into the robotics lab (turns on the
// spot, the door) and the corridor with the box.
TEST(Trajectory, ClosedLoopWithThePathTracker)
{
  const MapQueries& q = faculty();
  const ClosedLoop lab = followMission(q, missionTo(q, Pose2d{ 0.0, 0.0, 0.0 }, "robotics_lab"), HopParams{});
  EXPECT_TRUE(lab.arrived) << "at (" << lab.robot.x << ", " << lab.robot.y << ") after " << lab.time << " s";
  EXPECT_LT(lab.max_cross_track, 0.1);
  EXPECT_LT(lab.time, 120.0);
  const MapQueries& box = boxCorridor();
  HopParams hp;
  const ClosedLoop around = followMission(box, missionTo(box, Pose2d{ 0.0, 0.0, 0.0 }, "east"), hp);
  EXPECT_TRUE(around.arrived) << "at (" << around.robot.x << ", " << around.robot.y << ")";
  EXPECT_GT(around.min_clearance, hp.obstacle_clearance - 0.05);
  EXPECT_LT(around.max_cross_track, hp.max_lateral_shift);
  std::printf("closed loop: lab %.1f s, off path %.3f m; box corridor %.1f s, off path %.3f m, clearance %.3f m\n",
              lab.time, lab.max_cross_track, around.time, around.max_cross_track, around.min_clearance);
}
