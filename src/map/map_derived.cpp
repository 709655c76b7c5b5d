// Derived metric tags of the augmented map (paper section I: corridor length, number of lamps,
// lamp spacing, doors left and right) and id lookups.

#include "ceiling_lamp_nav/map/topological_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

namespace ceiling_lamp_nav
{

namespace
{

template <typename T>
int findIndex(const std::vector<T>& items, const std::unordered_map<std::string, int>& index,
              const std::string& id)
{
  const auto it = index.find(id);
  if (it != index.end() && it->second >= 0 && it->second < static_cast<int>(items.size()) &&
      items[it->second].id == id)
    return it->second;
  // Not indexed (map built in code) or index stale: a scan is always right.
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].id == id)
      return static_cast<int>(i);
  return -1;
}

std::string metres(double v)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f m", v);
  return buf;
}

// The from -> to segment of an edge.
struct EdgeSegment
{
  const MapNode& from;
  double length;    // (m)
  double ux, uy;    // unit direction; (1, 0) for a degenerate edge, which has none
  bool degenerate;  // length 0
};

// Progress and lateral offset of every lamp listed on `edge`, their mean spacing, and warnings
// (prefixed with `at`) for lamps listed twice, far from the edge or out of order.
void tagEdgeLamps(const TopologicalMap& map, const EdgeSegment& seg, MapEdge& edge, const std::string& at,
                  std::vector<std::string>& warnings)
{
  const MapNode& na = seg.from;
  const double ux = seg.ux, uy = seg.uy;
  const bool degenerate = seg.degenerate;
  std::set<std::string> listed;
  double spacing_sum = 0.0;
  int spacing_n = 0;
  for (std::size_t k = 0; k < edge.lamps.size(); ++k)
  {
    const MapLamp* lamp = map.lamp(edge.lamps[k]);
    if (!lamp)
      continue;
    const std::string key = "lamps[" + std::to_string(k) + "]";
    if (!listed.insert(lamp->id).second)
      warnings.push_back(at + ": " + key + ": lamp \"" + lamp->id + "\" is listed more than once on this edge");
    const double px = lamp->x - na.x, py = lamp->y - na.y;
    const double progress = degenerate ? 0.0 : px * ux + py * uy;
    const double lateral = degenerate ? std::hypot(px, py) : ux * py - uy * px;
    edge.lamp_progress[k] = progress;
    edge.lamp_lateral[k] = lateral;
    const double clamped = std::clamp(progress, 0.0, edge.length);
    const double dist = std::hypot(px - clamped * ux, py - clamped * uy);
    if (dist > kLampFarFromEdgeWarning)
      warnings.push_back(at + ": " + key + ": lamp \"" + lamp->id + "\" is " + metres(dist) +
                         " from the edge (more than " + metres(kLampFarFromEdgeWarning) + ")");
    if (k > 0)
    {
      const double step = progress - edge.lamp_progress[k - 1];
      spacing_sum += std::abs(step);
      ++spacing_n;
      if (!degenerate && step < -1e-6)
        warnings.push_back(at + ": " + key + ": lamp \"" + lamp->id + "\" (at " + metres(progress) + " from " +
                           edge.from + ") is listed after \"" + edge.lamps[k - 1] + "\" (at " +
                           metres(edge.lamp_progress[k - 1]) + "): lamps must be listed in the order met going from " +
                           edge.from + " to " + edge.to);
    }
  }
  edge.mean_lamp_spacing = spacing_n > 0 ? spacing_sum / spacing_n : 0.0;
}

// Doors beside the corridor: door nodes (other than the edge's own, `a` and `b`) that project
// onto the segment and sit near (but not on) its line, i.e. on a wall; the paper's "number of left
// and right doors".
void findDoors(const TopologicalMap& map, const EdgeSegment& seg, int a, int b, MapEdge& edge)
{
  const MapNode& na = seg.from;
  const double ux = seg.ux, uy = seg.uy;
  std::vector<std::pair<double, std::string>> left, right;
  for (std::size_t n = 0; n < map.nodes.size(); ++n)
  {
    const MapNode& d = map.nodes[n];
    if (d.type != NodeType::Door || static_cast<int>(n) == a || static_cast<int>(n) == b)
      continue;
    const double px = d.x - na.x, py = d.y - na.y;
    const double progress = px * ux + py * uy;
    const double lateral = ux * py - uy * px;
    if (progress < -kDoorProgressMargin || progress > edge.length + kDoorProgressMargin)
      continue;
    if (std::abs(lateral) < kDoorMinLateral || std::abs(lateral) > kDoorMaxLateral)
      continue;
    (lateral > 0.0 ? left : right).emplace_back(progress, d.id);
  }
  std::sort(left.begin(), left.end());
  std::sort(right.begin(), right.end());
  for (const auto& p : left)
    edge.doors_left.push_back(p.second);
  for (const auto& p : right)
    edge.doors_right.push_back(p.second);
}

// Derived tags of map.edges[e] (`file` names the map in warnings). Counts the edge in its nodes'
// `degree` and its node pair in `first_edge` (unordered node pair -> first edge joining them).
void deriveEdge(TopologicalMap& map, std::size_t e, const std::string& file, std::vector<int>& degree,
                std::map<std::pair<int, int>, std::size_t>& first_edge, std::vector<std::string>& warnings)
{
  MapEdge& edge = map.edges[e];
  const std::string at = file + ": edges[" + std::to_string(e) + "] (" + edge.from + " -> " + edge.to + ")";
  edge.lamp_progress.assign(edge.lamps.size(), 0.0);
  edge.lamp_lateral.assign(edge.lamps.size(), 0.0);
  edge.mean_lamp_spacing = 0.0;
  edge.doors_left.clear();
  edge.doors_right.clear();
  const int a = map.nodeIndex(edge.from), b = map.nodeIndex(edge.to);
  if (a < 0 || b < 0)
  {
    edge.length = 0.0;
    return;
  }
  ++degree[a];
  if (b != a)
    ++degree[b];
  if (a == b)
    warnings.push_back(at + ": to: edge from a node to itself");
  const auto key = std::minmax(a, b);
  const auto ins = first_edge.emplace(std::make_pair(key.first, key.second), e);
  if (!ins.second)
    warnings.push_back(at + ": joins the same nodes as edges[" + std::to_string(ins.first->second) + "]");

  const MapNode& na = map.nodes[a];
  const MapNode& nb = map.nodes[b];
  const double dx = nb.x - na.x, dy = nb.y - na.y;
  edge.length = std::hypot(dx, dy);
  const bool degenerate = edge.length < 1e-9;
  if (degenerate && a != b)
    warnings.push_back(at + ": nodes \"" + edge.from + "\" and \"" + edge.to +
                       "\" are at the same place (edge of length 0)");
  // Unit direction; a degenerate edge has none, so progress is 0 and lateral the distance.
  const EdgeSegment seg{ na, edge.length, degenerate ? 1.0 : dx / edge.length, degenerate ? 0.0 : dy / edge.length,
                     degenerate };
  tagEdgeLamps(map, seg, edge, at, warnings);
  if (!degenerate)
    findDoors(map, seg, a, b, edge);
}

}  // namespace

int TopologicalMap::lampIndex(const std::string& id) const
{
  return findIndex(lamps, lamp_index_, id);
}

int TopologicalMap::nodeIndex(const std::string& id) const
{
  return findIndex(nodes, node_index_, id);
}

const MapLamp* TopologicalMap::lamp(const std::string& id) const
{
  const int i = lampIndex(id);
  return i < 0 ? nullptr : &lamps[i];
}

const MapNode* TopologicalMap::node(const std::string& id) const
{
  const int i = nodeIndex(id);
  return i < 0 ? nullptr : &nodes[i];
}

std::vector<std::string> computeDerived(TopologicalMap& map)
{
  std::vector<std::string> warnings;
  const std::string file = map.source.empty() ? std::string("map") : map.source;

  map.lamp_index_.clear();
  map.node_index_.clear();
  for (std::size_t i = 0; i < map.lamps.size(); ++i)
    map.lamp_index_.emplace(map.lamps[i].id, static_cast<int>(i));
  for (std::size_t i = 0; i < map.nodes.size(); ++i)
    map.node_index_.emplace(map.nodes[i].id, static_cast<int>(i));

  std::vector<int> degree(map.nodes.size(), 0);
  std::map<std::pair<int, int>, std::size_t> first_edge;  // unordered node pair -> first edge
  for (std::size_t e = 0; e < map.edges.size(); ++e)
    deriveEdge(map, e, file, degree, first_edge, warnings);

  for (std::size_t n = 0; n < map.nodes.size(); ++n)
    if (degree[n] == 0)
      warnings.push_back(file + ": nodes[" + std::to_string(n) + "] (" + map.nodes[n].id +
                         "): no edge reaches this node");
  return warnings;
}

std::string requireYaw(const TopologicalMap& map, const std::string& node_id, const std::string& role)
{
  const std::string file = map.source.empty() ? std::string("map") : map.source;
  const int i = map.nodeIndex(node_id);
  if (i < 0)
  {
    std::string known;
    for (std::size_t k = 0; k < map.nodes.size() && k < 12; ++k)
      known += (k ? ", " : "") + map.nodes[k].id;
    if (map.nodes.size() > 12)
      known += ", ...";
    return file + ": " + role + ": unknown node \"" + node_id + "\"" +
           (known.empty() ? std::string(" (the map has no nodes)") : " (nodes: " + known + ")");
  }
  if (!map.nodes[i].yaw)
    return file + ": nodes[" + std::to_string(i) + "] (" + node_id + "): yaw: missing, but " + role +
           " needs a node with a yaw";
  return "";
}

}  // namespace ceiling_lamp_nav
