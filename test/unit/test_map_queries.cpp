// Graph and spatial queries: neighbours, ordered lamps in both directions, nearest edge and
// progress, graph location, camera footprint lamps, the spatial grid against brute force.

#include "ceiling_lamp_nav/map/map_queries.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

using namespace ceiling_lamp_nav;

namespace
{

std::string joined(const std::vector<std::string>& v)
{
  std::string s;
  for (const auto& x : v)
    s += x + "\n";
  return s;
}

//! A T: west(0,0) -- junction(10,0) -- east(20,0), junction -- south(10,-8).
//! Lamps every 2 m on the main line (W1..W4 west leg, J over the junction, E1..E4 east leg),
//! S1..S3 on the south leg; one lamp slightly off-centre to check the lateral offset.
TopologicalMap makeT()
{
  const char* text = R"(
ceiling_height: 3.0
lamp_size: {length: 1.2, width: 0.3}
lamps:
  - {id: W1, x: 2, y: 0, yaw: 1.5708}
  - {id: W2, x: 4, y: 0.3, yaw: 1.5708}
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
edges:
  - {from: west, to: junction, lamps: [W1, W2, W3, W4, J]}
  - {from: junction, to: east, lamps: [J, E1, E2, E3, E4]}
  - {from: south, to: junction, lamps: [S3, S2, S1, J]}
)";
  MapLoadResult r = loadMapFromString(text, "t.yaml");
  if (!r.ok())
    throw std::runtime_error(joined(r.errors));
  return *r.map;
}

std::vector<std::string> ids(const MapQueries& q, const std::vector<int>& lamps)
{
  std::vector<std::string> out;
  for (int i : lamps)
    out.push_back(q.map().lamps[i].id);
  return out;
}

}  // namespace

TEST(MapQueries, Neighbours)
{
  const MapQueries q(makeT());
  const int j = q.map().nodeIndex("junction");
  const auto& n = q.neighbours(j);
  ASSERT_EQ(n.size(), 3u);
  EXPECT_EQ(q.neighbourIds("junction"), std::vector<std::string>({ "west", "east", "south" }));
  EXPECT_EQ(q.neighbourIds("west"), std::vector<std::string>({ "junction" }));
  EXPECT_TRUE(q.neighbourIds("island").empty());
  EXPECT_TRUE(q.neighbourIds("no_such_node").empty());
  EXPECT_TRUE(q.neighbours(-1).empty());
  EXPECT_TRUE(q.neighbours(99).empty());
  // Directed away from the queried node: junction -> west is edge 0 backward.
  EXPECT_EQ(n[0].edge.edge, 0);
  EXPECT_FALSE(n[0].edge.forward);
  EXPECT_NEAR(n[0].length, 10.0, 1e-12);
  EXPECT_EQ(q.startNode(n[0].edge), j);
  EXPECT_EQ(q.endNode(n[0].edge), q.map().nodeIndex("west"));
  EXPECT_EQ(n[2].edge.edge, 2);
  EXPECT_FALSE(n[2].edge.forward);
  const auto e = q.edgeBetween(q.map().nodeIndex("south"), j);
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->edge, 2);
  EXPECT_TRUE(e->forward);
  EXPECT_FALSE(q.edgeBetween(q.map().nodeIndex("west"), q.map().nodeIndex("east")).has_value());
  EXPECT_NEAR(q.heading({ 2, true }), M_PI / 2, 1e-12);
  EXPECT_NEAR(std::abs(q.heading({ 0, false })), M_PI, 1e-12);
}

TEST(MapQueries, LampsAlongEdgeBothDirections)
{
  const MapQueries q(makeT());
  const auto fwd = q.lampsAlongEdge({ 0, true });
  ASSERT_EQ(fwd.size(), 5u);
  std::vector<std::string> f;
  for (const auto& l : fwd)
    f.push_back(q.map().lamps[l.lamp].id);
  EXPECT_EQ(f, std::vector<std::string>({ "W1", "W2", "W3", "W4", "J" }));
  EXPECT_NEAR(fwd[0].progress, 2.0, 1e-12);
  EXPECT_NEAR(fwd[4].progress, 10.0, 1e-12);
  EXPECT_NEAR(fwd[1].lateral, 0.3, 1e-12);  // W2 is 0.3 m to the left going east

  const auto back = q.lampsAlongEdge({ 0, false });
  ASSERT_EQ(back.size(), 5u);
  std::vector<std::string> b;
  for (const auto& l : back)
    b.push_back(q.map().lamps[l.lamp].id);
  EXPECT_EQ(b, std::vector<std::string>({ "J", "W4", "W3", "W2", "W1" }));
  EXPECT_NEAR(back[0].progress, 0.0, 1e-12);
  EXPECT_NEAR(back[4].progress, 8.0, 1e-12);
  EXPECT_NEAR(back[3].lateral, -0.3, 1e-12);  // and to the right going west
  for (std::size_t k = 1; k < back.size(); ++k)
    EXPECT_GT(back[k].progress, back[k - 1].progress);
  EXPECT_TRUE(q.lampsAlongEdge({ 7, true }).empty());
}

TEST(MapQueries, NearestEdgeAndProgress)
{
  const MapQueries q(makeT());
  {
    const auto p = q.nearestEdge(3.0, 0.4);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->edge, 0);
    EXPECT_NEAR(p->progress, 3.0, 1e-12);
    EXPECT_NEAR(p->lateral, 0.4, 1e-12);
    EXPECT_NEAR(p->distance, 0.4, 1e-12);
  }
  {
    const auto p = q.nearestEdge(10.3, -5.0);  // on the south leg, edge written south -> junction
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->edge, 2);
    EXPECT_NEAR(p->progress, 3.0, 1e-12);
    EXPECT_NEAR(p->lateral, -0.3, 1e-12);  // going north, +x is to the right
    EXPECT_NEAR(p->distance, 0.3, 1e-12);
  }
  {
    const auto p = q.nearestEdge(25.0, 1.0);  // beyond the east end: clamped
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->edge, 1);
    EXPECT_NEAR(p->progress, 10.0, 1e-12);
    EXPECT_NEAR(p->distance, std::hypot(5.0, 1.0), 1e-12);
  }
  const auto pe = q.projectOnEdge(1, 15.0, -2.0);
  EXPECT_NEAR(pe.progress, 5.0, 1e-12);
  EXPECT_NEAR(pe.lateral, -2.0, 1e-12);
  EXPECT_FALSE(std::isfinite(q.projectOnEdge(42, 0, 0).distance));

  TopologicalMap empty;
  const MapQueries qe(empty);
  EXPECT_FALSE(qe.nearestEdge(0, 0).has_value());
  EXPECT_EQ(qe.locate(0, 0).edge, -1);
  EXPECT_EQ(qe.nearestLamp(0, 0), -1);
}

TEST(MapQueries, LocateGivesGraphPosition)
{
  const MapQueries q(makeT());
  const GraphLocation between = q.locate(14.2, 0.1);
  EXPECT_EQ(between.node, "");
  EXPECT_EQ(between.edge_from, "junction");
  EXPECT_EQ(between.edge_to, "east");
  EXPECT_NEAR(between.progress, 4.2, 1e-12);
  const GraphLocation near_junction = q.locate(10.2, 0.1, 0.5);
  EXPECT_EQ(near_junction.node, "junction");
  EXPECT_EQ(near_junction.edge_from, "junction");
  EXPECT_EQ(near_junction.edge_to, "east");
  EXPECT_NEAR(near_junction.progress, 0.2, 1e-12);
  EXPECT_NEAR(near_junction.distance, 0.1, 1e-12);
  EXPECT_EQ(q.locate(10.2, 0.1, 0.1).node, "");
  const GraphLocation at = q.locate(10.0, 0.0);
  EXPECT_EQ(at.node, "junction");
  EXPECT_EQ(at.edge_from, "west");  // ties between the three edges go to the lowest index
  EXPECT_NEAR(at.progress, 10.0, 1e-12);
}

TEST(MapQueries, FootprintCircleAndRectangle)
{
  const MapQueries q(makeT());
  // Circle of 2.5 m around (10, -1): J (1.0), S1 (1.0), W4 and E1 (2.24), S2 (3.0 out)
  EXPECT_EQ(ids(q, q.lampsInFootprint(10.0, -1.0, 2.5)), std::vector<std::string>({ "J", "S1", "W4", "E1" }));
  // The nearest first, ties by index.
  const auto near = q.lampsNear(10.0, -1.0, 2.5);
  ASSERT_EQ(near.size(), 4u);
  EXPECT_EQ(q.map().lamps[near[0]].id, "J");
  // Rectangle 5.2 m along x by 1 m across, centred at (4.5, 0): W1 (2, 0), W2 (4, 0.3) and
  // W3 (6, 0) inside, W4 at x = 8 outside.
  EXPECT_EQ(ids(q, q.lampsInFootprint(4.5, 0.0, 2.6, 0.5, 0.0)), std::vector<std::string>({ "W2", "W3", "W1" }));
  // The same rectangle turned by 90 degrees sees only what lies within 0.5 m in x.
  EXPECT_EQ(ids(q, q.lampsInFootprint(4.0, 0.0, 3.1, 0.5, M_PI / 2)), std::vector<std::string>({ "W2" }));
  // Turned over the south leg: long side along y.
  EXPECT_EQ(ids(q, q.lampsInFootprint(10.0, -4.0, 2.2, 0.4, M_PI / 2)),
            std::vector<std::string>({ "S2", "S1", "S3" }));
  EXPECT_TRUE(q.lampsInFootprint(30.0, 30.0, 5.0).empty());
  EXPECT_TRUE(q.lampsInFootprint(0, 0, -1.0).empty());
  EXPECT_TRUE(q.lampsInFootprint(0, 0, 1.0, 1.0, NAN).empty());
}

TEST(MapQueries, DoorsAlongDirectedEdge)
{
  TopologicalMap m;
  m.nodes = { MapNode{ "a", NodeType::Corridor, 0, 0, std::nullopt, {} },
              MapNode{ "b", NodeType::Corridor, 10, 0, std::nullopt, {} },
              MapNode{ "d1", NodeType::Door, 3, 1, std::nullopt, {} },
              MapNode{ "d2", NodeType::Door, 6, 1, std::nullopt, {} },
              MapNode{ "d3", NodeType::Door, 5, -1, std::nullopt, {} } };
  m.edges.resize(1);
  m.edges[0].from = "a";
  m.edges[0].to = "b";
  const MapQueries q(m);
  std::vector<std::string> left, right;
  q.doorsAlongEdge({ 0, true }, left, right);
  EXPECT_EQ(left, std::vector<std::string>({ "d1", "d2" }));
  EXPECT_EQ(right, std::vector<std::string>({ "d3" }));
  q.doorsAlongEdge({ 0, false }, left, right);
  EXPECT_EQ(left, std::vector<std::string>({ "d3" }));
  EXPECT_EQ(right, std::vector<std::string>({ "d2", "d1" }));
}

TEST(MapQueries, GridMatchesBruteForceOnALargeMap)
{
  // 600 lamps scattered over 100 m x 60 m; the grid must return exactly the brute-force set.
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(-50.0, 50.0), uy(-30.0, 30.0), ur(0.0, 7.0);
  TopologicalMap m;
  for (int i = 0; i < 600; ++i)
    m.lamps.push_back(MapLamp{ "L" + std::to_string(i), ux(rng), uy(rng), 2.9, 0.0, 1.2, 0.3, {} });
  for (double cell : { 0.7, 2.0, 9.0 })
  {
    const MapQueries q(m, cell);
    for (int t = 0; t < 300; ++t)
    {
      const double x = ux(rng) * 1.2, y = uy(rng) * 1.2, r = ur(rng);
      std::vector<int> brute;
      for (int i = 0; i < 600; ++i)
        if (std::hypot(m.lamps[i].x - x, m.lamps[i].y - y) <= r)
          brute.push_back(i);
      std::vector<int> got = q.lampsNear(x, y, r);
      for (std::size_t k = 1; k < got.size(); ++k)
        ASSERT_LE(std::hypot(m.lamps[got[k - 1]].x - x, m.lamps[got[k - 1]].y - y),
                  std::hypot(m.lamps[got[k]].x - x, m.lamps[got[k]].y - y));
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, brute) << "cell " << cell << " query " << t;
      // nearestLamp agrees with the brute-force minimum
      int best = 0;
      for (int i = 1; i < 600; ++i)
        if (std::hypot(m.lamps[i].x - x, m.lamps[i].y - y) < std::hypot(m.lamps[best].x - x, m.lamps[best].y - y))
          best = i;
      ASSERT_EQ(q.nearestLamp(x, y), best);
    }
    // A radius far larger than the map falls back to the scan and still finds every lamp.
    EXPECT_EQ(q.lampsNear(0.0, 0.0, 1e6).size(), 600u);
    EXPECT_EQ(q.nearestLamp(1e5, -1e5) >= 0, true);
  }
  EXPECT_THROW(MapQueries(m, 0.0), std::invalid_argument);
}

TEST(MapQueries, MapBuiltInCodeGetsDerivedFields)
{
  TopologicalMap m;
  m.lamps = { MapLamp{ "A", 5, 0, 3, 0, 1, 1, {} } };
  m.nodes = { MapNode{ "a", NodeType::Corridor, 0, 0, std::nullopt, {} },
              MapNode{ "b", NodeType::Corridor, 10, 0, std::nullopt, {} } };
  m.edges.resize(1);
  m.edges[0].from = "a";
  m.edges[0].to = "b";
  m.edges[0].lamps = { "A" };
  const MapQueries q(m);  // no computeDerived called by the caller
  EXPECT_NEAR(q.map().edges[0].length, 10.0, 1e-12);
  const auto l = q.lampsAlongEdge({ 0, false });
  ASSERT_EQ(l.size(), 1u);
  EXPECT_NEAR(l[0].progress, 5.0, 1e-12);
}
