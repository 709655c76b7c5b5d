// rviz markers of the topological map (see map_markers.h for the namespace / id scheme).

#include "ceiling_lamp_nav/ros/map_markers.h"

#include <algorithm>
#include <cmath>

namespace ceiling_lamp_nav
{

namespace
{

std_msgs::ColorRGBA rgba(float r, float g, float b, float a)
{
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Quaternion yawQuaternion(double yaw)
{
  geometry_msgs::Quaternion q;
  q.x = 0.0;
  q.y = 0.0;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

geometry_msgs::Point point(double x, double y, double z)
{
  geometry_msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

// Starts the markers of one array: same frame and stamp, shown forever (the topic is latched).
struct MarkerMaker
{
  std::string frame;
  ros::Time stamp;

  visualization_msgs::Marker operator()(const char* ns, int id, int type) const
  {
    visualization_msgs::Marker m;
    m.header.frame_id = frame;
    m.header.stamp = stamp;
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.lifetime = ros::Duration(0.0);  // forever: the topic is latched
    m.frame_locked = false;
    return m;
  }
};

// `lamps` and `lamp_labels`.
void addLampMarkers(const TopologicalMap& map, const std::set<std::string>& highlighted,
                    const MapMarkerOptions& options, const MarkerMaker& base, visualization_msgs::MarkerArray& array)
{
  const auto lamp_colour = rgba(1.0f, 1.0f, 0.75f, 0.9f);  // warm white
  const auto seen_colour = rgba(0.1f, 1.0f, 0.1f, 1.0f);   // bright green
  for (std::size_t i = 0; i < map.lamps.size(); ++i)
  {
    const MapLamp& l = map.lamps[i];
    const bool seen = highlighted.count(l.id) > 0;
    visualization_msgs::Marker m = base("lamps", static_cast<int>(i), visualization_msgs::Marker::CUBE);
    m.pose.position = point(l.x, l.y, l.z);
    m.pose.orientation = yawQuaternion(l.yaw);
    m.scale.x = l.length;
    m.scale.y = l.width;
    m.scale.z = options.lamp_thickness;
    m.color = seen ? seen_colour : lamp_colour;
    array.markers.push_back(m);
    if (options.labels)
    {
      // Just below the lamp, so it reads from a view looking up or down.
      visualization_msgs::Marker t = base("lamp_labels", static_cast<int>(i),
                                          visualization_msgs::Marker::TEXT_VIEW_FACING);
      t.pose.position = point(l.x, l.y, l.z - 0.1 - options.text_height);
      t.scale.z = options.text_height;
      t.color = seen ? seen_colour : rgba(1.0f, 1.0f, 1.0f, 0.9f);
      t.text = l.id;
      array.markers.push_back(t);
    }
  }
}

// `nodes`, `node_yaws` and `node_labels`.
void addNodeMarkers(const TopologicalMap& map, const MapMarkerOptions& options, const MarkerMaker& base,
                    visualization_msgs::MarkerArray& array)
{
  for (std::size_t i = 0; i < map.nodes.size(); ++i)
  {
    const MapNode& n = map.nodes[i];
    visualization_msgs::Marker m = base("nodes", static_cast<int>(i), visualization_msgs::Marker::SPHERE);
    m.pose.position = point(n.x, n.y, options.node_z);
    m.scale.x = m.scale.y = m.scale.z = options.node_diameter;
    m.color = nodeTypeColour(n.type);
    array.markers.push_back(m);
    if (n.yaw)
    {
      visualization_msgs::Marker a = base("node_yaws", static_cast<int>(i), visualization_msgs::Marker::ARROW);
      a.pose.position = point(n.x, n.y, options.node_z);
      a.pose.orientation = yawQuaternion(*n.yaw);
      a.scale.x = 2.0 * options.node_diameter;  // arrow length
      a.scale.y = 0.25 * options.node_diameter;
      a.scale.z = 0.25 * options.node_diameter;
      a.color = nodeTypeColour(n.type);
      array.markers.push_back(a);
    }
    if (options.labels)
    {
      visualization_msgs::Marker t = base("node_labels", static_cast<int>(i),
                                          visualization_msgs::Marker::TEXT_VIEW_FACING);
      t.pose.position = point(n.x, n.y, options.node_z + options.node_diameter + options.text_height);
      t.scale.z = options.text_height;
      t.color = rgba(1.0f, 1.0f, 1.0f, 1.0f);
      t.text = n.id + " (" + toString(n.type) + ")";
      array.markers.push_back(t);
    }
  }
}

// `edges` and (with options.lamp_edge_links) `edge_lamps`.
void addEdgeMarkers(const TopologicalMap& map, const MapMarkerOptions& options, const MarkerMaker& base,
                    visualization_msgs::MarkerArray& array)
{
  visualization_msgs::Marker edges = base("edges", 0, visualization_msgs::Marker::LINE_LIST);
  edges.scale.x = options.edge_width;
  edges.color = rgba(0.85f, 0.85f, 0.85f, 0.8f);
  visualization_msgs::Marker links = base("edge_lamps", 0, visualization_msgs::Marker::LINE_LIST);
  links.scale.x = 0.5 * options.edge_width;
  links.color = rgba(1.0f, 1.0f, 0.6f, 0.4f);
  for (const MapEdge& e : map.edges)
  {
    const MapNode* a = map.node(e.from);
    const MapNode* b = map.node(e.to);
    if (!a || !b)
      continue;
    edges.points.push_back(point(a->x, a->y, options.node_z));
    edges.points.push_back(point(b->x, b->y, options.node_z));
    if (!options.lamp_edge_links || e.lamp_progress.size() != e.lamps.size())
      continue;
    const double len = e.length;
    for (std::size_t k = 0; k < e.lamps.size(); ++k)
    {
      const MapLamp* l = map.lamp(e.lamps[k]);
      if (!l || len <= 0.0)
        continue;
      const double s = std::clamp(e.lamp_progress[k], 0.0, len) / len;
      links.points.push_back(point(l->x, l->y, l->z));
      links.points.push_back(point(a->x + s * (b->x - a->x), a->y + s * (b->y - a->y), options.node_z));
    }
  }
  // A LINE_LIST needs points, rviz complains about an empty one; an empty map still gets the
  // marker (as DELETE) so a previous map's edges disappear.
  if (edges.points.empty())
    edges.action = visualization_msgs::Marker::DELETE;
  array.markers.push_back(edges);
  if (options.lamp_edge_links)
  {
    if (links.points.empty())
      links.action = visualization_msgs::Marker::DELETE;
    array.markers.push_back(links);
  }
}

}  // namespace

std_msgs::ColorRGBA nodeTypeColour(NodeType t)
{
  switch (t)
  {
    case NodeType::Corridor:
      return rgba(0.3f, 0.6f, 1.0f, 1.0f);  // blue
    case NodeType::TJunction:
      return rgba(0.7f, 0.3f, 1.0f, 1.0f);  // purple
    case NodeType::Corner:
      return rgba(1.0f, 0.55f, 0.0f, 1.0f);  // orange
    case NodeType::EndCorridor:
      return rgba(0.6f, 0.6f, 0.6f, 1.0f);  // grey
    case NodeType::Door:
      return rgba(0.9f, 0.1f, 0.1f, 1.0f);  // red
    case NodeType::Room:
      return rgba(0.1f, 0.8f, 0.8f, 1.0f);  // cyan
  }
  return rgba(1.0f, 1.0f, 1.0f, 1.0f);
}

visualization_msgs::MarkerArray buildMapMarkers(const TopologicalMap& map, const std::set<std::string>& highlighted,
                                                const MapMarkerOptions& options)
{
  visualization_msgs::MarkerArray array;
  const MarkerMaker base{ options.frame_id.empty() ? map.frame_id : options.frame_id, options.stamp };

  std::size_t expected = map.lamps.size() * 2 + map.nodes.size() * 3 + 3;
  array.markers.reserve(expected);
  if (options.delete_all_first)
  {
    visualization_msgs::Marker m = base("", 0, visualization_msgs::Marker::CUBE);
    m.action = visualization_msgs::Marker::DELETEALL;
    array.markers.push_back(m);
  }
  addLampMarkers(map, highlighted, options, base, array);
  addNodeMarkers(map, options, base, array);
  addEdgeMarkers(map, options, base, array);
  return array;
}

}  // namespace ceiling_lamp_nav
