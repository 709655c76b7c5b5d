// The hop-by-hop reference path (doc/navigation.md#trajectory): waypoints along the mission
// from the robot's estimate (lamp window entries, pass points, exits, nodes, the goal), each
// straight piece routed around the obstacles, corners turned on the spot or on an arc, then
// densified and given the speeds that keep every lamp in view long enough.

#include "ceiling_lamp_nav/navigation/trajectory.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ceiling_lamp_nav
{

namespace
{

//! When a heading change between two pieces becomes a turn on the spot (rad): at a turn node
//! any change; leaving the robot's position a change above kStartTurnAngle (on a turn step, above
//! kTurnDone's tenth: finish the turn); elsewhere (a detour's corner, the shift towards a pass
//! offset) only above kSharpAngle, smaller ones are left to the tracker's curvature limit.
constexpr double kNodeTurnAngle = 1e-3;
constexpr double kStartTurnAngle = 0.35;
constexpr double kSharpAngle = 1.0;
//! Waypoints (but the goal) closer than this to the robot are dropped: a piece of a few mm would
//! give a heading that flips with every new estimate (m).
constexpr double kNearRobot = 0.1;
//! Points within this distance of a turn node drive at cruise * turn_speed_factor (m).
constexpr double kTurnSlowRadius = 0.5;
//! An edge step ends this close to (or past) its end node (m, along the edge).
constexpr double kNodeReached = 0.1;
//! A turn step ends with the heading this close to the next edge's (rad), or once the robot is
//! kTurnLeftBehind along the next edge (m).
constexpr double kTurnDone = 0.2;
constexpr double kTurnLeftBehind = 0.3;
//! Search step for a feasible pass offset when the wanted one leaves the lamp out of view (m).
constexpr double kOffsetSearchStep = 0.01;
//! Waypoints closer than this are one (m).
constexpr double kSamePoint = 1e-6;

//! An edge step's line in its travel direction.
struct StepLine
{
  double ax = 0.0, ay = 0.0, ux = 1.0, uy = 0.0, length = 0.0, heading = 0.0;
  double along(double x, double y) const { return (x - ax) * ux + (y - ay) * uy; }
  double px(double s, double lat) const { return ax + s * ux - lat * uy; }
  double py(double s, double lat) const { return ay + s * uy + lat * ux; }
};

StepLine lineOf(const MapQueries& q, const Mission& m, const MissionStep& step)
{
  StepLine l;
  const DirectedEdge& e = m.path.edges[step.path_edge];
  const MapNode& a = q.map().nodes[q.startNode(e)];
  const MapNode& b = q.map().nodes[q.endNode(e)];
  l.ax = a.x;
  l.ay = a.y;
  l.length = std::hypot(b.x - a.x, b.y - a.y);
  if (l.length > 1e-9)
  {
    l.ux = (b.x - a.x) / l.length;
    l.uy = (b.y - a.y) / l.length;
  }
  l.heading = std::atan2(l.uy, l.ux);
  return l;
}

bool isEdgeStep(const MissionStep& s)
{
  return s.behaviour == Behaviour::FollowCorridor || s.behaviour == Behaviour::EnterDoor;
}

bool isTurnStep(const MissionStep& s)
{
  return s.behaviour == Behaviour::TurnLeft || s.behaviour == Behaviour::TurnRight;
}

//! How one lamp is passed: the robot's lateral offset from the edge line there, the window of
//! robot positions in which the lamp is fully in view, and the speed limit that window gives.
struct LampPlan
{
  int lamp = -1, path_index = -1, step = -1;
  double progress = 0.0;  //!< lamp centre along the step line (m)
  double robot_lateral = 0.0;  //!< robot path's offset from the edge line at the pass (m, + left)
  VisibilityWindow window;
  double limit = 0.0;  //!< (m/s), meaningful when window.visible
  StepLine line;
};

//! The robot's lateral offset that puts the camera centre at lamp_lateral_offset from the lamp
//! (clamped to max_lateral_shift); when the lamp would not be fully in view there, the feasible
//! offset nearest the edge line; none feasible: the edge line.
LampPlan planLamp(const MapQueries& q, const StepLine& line, const LampOnEdge& l, const CameraView& cam,
                  const ProcessingRate& rate, const HopParams& hp)
{
  const MapLamp& lamp = q.map().lamps[l.lamp];
  LampPlan p;
  p.lamp = l.lamp;
  p.progress = l.progress;
  p.line = line;
  LampPass pass;
  pass.length = lamp.length;
  pass.width = lamp.width;
  pass.relative_yaw = wrapAngle(lamp.yaw - line.heading);
  const double shift = std::max(0.0, hp.max_lateral_shift);
  auto windowAt = [&](double robot_lateral) {
    pass.lateral = l.lateral - robot_lateral;  // + when the lamp is to the robot's left
    return lampVisibilityWindow(cam, pass);
  };
  p.robot_lateral = std::clamp(l.lateral + hp.lamp_lateral_offset - cam.cam_left, -shift, shift);
  p.window = windowAt(p.robot_lateral);
  for (int k = 0; !p.window.visible && k * kOffsetSearchStep <= shift + 1e-12; ++k)
    for (double sign : { 1.0, -1.0 })
    {
      const double lat = sign * k * kOffsetSearchStep;
      const VisibilityWindow w = windowAt(lat);
      if (w.visible && !p.window.visible)
      {
        p.window = w;
        p.robot_lateral = lat;
      }
    }
  if (!p.window.visible)
    p.robot_lateral = 0.0;
  pass.lateral = l.lateral - p.robot_lateral;
  p.limit = p.window.visible ? lampSpeedLimit(cam, pass, rate, std::max(1, hp.frames_per_lamp)) : 0.0;
  return p;
}

struct Waypoint
{
  double x = 0.0, y = 0.0;
  int step = -1;
  int turn_step = -1;  //!< a Turn step at this node (its index), -1 otherwise
  bool goal = false;
};

//! Everything planHop works with.
struct HopContext
{
  const MapQueries& q;
  const Mission& m;
  const MissionProgress& progress;
  const Pose2d& robot;
  const CameraView& cam;
  const ProcessingRate& rate;
  const HopParams& hp;
  std::vector<Waypoint> waypoints;
  std::vector<LampPlan> lamps;  //!< the lamps whose windows shape the speeds
  std::vector<std::pair<double, double>> turn_nodes;
  int passes_left = 2;  //!< pass points still to come: the next lamp's and the one after
  bool reaches_goal = false;
};

void addWaypoint(std::vector<Waypoint>& w, const Waypoint& p)
{
  if (!w.empty() && std::hypot(w.back().x - p.x, w.back().y - p.y) < kSamePoint)
  {
    if (p.turn_step >= 0)
      w.back().turn_step = p.turn_step;
    if (p.goal)
    {
      w.back().goal = true;
      w.back().step = p.step;
    }
    return;
  }
  w.push_back(p);
}

//! Index into Mission::path.lamps of the first lamp of each step.
std::vector<int> firstLampIndex(const Mission& m)
{
  std::vector<int> first;
  int n = 0;
  for (const MissionStep& s : m.steps)
  {
    first.push_back(n);
    n += static_cast<int>(s.lamps.size());
  }
  return first;
}

//! Waypoints of one edge step beyond `from` (m along it): for each lamp not passed, its window
//! entry, pass point and exit at the pass offset (an exit dropped where the next window has
//! begun), then the end node. Returns false once the hop's last pass point is added.
bool edgeWaypoints(HopContext& c, int k, double from)
{
  const MissionStep& step = c.m.steps[k];
  const StepLine line = lineOf(c.q, c.m, step);
  const std::vector<LampOnEdge> on_edge = c.q.lampsAlongEdge(c.m.path.edges[step.path_edge]);
  const int first = firstLampIndex(c.m)[k];
  struct Cand
  {
    double s, lat;
    bool pass;
  };
  std::vector<Cand> cands;
  // On the last stretch the hop runs on to the goal, past every lamp left.
  const bool final_stretch =
      k + 1 < static_cast<int>(c.m.steps.size()) && c.m.steps[k + 1].behaviour == Behaviour::Stop;
  auto more = [&] { return c.passes_left > 0 || final_stretch; };
  for (std::size_t i = 0; i < step.lamps.size() && more(); ++i)
  {
    const int index = first + static_cast<int>(i);
    const auto it = std::find_if(on_edge.begin(), on_edge.end(),
                                 [&](const LampOnEdge& l) { return l.lamp == step.lamps[i]; });
    if (index < c.progress.lamps_passed - 1 || it == on_edge.end())
      continue;
    LampPlan p = planLamp(c.q, line, *it, c.cam, c.rate, c.hp);
    p.path_index = index;
    p.step = k;
    c.lamps.push_back(p);
    const double pass_s = std::min(p.progress - c.cam.cam_fwd, line.length);
    if (index < c.progress.lamps_passed || pass_s <= from + kSamePoint)
      continue;  // passed or behind: only its window's speed limit still matters
    if (p.window.visible && p.progress + p.window.s_begin < pass_s - kSamePoint)
      cands.push_back({ p.progress + p.window.s_begin, p.robot_lateral, false });
    cands.push_back({ pass_s, p.robot_lateral, true });
    --c.passes_left;
    if (more() && p.window.visible)
      cands.push_back({ p.progress + p.window.s_end, p.robot_lateral, false });
  }
  if (more())
    cands.push_back({ line.length, 0.0, true });
  double last_s = from;
  for (std::size_t i = 0; i < cands.size(); ++i)
  {
    const Cand& cd = cands[i];
    const bool ordered = cd.s > last_s + kSamePoint && (i + 1 == cands.size() || cd.s < cands[i + 1].s - kSamePoint);
    if (!cd.pass && (!ordered || cd.s >= line.length - kSamePoint))
      continue;
    if (cd.s <= from + kSamePoint)
      continue;
    addWaypoint(c.waypoints, Waypoint{ line.px(cd.s, cd.lat), line.py(cd.s, cd.lat), k, -1, false });
    last_s = cd.s;
  }
  return more();
}

//! The hop's waypoints from progress.step on, up to the pass point of the lamp after the next
//! one, or the goal.
void collectWaypoints(HopContext& c)
{
  for (int k = std::max(0, c.progress.step); k < static_cast<int>(c.m.steps.size()); ++k)
  {
    const MissionStep& step = c.m.steps[k];
    if (isEdgeStep(step))
    {
      const double from = k == c.progress.step ? lineOf(c.q, c.m, step).along(c.robot.x, c.robot.y)
                                               : -std::numeric_limits<double>::infinity();
      if (!edgeWaypoints(c, k, from))
        return;
    }
    else if (isTurnStep(step))
    {
      const MapNode& n = c.q.map().nodes[step.node];
      addWaypoint(c.waypoints, Waypoint{ n.x, n.y, k, k, false });
      c.turn_nodes.emplace_back(n.x, n.y);
    }
    else
    {
      addWaypoint(c.waypoints, Waypoint{ c.m.goal.x, c.m.goal.y, k, -1, true });
      c.reaches_goal = true;
      return;
    }
  }
}

//! Replaces each turn waypoint by an arc of corner_radius tangent to both pieces (shortened
//! so it takes at most half of either piece).
std::vector<Waypoint> roundCorners(const std::vector<Waypoint>& w, const Pose2d& robot, const HopParams& hp)
{
  if (hp.corner_radius <= 0.0)
    return w;
  std::vector<Waypoint> out;
  for (std::size_t i = 0; i < w.size(); ++i)
  {
    const double px = i ? w[i - 1].x : robot.x, py = i ? w[i - 1].y : robot.y;
    if (w[i].turn_step < 0 || i + 1 == w.size())
    {
      out.push_back(w[i]);
      continue;
    }
    const double l1 = std::hypot(w[i].x - px, w[i].y - py), l2 = std::hypot(w[i + 1].x - w[i].x, w[i + 1].y - w[i].y);
    const double h1 = std::atan2(w[i].y - py, w[i].x - px), h2 = std::atan2(w[i + 1].y - w[i].y, w[i + 1].x - w[i].x);
    const double turn = wrapAngle(h2 - h1);
    const double tan_half = std::tan(0.5 * std::abs(turn));
    if (l1 < 1e-6 || l2 < 1e-6 || tan_half < 1e-6 || std::abs(turn) > M_PI - 1e-3)
    {
      out.push_back(w[i]);
      continue;
    }
    const double t = std::min({ hp.corner_radius * tan_half, 0.5 * l1, 0.5 * l2 });
    const double r = t / tan_half;
    const double sx = w[i].x - t * std::cos(h1), sy = w[i].y - t * std::sin(h1);
    const double side = turn > 0.0 ? 1.0 : -1.0;  // centre to the left for a left turn
    const double cx = sx - side * r * std::sin(h1), cy = sy + side * r * std::cos(h1);
    const int n = std::max(2, static_cast<int>(std::ceil(std::abs(turn) * r / std::max(1e-3, hp.point_spacing))));
    for (int j = 0; j <= n; ++j)
    {
      const double a = h1 + turn * j / n - side * M_PI / 2;
      Waypoint p = w[i];
      p.turn_step = -1;
      p.step = j * 2 < n ? w[i].step : w[i].turn_step;
      p.x = cx + r * std::cos(a);
      p.y = cy + r * std::sin(a);
      out.push_back(p);
    }
  }
  return out;
}

//! Appends the straight piece to (x, y): a turn on the spot first when the heading changes by
//! more than `spot_turn` (rad), then points every <= point_spacing.
void appendPiece(std::vector<TrajectoryPoint>& pts, double x, double y, int step, int turn_step, double spot_turn,
                 double spacing)
{
  const TrajectoryPoint from = pts.back();
  const double len = std::hypot(x - from.x, y - from.y);
  if (len < kSamePoint)
    return;
  const double h = std::atan2(y - from.y, x - from.x);
  if (std::abs(wrapAngle(h - from.yaw)) > spot_turn)
  {
    TrajectoryPoint turned = from;
    turned.yaw = h;
    turned.step = turn_step >= 0 ? turn_step : from.step;
    pts.push_back(turned);
  }
  else
    pts.back().yaw = h;
  const int n = std::max(1, static_cast<int>(std::ceil(len / std::max(1e-3, spacing) - 1e-9)));
  for (int i = 1; i <= n; ++i)
  {
    TrajectoryPoint p;
    p.x = from.x + (x - from.x) * i / n;
    p.y = from.y + (y - from.y) * i / n;
    p.yaw = h;
    p.step = step;
    pts.push_back(p);
  }
}

//! avoidObstacles, refused (empty) when the detour leaves the mission's path by more than
//! max_lateral_shift: beyond that the corridor's walls, which the map does not hold, are near.
//! A robot already closer to an obstacle than the clearance (a corner cut while tracking) is
//! routed with the clearance it has (0.9 of it: the grown corners are up to 8 % wider), so it
//! can still get away.
std::vector<std::pair<double, double>> routeAround(const HopContext& c, double ax, double ay, double bx, double by)
{
  const double near = distanceToObstacles(c.q.map().obstacles, ax, ay);
  const double clearance = std::min(c.hp.obstacle_clearance, 0.9 * near);
  auto route = avoidObstacles(c.q.map().obstacles, clearance, ax, ay, bx, by);
  for (std::size_t i = 1; i + 1 < route.size(); ++i)
    if (distanceToPath(c.q, c.m, route[i].first, route[i].second) > c.hp.max_lateral_shift + 1e-9)
      return {};
  return route;
}

//! The points through the waypoints, every piece routed around the obstacles. A waypoint
//! within the clearance of an obstacle (a window entry or pass point next to a box) is left
//! out; when the last one cannot be reached the reference stops short, with a warning.
void buildPoints(const HopContext& c, const std::vector<Waypoint>& w, Trajectory& t)
{
  TrajectoryPoint start;
  start.x = c.robot.x;
  start.y = c.robot.y;
  start.yaw = c.robot.yaw;
  start.step = std::max(0, c.progress.step);
  t.points.push_back(start);
  int turn_step = -1;
  const bool turning = c.progress.step >= 0 && c.progress.step < static_cast<int>(c.m.steps.size()) &&
                       isTurnStep(c.m.steps[c.progress.step]);
  for (std::size_t k = 0; k < w.size(); ++k)
  {
    const Waypoint& wp = w[k];
    const TrajectoryPoint& from = t.points.back();
    const bool first = t.points.size() == 1;
    if (first && !wp.goal && std::hypot(wp.x - from.x, wp.y - from.y) < kNearRobot)
    {
      turn_step = std::max(turn_step, wp.turn_step);
      continue;
    }
    const auto route = routeAround(c, from.x, from.y, wp.x, wp.y);
    if (route.empty() && k + 1 < w.size())
      continue;
    if (route.empty())
    {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "no way from (%.2f, %.2f) to (%.2f, %.2f) keeps %.2f m from the map's obstacles "
                    "within max_lateral_shift %.2f m of the path: the reference stops short",
                    from.x, from.y, wp.x, wp.y, c.hp.obstacle_clearance, c.hp.max_lateral_shift);
      t.warning = buf;
      return;
    }
    for (std::size_t i = 1; i < route.size(); ++i)
    {
      double spot = kSharpAngle;
      if (i == 1 && turn_step >= 0)
        spot = kNodeTurnAngle;
      else if (i == 1 && t.points.size() == 1)
        spot = turning ? 0.1 * kTurnDone : kStartTurnAngle;
      appendPiece(t.points, route[i].first, route[i].second, wp.step, i == 1 ? turn_step : -1, spot,
                  c.hp.point_spacing);
    }
    turn_step = wp.turn_step;
    if (wp.goal)
      t.ends_at_goal = true;
  }
}

double pointSpeed(const HopContext& c, const TrajectoryPoint& p)
{
  const HopParams& hp = c.hp;
  double v = hp.cruise_speed;
  const int n_steps = static_cast<int>(c.m.steps.size());
  if (p.step >= 0 && p.step < n_steps && c.m.steps[p.step].behaviour == Behaviour::EnterDoor)
    v = std::min(v, hp.cruise_speed * hp.door_speed_factor);
  for (const auto& n : c.turn_nodes)
    if (std::hypot(p.x - n.first, p.y - n.second) <= kTurnSlowRadius)
      v = std::min(v, hp.cruise_speed * hp.turn_speed_factor);
  if (std::hypot(p.x - c.m.goal.x, p.y - c.m.goal.y) <= hp.approach_distance)
    v = std::min(v, hp.approach_speed);
  for (const LampPlan& l : c.lamps)
  {
    if (!l.window.visible || l.step != p.step)
      continue;
    const double s = l.line.along(p.x, p.y) - l.progress;
    if (s >= l.window.s_begin && s <= l.window.s_end)
      v = std::min(v, l.limit);
  }
  return std::max(0.0, v);
}

}  // namespace

Trajectory planHop(const MapQueries& q, const Mission& mission, const MissionProgress& progress, const Pose2d& robot,
                   const CameraView& camera, const ProcessingRate& rate, const HopParams& params)
{
  Trajectory t;
  const int n_lamps = static_cast<int>(mission.path.lamps.size());
  if (progress.lamps_passed >= 0 && progress.lamps_passed < n_lamps)
    t.next_lamp = mission.path.lamps[progress.lamps_passed];
  HopContext c{ q, mission, progress, robot, camera, rate, params, {}, {}, {}, 2, false };
  collectWaypoints(c);
  buildPoints(c, roundCorners(c.waypoints, robot, params), t);
  for (TrajectoryPoint& p : t.points)
    p.speed = pointSpeed(c, p);
  if (t.ends_at_goal)
  {
    // The goal pose itself: turned on the spot to the goal's yaw.
    if (std::abs(wrapAngle(mission.goal.yaw - t.points.back().yaw)) > 1e-9)
    {
      TrajectoryPoint g = t.points.back();
      g.yaw = mission.goal.yaw;
      t.points.push_back(g);
    }
    t.points.back().yaw = mission.goal.yaw;
  }
  // The stop at the end (and the turn there on the spot).
  const TrajectoryPoint last = t.points.back();
  for (TrajectoryPoint& p : t.points)
    if (std::hypot(p.x - last.x, p.y - last.y) < kSamePoint)
      p.speed = 0.0;
  return t;
}

namespace
{

//! One step of advanceProgress; true when the progress moved.
bool advanceOnce(const MapQueries& q, const Mission& m, const Pose2d& robot, MissionProgress& p)
{
  const std::vector<int> first = firstLampIndex(m);
  const int n_steps = static_cast<int>(m.steps.size());
  if (p.step < 0 || p.step >= n_steps)
    return false;
  const MissionStep& step = m.steps[p.step];
  if (p.lamps_passed < first[p.step])
  {
    p.lamps_passed = first[p.step];  // the lamps of the steps behind
    return true;
  }
  if (isEdgeStep(step))
  {
    const StepLine line = lineOf(q, m, step);
    const double along = line.along(robot.x, robot.y);
    const int end = first[p.step] + static_cast<int>(step.lamps.size());
    if (p.lamps_passed < end)
    {
      const int i = p.lamps_passed - first[p.step];
      const MapLamp& lamp = q.map().lamps[step.lamps[i]];
      if (along >= line.along(lamp.x, lamp.y) || along >= line.length - kNodeReached)
      {
        ++p.lamps_passed;
        return true;
      }
      return false;
    }
    if (along >= line.length - kNodeReached && p.step + 1 < n_steps)
    {
      ++p.step;
      return true;
    }
    return false;
  }
  if (isTurnStep(step) && p.step + 1 < n_steps)
  {
    const MissionStep& next = m.steps[p.step + 1];
    bool done = !isEdgeStep(next);
    if (!done)
    {
      const StepLine line = lineOf(q, m, next);
      done = std::abs(wrapAngle(robot.yaw - line.heading)) < kTurnDone ||
             line.along(robot.x, robot.y) > kTurnLeftBehind;
    }
    if (done)
    {
      ++p.step;
      return true;
    }
  }
  return false;
}

}  // namespace

bool advanceProgress(const MapQueries& q, const Mission& mission, const Pose2d& robot, MissionProgress& progress)
{
  bool changed = false;
  for (int guard = 0; guard < 10000 && advanceOnce(q, mission, robot, progress); ++guard)
    changed = true;
  return changed;
}

}  // namespace ceiling_lamp_nav
