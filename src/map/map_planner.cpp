// Shortest paths on the topological graph (Dijkstra on edge lengths) and the lamp sequence met
// along them: the paper's first navigation stage, "the result of this plan is a sequence of
// ceiling lamps that will be met by the robot on its way".

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/map/map_queries.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

namespace ceiling_lamp_nav
{

namespace
{

struct Source
{
  int node;
  double cost;
  std::optional<DirectedEdge> via;  // partial first edge leading to `node`
  double start_progress;            // along `via`, in its travel direction
};


//! Dijkstra from several weighted sources; fills the path to `goal` or returns nullopt.
std::optional<MapPath> planFromSources(const MapQueries& q, const std::vector<Source>& sources, int goal)
{
  const TopologicalMap& map = q.map();
  const int n = static_cast<int>(map.nodes.size());
  if (goal < 0 || goal >= n)
    return std::nullopt;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> dist(n, inf);
  std::vector<int> prev(n, -1);
  std::vector<DirectedEdge> prev_edge(n);
  std::vector<int> source_of(n, -1);  // for nodes reached directly from a source
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (std::size_t s = 0; s < sources.size(); ++s)
  {
    const Source& src = sources[s];
    if (src.node < 0 || src.node >= n || !(src.cost < dist[src.node]))
      continue;
    dist[src.node] = src.cost;
    source_of[src.node] = static_cast<int>(s);
    prev[src.node] = -1;
    open.emplace(src.cost, src.node);
  }
  while (!open.empty())
  {
    const auto [d, u] = open.top();
    open.pop();
    if (d > dist[u])
      continue;
    if (u == goal)
      break;
    for (const Neighbour& nb : q.neighbours(u))
    {
      const double nd = d + nb.length;
      if (nd < dist[nb.node])
      {
        dist[nb.node] = nd;
        prev[nb.node] = u;
        prev_edge[nb.node] = nb.edge;
        source_of[nb.node] = -1;
        open.emplace(nd, nb.node);
      }
    }
  }
  if (!std::isfinite(dist[goal]))
    return std::nullopt;

  MapPath path;
  path.length = dist[goal];
  std::vector<int> nodes;
  std::vector<DirectedEdge> edges;
  int u = goal;
  while (true)
  {
    nodes.push_back(u);
    if (prev[u] < 0)
      break;
    edges.push_back(prev_edge[u]);
    u = prev[u];
  }
  const Source& src = sources[source_of[u]];
  if (src.via)
  {
    edges.push_back(*src.via);
    path.starts_on_edge = true;
    path.start_progress = src.start_progress;
  }
  path.nodes.assign(nodes.rbegin(), nodes.rend());
  path.edges.assign(edges.rbegin(), edges.rend());

  for (std::size_t i = 0; i < path.edges.size(); ++i)
  {
    for (const LampOnEdge& l : q.lampsAlongEdge(path.edges[i]))
    {
      if (i == 0 && path.starts_on_edge && l.progress < path.start_progress - 1e-6)
        continue;  // already behind the robot
      if (!path.lamps.empty() && path.lamps.back() == l.lamp)
        continue;  // the lamp over a junction, shared by both edges
      path.lamps.push_back(l.lamp);
    }
    if (i + 1 < path.edges.size())
      path.turns.push_back(wrapAngle(q.heading(path.edges[i + 1]) - q.heading(path.edges[i])));
  }
  return path;
}

}  // namespace

std::optional<MapPath> MapQueries::shortestPath(int from_node, int to_node) const
{
  if (from_node < 0 || from_node >= static_cast<int>(map_.nodes.size()))
    return std::nullopt;
  return planFromSources(*this, { Source{ from_node, 0.0, std::nullopt, 0.0 } }, to_node);
}

std::optional<MapPath> MapQueries::shortestPath(const std::string& from_id, const std::string& to_id) const
{
  return shortestPath(map_.nodeIndex(from_id), map_.nodeIndex(to_id));
}

std::optional<MapPath> MapQueries::shortestPath(int edge, double progress, int to_node) const
{
  if (edge < 0 || edge >= static_cast<int>(map_.edges.size()) || !std::isfinite(progress))
    return std::nullopt;
  const MapEdge& ed = map_.edges[edge];
  const int a = map_.nodeIndex(ed.from), b = map_.nodeIndex(ed.to);
  if (a < 0 || b < 0)
    return std::nullopt;
  const double p = std::clamp(progress, 0.0, ed.length);
  // Leave forward (to `to`, cost length - p) or backward (to `from`, cost p).
  std::vector<Source> sources = { { b, ed.length - p, DirectedEdge{ edge, true }, p },
                                  { a, p, DirectedEdge{ edge, false }, ed.length - p } };
  return planFromSources(*this, sources, to_node);
}

}  // namespace ceiling_lamp_nav
