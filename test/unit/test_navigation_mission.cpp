// Mission planning: behaviours on every node type of the faculty map (corridor, t_junction left
// and right, corner, end_corridor, door, room), the refusals, goal = here, starting on an edge,
// and the distance to the planned path.

#include "ceiling_lamp_nav/navigation/mission.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

const MapQueries& faculty()
{
  static const MapQueries q = [] {
    MapLoadResult r = loadMap(std::string(CLN_SOURCE_DIR) + "/maps/faculty.yaml");
    if (!r.ok())
      throw std::runtime_error("faculty.yaml does not load");
    return MapQueries(*r.map);
  }();
  return q;
}

std::vector<std::string> behaviours(const Mission& m)
{
  std::vector<std::string> out;
  for (const MissionStep& s : m.steps)
    out.push_back(toString(s.behaviour));
  return out;
}

std::vector<std::string> lampIds(const MapQueries& q, const std::vector<int>& lamps)
{
  std::vector<std::string> out;
  for (int l : lamps)
    out.push_back(q.map().lamps[l].id);
  return out;
}

std::string nodeId(const MapQueries& q, int n)
{
  return q.map().nodes[n].id;
}

Mission plan(const MapQueries& q, const Pose2d& robot, const std::string& goal)
{
  const MissionPlan p = planMission(q, robot, goal);
  if (!p.mission)
    throw std::runtime_error("no mission to " + goal + ": " + p.error);
  EXPECT_TRUE(p.error.empty());
  return *p.mission;
}

using Ids = std::vector<std::string>;

}  // namespace

TEST(Mission, ToStringSpellings)
{
  EXPECT_STREQ(toString(Behaviour::FollowCorridor), "follow_corridor");
  EXPECT_STREQ(toString(Behaviour::TurnLeft), "turn_left");
  EXPECT_STREQ(toString(Behaviour::TurnRight), "turn_right");
  EXPECT_STREQ(toString(Behaviour::EnterDoor), "enter_door");
  EXPECT_STREQ(toString(Behaviour::Stop), "stop");
}

// The paper's run: along the corridor past 5 lamps, right at lab_junction (a corridor node),
// through the door into the room.
TEST(Mission, HomeToRoboticsLabTurnsRightThroughTheDoor)
{
  const MapQueries& q = faculty();
  const Mission m = plan(q, Pose2d{ 0.0, 0.0, 0.0 }, "robotics_lab");
  EXPECT_EQ(m.goal_id, "robotics_lab");
  EXPECT_EQ(nodeId(q, m.goal_node), "robotics_lab");
  EXPECT_DOUBLE_EQ(m.goal.x, 12.0);
  EXPECT_DOUBLE_EQ(m.goal.y, -6.0);
  EXPECT_NEAR(m.goal.yaw, -M_PI / 2, 1e-6);
  EXPECT_EQ(behaviours(m), (Ids{ "follow_corridor", "turn_right", "enter_door", "enter_door", "stop" }));
  ASSERT_EQ(m.steps.size(), 5u);
  EXPECT_EQ(lampIds(q, m.steps[0].lamps), (Ids{ "L01", "L02", "L03", "L04", "L05" }));
  EXPECT_EQ(nodeId(q, m.steps[0].node), "lab_junction");
  EXPECT_EQ(m.steps[0].path_edge, 0);
  EXPECT_DOUBLE_EQ(m.steps[0].length, 12.0);
  EXPECT_EQ(nodeId(q, m.steps[1].node), "lab_junction");
  EXPECT_NEAR(m.steps[1].turn, -M_PI / 2, 1e-6);
  EXPECT_EQ(m.steps[1].path_edge, -1);
  EXPECT_DOUBLE_EQ(m.steps[1].length, 0.0);
  EXPECT_TRUE(m.steps[1].lamps.empty());
  EXPECT_EQ(nodeId(q, m.steps[2].node), "lab_door");  // door node
  EXPECT_EQ(nodeId(q, m.steps[3].node), "robotics_lab");  // room node
  EXPECT_EQ(lampIds(q, m.steps[3].lamps), (Ids{ "L21", "L22" }));
  EXPECT_EQ(nodeId(q, m.steps[4].node), "robotics_lab");
  EXPECT_EQ(m.steps[4].path_edge, -1);
  // The steps' lamps are the path's lamps, in order.
  std::vector<int> all;
  for (const MissionStep& s : m.steps)
    all.insert(all.end(), s.lamps.begin(), s.lamps.end());
  EXPECT_EQ(all, m.path.lamps);
}

// Straight on at corridor nodes, right at the corner, left at the T-junction, into the door.
TEST(Mission, HomeToOfficeDoorCornerRightTJunctionLeft)
{
  const MapQueries& q = faculty();
  const Mission m = plan(q, Pose2d{ 0.0, 0.0, 0.0 }, "office_door");
  EXPECT_EQ(behaviours(m), (Ids{ "follow_corridor", "follow_corridor", "turn_right", "follow_corridor",
                                 "follow_corridor", "turn_left", "enter_door", "stop" }));
  EXPECT_EQ(nodeId(q, m.steps[2].node), "corner");
  EXPECT_EQ(nodeId(q, m.steps[5].node), "t_junction");
  EXPECT_NEAR(m.steps[5].turn, M_PI / 2, 1e-6);
  // L12 hangs over storage_junction: met once, on the step that reaches it.
  EXPECT_EQ(lampIds(q, m.steps[3].lamps), (Ids{ "L10", "L11", "L12" }));
  EXPECT_EQ(lampIds(q, m.steps[4].lamps), (Ids{ "L13", "L14" }));
  EXPECT_EQ(lampIds(q, m.steps[6].lamps), (Ids{ "L15", "L16", "L17" }));
  EXPECT_EQ(m.path.lamps.size(), 17u);
}

TEST(Mission, TJunctionRightToEndCorridor)
{
  const MapQueries& q = faculty();
  // Starting at the corner node (no yaw needed for a start).
  const Mission m = plan(q, Pose2d{ 21.6, 0.0, -M_PI / 2 }, "west_end");
  EXPECT_EQ(behaviours(m), (Ids{ "follow_corridor", "follow_corridor", "turn_right", "follow_corridor", "stop" }));
  EXPECT_EQ(nodeId(q, m.steps[2].node), "t_junction");
  EXPECT_NEAR(m.steps[2].turn, -M_PI / 2, 1e-6);
  EXPECT_EQ(nodeId(q, m.steps[3].node), "west_end");  // end_corridor: followed, not entered
  EXPECT_EQ(lampIds(q, m.steps[3].lamps), (Ids{ "L18", "L19", "L20" }));
  EXPECT_DOUBLE_EQ(m.steps[3].length, 7.2);
}

TEST(Mission, SmallHeadingChangesAreNoTurn)
{
  const MapQueries& q = faculty();
  MissionParams p;
  p.turn_threshold = 2.0;  // larger than the map's right angles
  const MissionPlan plan = planMission(q, Pose2d{ 0.0, 0.0, 0.0 }, "office_door", p);
  ASSERT_TRUE(plan.mission) << plan.error;
  EXPECT_EQ(behaviours(*plan.mission), (Ids{ "follow_corridor", "follow_corridor", "follow_corridor",
                                             "follow_corridor", "enter_door", "stop" }));
}

TEST(Mission, GoalHereIsOnlyStop)
{
  const MapQueries& q = faculty();
  const Mission m = plan(q, Pose2d{ 0.2, -0.1, 1.0 }, "home");
  EXPECT_EQ(behaviours(m), (Ids{ "stop" }));
  EXPECT_EQ(nodeId(q, m.steps[0].node), "home");
  EXPECT_EQ(m.path.nodes.size(), 1u);
  EXPECT_DOUBLE_EQ(m.start.x, 0.2);
}

TEST(Mission, StartOnAnEdgeMeetsOnlyTheLampsAhead)
{
  const MapQueries& q = faculty();
  const Mission m = plan(q, Pose2d{ 5.0, 0.2, 0.0 }, "robotics_lab");
  EXPECT_TRUE(m.path.starts_on_edge);
  EXPECT_EQ(behaviours(m), (Ids{ "follow_corridor", "turn_right", "enter_door", "enter_door", "stop" }));
  EXPECT_NEAR(m.steps[0].length, 7.0, 1e-9);
  EXPECT_EQ(lampIds(q, m.steps[0].lamps), (Ids{ "L03", "L04", "L05" }));
  // Backwards along the same edge to home: the lamps behind, in the order met.
  const Mission back = plan(q, Pose2d{ 5.0, 0.2, M_PI }, "home");
  EXPECT_EQ(behaviours(back), (Ids{ "follow_corridor", "stop" }));
  EXPECT_EQ(lampIds(q, back.steps[0].lamps), (Ids{ "L02", "L01" }));
  EXPECT_NEAR(back.steps[0].length, 5.0, 1e-9);
  EXPECT_FALSE(back.path.edges[0].forward);
}

TEST(Mission, RefusalsNameTheGoal)
{
  const MapQueries& q = faculty();
  const MissionPlan unknown = planMission(q, Pose2d{}, "nowhere");
  EXPECT_FALSE(unknown.mission);
  EXPECT_NE(unknown.error.find("\"nowhere\""), std::string::npos) << unknown.error;
  EXPECT_NE(unknown.error.find("unknown node"), std::string::npos) << unknown.error;
  const MissionPlan no_yaw = planMission(q, Pose2d{}, "corner");
  EXPECT_FALSE(no_yaw.mission);
  EXPECT_NE(no_yaw.error.find("(corner): yaw: missing"), std::string::npos) << no_yaw.error;
}

TEST(Mission, UnreachableAndNoEdges)
{
  TopologicalMap map;
  map.source = "island.yaml";
  map.nodes = { { "a", NodeType::EndCorridor, 0, 0, 0.0, {} },
                { "b", NodeType::EndCorridor, 5, 0, 0.0, {} },
                { "island", NodeType::Room, 0, 9, 1.0, {} } };
  const MapQueries no_edges(map);
  const MissionPlan none = planMission(no_edges, Pose2d{ 2.0, 0.0, 0.0 }, "b");
  EXPECT_FALSE(none.mission);
  EXPECT_NE(none.error.find("goal \"b\""), std::string::npos) << none.error;
  EXPECT_NE(none.error.find("no edge"), std::string::npos) << none.error;
  // At the goal node itself a map without edges is no obstacle.
  EXPECT_TRUE(planMission(no_edges, Pose2d{ 5.0, 0.0, 0.0 }, "b").mission);

  map.edges.push_back(MapEdge{});
  map.edges.back().from = "a";
  map.edges.back().to = "b";
  const MapQueries q(map);
  const MissionPlan cut = planMission(q, Pose2d{ 2.0, 0.0, 0.0 }, "island");
  EXPECT_FALSE(cut.mission);
  EXPECT_NE(cut.error.find("goal \"island\": unreachable from edge a -> b"), std::string::npos) << cut.error;
  const MissionPlan cut_node = planMission(q, Pose2d{ 0.0, 0.0, 0.0 }, "island");
  EXPECT_NE(cut_node.error.find("unreachable from node \"a\""), std::string::npos) << cut_node.error;
  EXPECT_TRUE(planMission(q, Pose2d{ 2.0, 0.0, 0.0 }, "b").mission);
}

TEST(Mission, DistanceToPath)
{
  const MapQueries& q = faculty();
  const Mission m = plan(q, Pose2d{ 5.0, 0.2, 0.0 }, "robotics_lab");
  EXPECT_NEAR(distanceToPath(q, m, 5.0, 0.2), 0.0, 1e-12);        // the start position
  EXPECT_NEAR(distanceToPath(q, m, 8.0, 1.0), 6.2 / std::hypot(7.0, 0.2), 1e-9);  // beside the corridor
  EXPECT_NEAR(distanceToPath(q, m, 13.0, -4.0), 1.0, 1e-9);       // beside the door and room
  EXPECT_NEAR(distanceToPath(q, m, 12.0, -9.0), 3.0, 1e-9);       // beyond the goal
  EXPECT_NEAR(distanceToPath(q, m, 1.0, 0.2), 4.0, 1e-9);         // behind the start
  const Mission here = plan(q, Pose2d{ 0.0, 0.0, 0.0 }, "home");
  EXPECT_NEAR(distanceToPath(q, here, 3.0, 4.0), 5.0, 1e-9);
}
