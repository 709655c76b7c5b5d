// Mission planning: the paper's "path identification" stage (doc/navigation.md#mission). The
// graph path comes from MapQueries; this file only cuts it into behaviours.

#include "ceiling_lamp_nav/navigation/mission.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ceiling_lamp_nav
{

const char* toString(Behaviour b)
{
  switch (b)
  {
    case Behaviour::FollowCorridor:
      return "follow_corridor";
    case Behaviour::TurnLeft:
      return "turn_left";
    case Behaviour::TurnRight:
      return "turn_right";
    case Behaviour::EnterDoor:
      return "enter_door";
    case Behaviour::Stop:
      return "stop";
  }
  return "unknown";
}

namespace
{

//! The edge step of path edge `i`, with the lamps met on it in the order of MapPath::lamps
//! (the planner's rule: on a partial first edge only the lamps ahead, a junction lamp once).
MissionStep edgeStep(const MapQueries& q, const MapPath& path, std::size_t i, int last_lamp)
{
  const DirectedEdge& e = path.edges[i];
  MissionStep s;
  s.path_edge = static_cast<int>(i);
  s.node = q.endNode(e);
  const NodeType end_type = q.map().nodes[s.node].type;
  s.behaviour = end_type == NodeType::Door || end_type == NodeType::Room ? Behaviour::EnterDoor
                                                                          : Behaviour::FollowCorridor;
  const bool partial = i == 0 && path.starts_on_edge;
  const double edge_length = q.map().edges[e.edge].length;
  s.length = partial ? std::max(0.0, edge_length - path.start_progress) : edge_length;
  for (const LampOnEdge& l : q.lampsAlongEdge(e))
  {
    if (partial && l.progress < path.start_progress - 1e-6)
      continue;
    if (l.lamp == last_lamp)
      continue;
    s.lamps.push_back(l.lamp);
    last_lamp = l.lamp;
  }
  return s;
}

std::vector<MissionStep> stepsOf(const MapQueries& q, const MapPath& path, int goal_node, double turn_threshold)
{
  std::vector<MissionStep> steps;
  int last_lamp = -1;
  for (std::size_t i = 0; i < path.edges.size(); ++i)
  {
    steps.push_back(edgeStep(q, path, i, last_lamp));
    if (!steps.back().lamps.empty())
      last_lamp = steps.back().lamps.back();
    if (i < path.turns.size() && std::abs(path.turns[i]) > turn_threshold)
    {
      MissionStep t;
      t.behaviour = path.turns[i] > 0.0 ? Behaviour::TurnLeft : Behaviour::TurnRight;
      t.node = steps.back().node;
      t.turn = path.turns[i];
      steps.push_back(t);
    }
  }
  MissionStep stop;
  stop.behaviour = Behaviour::Stop;
  stop.node = goal_node;
  steps.push_back(stop);
  return steps;
}

//! The graph path from the robot's position: from the node within node_radius, else from the
//! nearest edge. Sets `error` (naming the goal) when there is none.
std::optional<MapPath> pathFrom(const MapQueries& q, const Pose2d& robot, int goal, const std::string& goal_id,
                                const MissionParams& params, std::string& error)
{
  const TopologicalMap& map = q.map();
  const std::string file = map.source.empty() ? std::string("map") : map.source;
  const GraphLocation where = q.locate(robot.x, robot.y, params.node_radius);
  std::optional<MapPath> path;
  std::string from;
  if (!where.node.empty())
  {
    path = q.shortestPath(map.nodeIndex(where.node), goal);
    from = "node \"" + where.node + "\"";
  }
  else if (where.edge < 0)
  {
    error = file + ": goal \"" + goal_id + "\": the map has no edge to start from (the robot is at no node)";
    return std::nullopt;
  }
  else
  {
    path = q.shortestPath(where.edge, where.progress, goal);
    from = "edge " + where.edge_from + " -> " + where.edge_to;
  }
  if (!path)
    error = file + ": goal \"" + goal_id + "\": unreachable from " + from;
  return path;
}

}  // namespace

MissionPlan planMission(const MapQueries& q, const Pose2d& robot, const std::string& goal_id,
                        const MissionParams& params)
{
  MissionPlan plan;
  const TopologicalMap& map = q.map();
  plan.error = requireYaw(map, goal_id, "goal \"" + goal_id + "\"");
  if (!plan.error.empty())
    return plan;
  const int goal = map.nodeIndex(goal_id);
  std::optional<MapPath> path = pathFrom(q, robot, goal, goal_id, params, plan.error);
  if (!path)
    return plan;
  Mission m;
  m.goal_id = goal_id;
  m.goal_node = goal;
  m.start = robot;
  m.goal = Pose2d{ map.nodes[goal].x, map.nodes[goal].y, *map.nodes[goal].yaw };
  m.steps = stepsOf(q, *path, goal, params.turn_threshold);
  m.path = std::move(*path);
  plan.mission = std::move(m);
  return plan;
}

namespace
{

double distanceToSegment(double x, double y, double ax, double ay, double bx, double by)
{
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0.0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(x - (ax + t * dx), y - (ay + t * dy));
}

}  // namespace

double distanceToPath(const MapQueries& q, const Mission& m, double x, double y)
{
  double px = m.start.x, py = m.start.y;
  double best = std::hypot(x - px, y - py);
  for (int n : m.path.nodes)
  {
    if (n < 0 || n >= static_cast<int>(q.map().nodes.size()))
      continue;
    const MapNode& node = q.map().nodes[n];
    best = std::min(best, distanceToSegment(x, y, px, py, node.x, node.y));
    px = node.x;
    py = node.y;
  }
  return best;
}

}  // namespace ceiling_lamp_nav
