// rviz markers of the map: what is drawn, where, highlighted lamps, stable namespaces and ids.

#include "ceiling_lamp_nav/ros/map_markers.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

using namespace ceiling_lamp_nav;
using visualization_msgs::Marker;

namespace
{

TopologicalMap loadL()
{
  MapLoadResult r = loadMap(std::string(CLN_SOURCE_DIR) + "/maps/l_corridor.yaml");
  EXPECT_TRUE(r.ok());
  return r.ok() ? *r.map : TopologicalMap();
}

std::map<std::pair<std::string, int>, Marker> byKey(const visualization_msgs::MarkerArray& a)
{
  std::map<std::pair<std::string, int>, Marker> m;
  for (const auto& mk : a.markers)
    m[{ mk.ns, mk.id }] = mk;
  return m;
}

}  // namespace

TEST(MapMarkers, LampsNodesEdgesAndLabels)
{
  const TopologicalMap map = loadL();
  ASSERT_EQ(map.lamps.size(), 9u);
  const auto a = buildMapMarkers(map);
  const auto m = byKey(a);
  EXPECT_EQ(m.size(), a.markers.size()) << "namespace + id must be unique";
  // 9 lamps + 9 lamp labels + 3 nodes + 2 yaw arrows (start, end) + 3 node labels + 1 edge list
  EXPECT_EQ(a.markers.size(), 9u + 9u + 3u + 2u + 3u + 1u);
  for (const auto& mk : a.markers)
  {
    EXPECT_EQ(mk.header.frame_id, "map");
    EXPECT_EQ(mk.action, Marker::ADD);
  }
  const Marker& l1 = m.at({ "lamps", 0 });
  EXPECT_EQ(l1.type, Marker::CUBE);
  EXPECT_DOUBLE_EQ(l1.pose.position.x, 2.4);
  EXPECT_DOUBLE_EQ(l1.pose.position.z, 2.9);  // at ceiling height
  EXPECT_DOUBLE_EQ(l1.scale.x, 1.2);
  EXPECT_DOUBLE_EQ(l1.scale.y, 0.3);
  EXPECT_LT(l1.scale.z, 0.1);  // flat
  EXPECT_NEAR(2.0 * std::atan2(l1.pose.orientation.z, l1.pose.orientation.w), 1.5707963, 1e-6);
  EXPECT_EQ(m.at({ "lamp_labels", 0 }).text, "L01");
  EXPECT_LT(m.at({ "lamp_labels", 0 }).pose.position.z, 2.9);
  EXPECT_EQ(m.at({ "nodes", 1 }).type, Marker::SPHERE);
  EXPECT_EQ(m.at({ "node_labels", 1 }).text, "corner (corner)");
  EXPECT_EQ(m.count({ "node_yaws", 1 }), 0u);  // the corner has no yaw
  EXPECT_EQ(m.at({ "node_yaws", 2 }).type, Marker::ARROW);
  const Marker& edges = m.at({ "edges", 0 });
  EXPECT_EQ(edges.type, Marker::LINE_LIST);
  ASSERT_EQ(edges.points.size(), 4u);
  EXPECT_DOUBLE_EQ(edges.points[1].x, 12.0);
  EXPECT_DOUBLE_EQ(edges.points[3].y, 9.6);
  // Node colours by type differ.
  const auto c0 = m.at({ "nodes", 0 }).color, c1 = m.at({ "nodes", 1 }).color, c2 = m.at({ "nodes", 2 }).color;
  EXPECT_FALSE(c0.r == c1.r && c0.g == c1.g && c0.b == c1.b);
  EXPECT_FALSE(c1.r == c2.r && c1.g == c2.g && c1.b == c2.b);
}

TEST(MapMarkers, HighlightKeepsIdsAndChangesColour)
{
  const TopologicalMap map = loadL();
  const auto plain = buildMapMarkers(map);
  const auto lit = buildMapMarkers(map, { "L03", "L05" });
  ASSERT_EQ(plain.markers.size(), lit.markers.size());
  for (std::size_t i = 0; i < plain.markers.size(); ++i)
  {
    EXPECT_EQ(plain.markers[i].ns, lit.markers[i].ns);
    EXPECT_EQ(plain.markers[i].id, lit.markers[i].id);
  }
  const auto p = byKey(plain), l = byKey(lit);
  const auto green = l.at({ "lamps", 2 }).color;
  EXPECT_GT(green.g, 0.9f);
  EXPECT_LT(green.r, 0.5f);
  EXPECT_LT(p.at({ "lamps", 2 }).color.b, green.g);
  EXPECT_EQ(l.at({ "lamps", 4 }).color.r, green.r);
  EXPECT_EQ(l.at({ "lamps", 0 }).color.r, p.at({ "lamps", 0 }).color.r);  // not observed: unchanged
  EXPECT_GT(p.at({ "lamps", 2 }).color.r, 0.9f);                             // yellow-white
}

TEST(MapMarkers, Options)
{
  const TopologicalMap map = loadL();
  MapMarkerOptions o;
  o.frame_id = "world";
  o.labels = false;
  o.lamp_edge_links = true;
  o.delete_all_first = true;
  const auto a = buildMapMarkers(map, {}, o);
  ASSERT_FALSE(a.markers.empty());
  EXPECT_EQ(a.markers.front().action, Marker::DELETEALL);
  const auto m = byKey(a);
  EXPECT_EQ(m.count({ "lamp_labels", 0 }), 0u);
  EXPECT_EQ(m.count({ "node_labels", 0 }), 0u);
  // 5 + 5 lamp memberships (the corner lamp on both legs) -> 10 links of 2 points
  EXPECT_EQ(m.at({ "edge_lamps", 0 }).points.size(), 20u);
  EXPECT_EQ(m.at({ "lamps", 0 }).header.frame_id, "world");

  TopologicalMap empty;
  const auto e = buildMapMarkers(empty);
  ASSERT_EQ(e.markers.size(), 1u);
  EXPECT_EQ(e.markers[0].ns, "edges");
  EXPECT_EQ(e.markers[0].action, Marker::DELETE);
}
