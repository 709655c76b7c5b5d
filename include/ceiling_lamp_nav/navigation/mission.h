#pragma once
//! @file mission.h
//! @brief The paper's first navigation stage (section IV, "path identification"): from the
//! robot's pose to a goal node, the shortest path on the graph, the lamps met in order and a
//! behaviour per stretch. ROS-free. Units: m, rad, map frame.

#include "ceiling_lamp_nav/geometry/pose2d.h"
#include "ceiling_lamp_nav/map/map_queries.h"

#include <optional>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief What the robot does on one stretch of a mission.
enum class Behaviour
{
  FollowCorridor,  //!< drive along an edge, passing its lamps
  TurnLeft,        //!< turn on the spot (or on a tight arc) at a corner or junction node, + yaw
  TurnRight,       //!< the same, - yaw
  EnterDoor,       //!< the edge that ends at a door or room node: slower, the door is narrow
  Stop             //!< the fine approach to the goal pose, then stand still
};
const char* toString(Behaviour b);  //!< "follow_corridor", "turn_left", "turn_right", "enter_door", "stop"

//! @brief One stretch of a mission.
struct MissionStep
{
  Behaviour behaviour = Behaviour::FollowCorridor;
  int path_edge = -1;  //!< index into MapPath::edges for FollowCorridor / EnterDoor; -1 for turns and Stop
  int node = -1;       //!< node the step ends at (the turn's node, the goal for Stop)
  double turn = 0.0;   //!< heading change of a turn (rad, + left); 0 otherwise
  double length = 0.0; //!< travel distance of the step (m); 0 for turns and Stop
  std::vector<int> lamps;  //!< lamp indices met on this step, in order (none for turns and Stop)
};

//! @brief A planned mission: the graph path and its stretches.
struct Mission
{
  std::string goal_id;
  int goal_node = -1;
  Pose2d start;                    //!< the robot's pose when planned
  Pose2d goal;                     //!< the goal node's pose (the node must have a yaw)
  MapPath path;                    //!< MapQueries' shortest path (nodes, edges, lamps in order, turns)
  std::vector<MissionStep> steps;  //!< in order; the last is always Stop
};

//! @brief Result of planMission: a mission, or the reason there is none (naming the goal).
struct MissionPlan
{
  std::optional<Mission> mission;
  std::string error;  //!< empty with a mission
};

//! @brief Planning options.
struct MissionParams
{
  double node_radius = 0.5;       //!< (m) a robot this close to a node starts at that node
  double turn_threshold = 0.35;   //!< (rad) smaller heading changes at a node are not a turn
};

//! @brief Plans from the robot's pose to `goal_id`. Starting within node_radius of a node the
//! path starts at that node, else on the nearest edge (MapQueries::shortestPath(edge, ...)).
//! Refused (error, no mission) when the goal is unknown, unreachable, has no yaw, or the map has
//! no edge to start from. A goal equal to the start node gives the single step Stop.
MissionPlan planMission(const MapQueries& q, const Pose2d& robot, const std::string& goal_id,
                        const MissionParams& params = MissionParams());

//! @brief Distance (m) from (x, y) to the mission's path polyline (the start position, then the
//! nodes in order). The navigator re-plans when it exceeds a
//! tolerance (after an initialpose, a recovery, a kidnap).
double distanceToPath(const MapQueries& q, const Mission& m, double x, double y);

}  // namespace ceiling_lamp_nav
