// Shortest paths on the graph and the lamp sequence met along them (paper section IV).

#include "ceiling_lamp_nav/map/map_queries.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

using namespace ceiling_lamp_nav;

namespace
{

MapQueries load(const std::string& text)
{
  MapLoadResult r = loadMapFromString(text, "p.yaml");
  if (!r.ok())
  {
    std::string all;
    for (const auto& e : r.errors)
      all += e + "\n";
    throw std::runtime_error(all);
  }
  return MapQueries(*r.map);
}

//! west(0,0) -- junction(10,0) -- east(20,0); south(10,-8) -- junction; an unreachable island.
const char* const kT = R"(
ceiling_height: 3.0
lamp_size: {length: 1.2, width: 0.3}
lamps:
  - {id: W1, x: 2, y: 0, yaw: 1.5708}
  - {id: W2, x: 4, y: 0, yaw: 1.5708}
  - {id: W3, x: 6, y: 0, yaw: 1.5708}
  - {id: W4, x: 8, y: 0, yaw: 1.5708}
  - {id: J, x: 10, y: 0, yaw: 1.5708}
  - {id: E1, x: 12, y: 0, yaw: 1.5708}
  - {id: E2, x: 14, y: 0, yaw: 1.5708}
  - {id: E3, x: 16, y: 0, yaw: 1.5708}
  - {id: E4, x: 18, y: 0, yaw: 1.5708}
  - {id: S1, x: 10, y: -2, yaw: 0}
  - {id: S2, x: 10, y: -4, yaw: 0}
  - {id: S3, x: 10, y: -6, yaw: 0}
nodes:
  - {id: west, type: end_corridor, x: 0, y: 0, yaw: 0}
  - {id: junction, type: t_junction, x: 10, y: 0}
  - {id: east, type: door, x: 20, y: 0, yaw: 0}
  - {id: south, type: room, x: 10, y: -8, yaw: -1.5708}
  - {id: island, type: room, x: 50, y: 50}
  - {id: island2, type: room, x: 52, y: 50}
edges:
  - {from: west, to: junction, lamps: [W1, W2, W3, W4, J]}
  - {from: junction, to: east, lamps: [J, E1, E2, E3, E4]}
  - {from: south, to: junction, lamps: [S3, S2, S1, J]}
  - {from: island, to: island2}
)";

using Ids = std::vector<std::string>;

}  // namespace

TEST(MapPlanner, StraightThroughAJunctionListsTheSharedLampOnce)
{
  const MapQueries q = load(kT);
  const auto p = q.shortestPath("west", "east");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(q.nodeIds(*p), Ids({ "west", "junction", "east" }));
  ASSERT_EQ(p->edges.size(), 2u);
  EXPECT_EQ(p->edges[0], (DirectedEdge{ 0, true }));
  EXPECT_EQ(p->edges[1], (DirectedEdge{ 1, true }));
  EXPECT_EQ(q.lampIds(*p), Ids({ "W1", "W2", "W3", "W4", "J", "E1", "E2", "E3", "E4" }));
  EXPECT_NEAR(p->length, 20.0, 1e-12);
  ASSERT_EQ(p->turns.size(), 1u);
  EXPECT_NEAR(p->turns[0], 0.0, 1e-12);
  EXPECT_FALSE(p->starts_on_edge);
}

TEST(MapPlanner, TurnsAndReversedEdges)
{
  const MapQueries q = load(kT);
  const auto p = q.shortestPath("west", "south");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(q.nodeIds(*p), Ids({ "west", "junction", "south" }));
  EXPECT_EQ(p->edges[1], (DirectedEdge{ 2, false }));  // written south -> junction, travelled backwards
  EXPECT_EQ(q.lampIds(*p), Ids({ "W1", "W2", "W3", "W4", "J", "S1", "S2", "S3" }));
  ASSERT_EQ(p->turns.size(), 1u);
  EXPECT_NEAR(p->turns[0], -M_PI / 2, 1e-9);  // right turn
  const auto back = q.shortestPath("south", "west");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(q.lampIds(*back), Ids({ "S3", "S2", "S1", "J", "W4", "W3", "W2", "W1" }));
  EXPECT_NEAR(back->turns[0], M_PI / 2, 1e-9);  // left turn
  EXPECT_NEAR(back->length, 18.0, 1e-12);
}

TEST(MapPlanner, TrivialUnreachableAndInvalid)
{
  const MapQueries q = load(kT);
  const auto same = q.shortestPath("junction", "junction");
  ASSERT_TRUE(same.has_value());
  EXPECT_EQ(q.nodeIds(*same), Ids({ "junction" }));
  EXPECT_TRUE(same->edges.empty());
  EXPECT_TRUE(same->lamps.empty());
  EXPECT_TRUE(same->turns.empty());
  EXPECT_DOUBLE_EQ(same->length, 0.0);
  EXPECT_FALSE(q.shortestPath("west", "island").has_value());
  EXPECT_TRUE(q.shortestPath("island", "island2").has_value());
  EXPECT_FALSE(q.shortestPath("west", "nowhere").has_value());
  EXPECT_FALSE(q.shortestPath(-1, 0).has_value());
  EXPECT_FALSE(q.shortestPath(0, 99).has_value());
  EXPECT_FALSE(q.shortestPath(99, 1.0, 0).has_value());
  EXPECT_FALSE(q.shortestPath(0, NAN, 0).has_value());
}

TEST(MapPlanner, FromAnEdgePositionOnlyLampsAhead)
{
  const MapQueries q = load(kT);
  // Robot at x = 14 on junction -> east, going to west: back through the junction.
  const auto p = q.shortestPath(1, 4.0, q.map().nodeIndex("west"));
  ASSERT_TRUE(p.has_value());
  EXPECT_TRUE(p->starts_on_edge);
  EXPECT_EQ(q.nodeIds(*p), Ids({ "junction", "west" }));
  ASSERT_EQ(p->edges.size(), 2u);
  EXPECT_EQ(p->edges[0], (DirectedEdge{ 1, false }));
  EXPECT_NEAR(p->start_progress, 6.0, 1e-12);  // 6 m from east, in the travel direction
  EXPECT_EQ(q.lampIds(*p), Ids({ "E2", "E1", "J", "W4", "W3", "W2", "W1" }));
  EXPECT_NEAR(p->length, 14.0, 1e-12);
  ASSERT_EQ(p->turns.size(), 1u);
  EXPECT_NEAR(p->turns[0], 0.0, 1e-9);

  // To the end of its own edge.
  const auto e = q.shortestPath(0, 3.0, q.map().nodeIndex("junction"));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(q.nodeIds(*e), Ids({ "junction" }));
  EXPECT_EQ(e->edges.size(), 1u);
  EXPECT_EQ(q.lampIds(*e), Ids({ "W2", "W3", "W4", "J" }));
  EXPECT_NEAR(e->length, 7.0, 1e-12);
  EXPECT_TRUE(e->turns.empty());

  // Progress beyond the edge is clamped.
  const auto c = q.shortestPath(0, 25.0, q.map().nodeIndex("west"));
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->length, 10.0, 1e-12);
}

TEST(MapPlanner, PrefersShorterDistanceOverFewerHops)
{
  const MapQueries q = load(R"(
lamps: []
nodes:
  - {id: a, type: corridor, x: 0, y: 0}
  - {id: b, type: corner, x: 10, y: 0}
  - {id: c, type: corridor, x: 10, y: 10}
  - {id: d, type: corridor, x: 1, y: 5}
  - {id: e, type: corridor, x: 6, y: 8}
edges:
  - {from: a, to: b}
  - {from: b, to: c}
  - {from: a, to: d}
  - {from: d, to: e}
  - {from: e, to: c}
)");
  const auto p = q.shortestPath("a", "c");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(q.nodeIds(*p), Ids({ "a", "d", "e", "c" }));
  EXPECT_NEAR(p->length, std::hypot(1, 5) + std::hypot(5, 3) + std::hypot(4, 2), 1e-12);
}

TEST(MapPlanner, FacultyHomeToLabCountsFiveLampsThenTurnsRight)
{
  const MapLoadResult r = loadMap(std::string(CLN_SOURCE_DIR) + "/maps/faculty.yaml");
  ASSERT_TRUE(r.ok());
  const MapQueries q(*r.map);
  const auto p = q.shortestPath("home", "robotics_lab");
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(q.nodeIds(*p), Ids({ "home", "lab_junction", "lab_door", "robotics_lab" }));
  const Ids lamps = q.lampIds(*p);
  ASSERT_GE(lamps.size(), 5u);
  EXPECT_EQ(Ids(lamps.begin(), lamps.begin() + 5), Ids({ "L01", "L02", "L03", "L04", "L05" }));
  ASSERT_GE(p->turns.size(), 1u);
  EXPECT_NEAR(p->turns[0], -M_PI / 2, 1e-6);  // the right turn into the lab after the 5th lamp
  // The door is on the right of the first corridor.
  std::vector<std::string> left, right;
  q.doorsAlongEdge(p->edges[0], left, right);
  EXPECT_EQ(right, Ids({ "lab_door" }));

  const auto o = q.shortestPath("home", "office_door");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(q.nodeIds(*o), Ids({ "home", "lab_junction", "corner", "storage_junction", "t_junction", "office_door" }));
  EXPECT_EQ(q.lampIds(*o), Ids({ "L01", "L02", "L03", "L04", "L05", "L06", "L07", "L08", "L09", "L10", "L11", "L12",
                                 "L13", "L14", "L15", "L16", "L17" }));
  ASSERT_EQ(o->turns.size(), 4u);
  EXPECT_NEAR(o->turns[1], -M_PI / 2, 1e-6);  // right at the corner
  EXPECT_NEAR(o->turns[3], M_PI / 2, 1e-6);   // left at the T-junction
}
