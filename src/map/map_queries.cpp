// Graph and spatial queries on the topological map.

#include "ceiling_lamp_nav/map/map_queries.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

namespace ceiling_lamp_nav
{

MapLampSizes mapLampSizes(const TopologicalMap& map)
{
  MapLampSizes out;
  std::map<std::pair<double, double>, int> sizes;
  std::map<double, int> heights;
  for (const MapLamp& l : map.lamps)
  {
    ++sizes[{ l.length, l.width }];
    ++heights[l.z];
  }
  if (sizes.empty())
    return out;
  const auto size = std::max_element(sizes.begin(), sizes.end(),
                                     [](const auto& a, const auto& b) { return a.second < b.second; });
  const auto height = std::max_element(heights.begin(), heights.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
  out.sizes.push_back(size->first);
  for (const auto& sz : sizes)
    if (sz.first != size->first && sz.first.first > 0.0 && sz.first.second > 0.0)
      out.sizes.push_back(sz.first);
  out.plane_height = height->first;
  return out;
}

const std::vector<Neighbour> MapQueries::kNoNeighbours;

MapQueries::MapQueries(TopologicalMap map, double grid_cell) : map_(std::move(map)), cell_(grid_cell)
{
  if (!(cell_ > 0.0) || !std::isfinite(cell_))
    throw std::invalid_argument("MapQueries: grid_cell must be a positive number of metres, got " +
                                std::to_string(grid_cell));
  computeDerived(map_);  // a map built in code gets its lengths and indices too
  adjacency_.resize(map_.nodes.size());
  edge_geom_.resize(map_.edges.size());
  for (std::size_t e = 0; e < map_.edges.size(); ++e)
  {
    const int a = map_.nodeIndex(map_.edges[e].from), b = map_.nodeIndex(map_.edges[e].to);
    if (a < 0 || b < 0)
      continue;
    const double len = map_.edges[e].length;
    EdgeGeometry& g = edge_geom_[e];
    for (const std::string& id : map_.edges[e].lamps)
      g.lamps.push_back(map_.lampIndex(id));
    g.a = a;
    g.b = b;
    g.ax = map_.nodes[a].x;
    g.ay = map_.nodes[a].y;
    g.length = len;
    if (len >= 1e-9)
    {
      g.ux = (map_.nodes[b].x - g.ax) / len;
      g.uy = (map_.nodes[b].y - g.ay) / len;
    }
    adjacency_[a].push_back({ b, { static_cast<int>(e), true }, len });
    if (b != a)
      adjacency_[b].push_back({ a, { static_cast<int>(e), false }, len });
  }
  for (std::size_t i = 0; i < map_.lamps.size(); ++i)
    grid_[cellKey(cellOf(map_.lamps[i].x), cellOf(map_.lamps[i].y))].push_back(static_cast<int>(i));
}

std::int64_t MapQueries::cellKey(long cx, long cy) const
{
  // Shifted as unsigned: a left shift of a negative value is undefined (C++17).
  const std::uint64_t key = (static_cast<std::uint64_t>(cx) << 32) ^ (static_cast<std::uint64_t>(cy) & 0xffffffffULL);
  return static_cast<std::int64_t>(key);
}

long MapQueries::cellOf(double v) const
{
  // Clamp so absurd query coordinates cannot overflow the key.
  const double c = std::floor(v / cell_);
  if (std::isnan(c))
    return 0;  // a NaN query (converting it to long is undefined) finds nothing near
  return static_cast<long>(std::clamp(c, -1e9, 1e9));
}

const std::vector<Neighbour>& MapQueries::neighbours(int node) const
{
  if (node < 0 || node >= static_cast<int>(adjacency_.size()))
    return kNoNeighbours;
  return adjacency_[node];
}

std::vector<std::string> MapQueries::neighbourIds(const std::string& node_id) const
{
  std::vector<std::string> ids;
  for (const auto& n : neighbours(map_.nodeIndex(node_id)))
    ids.push_back(map_.nodes[n.node].id);
  return ids;
}

std::optional<DirectedEdge> MapQueries::edgeBetween(int a, int b) const
{
  std::optional<DirectedEdge> best;
  double best_len = std::numeric_limits<double>::infinity();
  for (const auto& n : neighbours(a))
    if (n.node == b && n.length < best_len)
    {
      best = n.edge;
      best_len = n.length;
    }
  return best;
}

int MapQueries::startNode(const DirectedEdge& e) const
{
  if (e.edge < 0 || e.edge >= static_cast<int>(map_.edges.size()))
    return -1;
  return e.forward ? edge_geom_[e.edge].a : edge_geom_[e.edge].b;
}

int MapQueries::endNode(const DirectedEdge& e) const
{
  if (e.edge < 0 || e.edge >= static_cast<int>(map_.edges.size()))
    return -1;
  return e.forward ? edge_geom_[e.edge].b : edge_geom_[e.edge].a;
}

double MapQueries::heading(const DirectedEdge& e) const
{
  const int a = startNode(e), b = endNode(e);
  if (a < 0 || b < 0)
    return 0.0;
  const double dx = map_.nodes[b].x - map_.nodes[a].x, dy = map_.nodes[b].y - map_.nodes[a].y;
  if (std::hypot(dx, dy) < 1e-9)
    return 0.0;
  return std::atan2(dy, dx);
}

std::vector<LampOnEdge> MapQueries::lampsAlongEdge(const DirectedEdge& e) const
{
  std::vector<LampOnEdge> out;
  if (e.edge < 0 || e.edge >= static_cast<int>(map_.edges.size()))
    return out;
  const MapEdge& ed = map_.edges[e.edge];
  const std::size_t n = ed.lamps.size();
  for (std::size_t k = 0; k < n; ++k)
  {
    const std::size_t i = e.forward ? k : n - 1 - k;
    const int lamp = i < edge_geom_[e.edge].lamps.size() ? edge_geom_[e.edge].lamps[i] : -1;
    if (lamp < 0)
      continue;
    // Going backward, progress counts from `to` and left and right swap.
    out.push_back({ lamp, e.forward ? ed.lamp_progress[i] : ed.length - ed.lamp_progress[i],
                    e.forward ? ed.lamp_lateral[i] : -ed.lamp_lateral[i] });
  }
  return out;
}

void MapQueries::doorsAlongEdge(const DirectedEdge& e, std::vector<std::string>& left,
                                std::vector<std::string>& right) const
{
  left.clear();
  right.clear();
  if (e.edge < 0 || e.edge >= static_cast<int>(map_.edges.size()))
    return;
  const MapEdge& ed = map_.edges[e.edge];
  if (e.forward)
  {
    left = ed.doors_left;
    right = ed.doors_right;
  }
  else
  {
    left.assign(ed.doors_right.rbegin(), ed.doors_right.rend());
    right.assign(ed.doors_left.rbegin(), ed.doors_left.rend());
  }
}

EdgeProjection MapQueries::projectOnEdge(int edge, double x, double y) const
{
  EdgeProjection p;
  p.edge = edge;
  if (edge < 0 || edge >= static_cast<int>(map_.edges.size()))
  {
    p.distance = std::numeric_limits<double>::infinity();
    return p;
  }
  const EdgeGeometry& g = edge_geom_[edge];
  if (g.a < 0 || g.b < 0)
  {
    p.distance = std::numeric_limits<double>::infinity();
    return p;
  }
  const double px = x - g.ax, py = y - g.ay;
  const double len = g.length;
  if (len < 1e-9)
  {
    p.distance = std::hypot(px, py);
    return p;
  }
  const double ux = g.ux, uy = g.uy;
  const double along = px * ux + py * uy;
  p.lateral = ux * py - uy * px;
  p.progress = std::clamp(along, 0.0, len);
  const double dx = px - p.progress * ux, dy = py - p.progress * uy;
  p.distance = std::sqrt(dx * dx + dy * dy);  // hypot's overflow care costs 3x here, not needed
  return p;
}

std::optional<EdgeProjection> MapQueries::nearestEdge(double x, double y) const
{
  std::optional<EdgeProjection> best;
  for (std::size_t e = 0; e < map_.edges.size(); ++e)
  {
    const EdgeProjection p = projectOnEdge(static_cast<int>(e), x, y);
    if (!std::isfinite(p.distance))
      continue;
    if (!best || p.distance < best->distance - 1e-12)
      best = p;
  }
  return best;
}

GraphLocation MapQueries::locate(double x, double y, double node_radius) const
{
  GraphLocation g;
  double best = std::numeric_limits<double>::infinity();
  for (const MapNode& n : map_.nodes)
  {
    const double d = std::hypot(n.x - x, n.y - y);
    if (d <= node_radius && d < best)
    {
      best = d;
      g.node = n.id;
    }
  }
  const auto p = nearestEdge(x, y);
  if (p)
  {
    g.edge = p->edge;
    g.edge_from = map_.edges[p->edge].from;
    g.edge_to = map_.edges[p->edge].to;
    g.progress = p->progress;
    g.lateral = p->lateral;
    g.distance = p->distance;
  }
  return g;
}

void MapQueries::sortByDistance(std::vector<int>& lamps, double x, double y) const
{
  // Each distance once, not twice per comparison (a third of an association's time with 50 lamps
  // in view): (distance, index) pairs in lexicographic order, ties by index as always.
  std::vector<std::pair<double, int>> keyed(lamps.size());
  for (std::size_t k = 0; k < lamps.size(); ++k)
    keyed[k] = { std::hypot(map_.lamps[lamps[k]].x - x, map_.lamps[lamps[k]].y - y), lamps[k] };
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t k = 0; k < lamps.size(); ++k)
    lamps[k] = keyed[k].second;
}

std::vector<int> MapQueries::lampsNear(double x, double y, double radius) const
{
  std::vector<int> out;
  if (!(radius >= 0.0) || !std::isfinite(x) || !std::isfinite(y))
    return out;
  const long cx0 = cellOf(x - radius), cx1 = cellOf(x + radius);
  const long cy0 = cellOf(y - radius), cy1 = cellOf(y + radius);
  const double cells = (static_cast<double>(cx1) - cx0 + 1) * (static_cast<double>(cy1) - cy0 + 1);
  const double r2 = radius * radius;
  auto consider = [&](int i) {
    const double dx = map_.lamps[i].x - x, dy = map_.lamps[i].y - y;
    if (dx * dx + dy * dy <= r2)
      out.push_back(i);
  };
  if (cells > static_cast<double>(grid_.size()))
  {
    // A huge radius touches more cells than there are occupied ones: scan the lamps instead.
    for (std::size_t i = 0; i < map_.lamps.size(); ++i)
      consider(static_cast<int>(i));
  }
  else
  {
    for (long cx = cx0; cx <= cx1; ++cx)
      for (long cy = cy0; cy <= cy1; ++cy)
      {
        const auto it = grid_.find(cellKey(cx, cy));
        if (it != grid_.end())
          for (int i : it->second)
            consider(i);
      }
  }
  sortByDistance(out, x, y);
  return out;
}

int MapQueries::nearestLamp(double x, double y) const
{
  if (map_.lamps.empty())
    return -1;
  // Grow the search ring until something is found; the grid keeps this local on big maps.
  for (double r = cell_; r < 1e7; r *= 2.0)
  {
    const auto near = lampsNear(x, y, r);
    if (!near.empty())
      return near.front();
  }
  std::vector<int> all(map_.lamps.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    all[i] = static_cast<int>(i);
  sortByDistance(all, x, y);
  return all.front();
}

std::vector<int> MapQueries::lampsInFootprint(double x, double y, double radius) const
{
  return lampsNear(x, y, radius);
}

std::vector<int> MapQueries::lampsInFootprint(double x, double y, double half_x, double half_y, double yaw) const
{
  std::vector<int> out;
  if (!(half_x >= 0.0) || !(half_y >= 0.0) || !std::isfinite(yaw))
    return out;
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int i : lampsNear(x, y, std::hypot(half_x, half_y)))
  {
    const double dx = map_.lamps[i].x - x, dy = map_.lamps[i].y - y;
    const double along = c * dx + s * dy, across = -s * dx + c * dy;
    if (std::abs(along) <= half_x && std::abs(across) <= half_y)
      out.push_back(i);
  }
  return out;
}

std::vector<std::string> MapQueries::nodeIds(const MapPath& p) const
{
  std::vector<std::string> ids;
  for (int n : p.nodes)
    ids.push_back(n >= 0 && n < static_cast<int>(map_.nodes.size()) ? map_.nodes[n].id : std::string("?"));
  return ids;
}

std::vector<std::string> MapQueries::lampIds(const MapPath& p) const
{
  std::vector<std::string> ids;
  for (int l : p.lamps)
    ids.push_back(l >= 0 && l < static_cast<int>(map_.lamps.size()) ? map_.lamps[l].id : std::string("?"));
  return ids;
}

}  // namespace ceiling_lamp_nav
