// Obstacle avoidance for the reference path (doc/navigation.md#obstacle-avoidance): the shortest
// way from a to b on the visibility graph of the obstacle polygons grown by the clearance.
//
// Growing: a polygon is replaced by its convex hull, and each side of the hull is pushed outward
// by the clearance; at every corner the disc of radius `clearance` round the corner is
// circumscribed by tangent lines at most 45 degrees apart (one mitre point for corners of 90
// degrees or more, up to 4 points for a needle), so the grown polygon always contains the exact
// clearance region (the Minkowski sum with the disc) and is at most 1/cos(22.5 deg) - 1 = 8 %
// of the clearance wider than it, at the corners. The plain mitre (clearance / sin(half angle))
// would grow without bound at sharp corners and a capped one would cut into the region. The hull
// is conservative for a non-convex obstacle (its pockets are given up) and avoids what offsetting
// a concave outline needs: where the pushed sides of a narrow pocket cross, the offset outline
// intersects itself and an even-odd inside test would call the doubly covered part free.

#include "ceiling_lamp_nav/navigation/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <queue>

namespace ceiling_lamp_nav
{

namespace
{

struct Pt
{
  double x, y;
};

double cross(const Pt& o, const Pt& a, const Pt& b)
{
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

//! Convex hull, counter-clockwise, without collinear points (Andrew's monotone chain).
std::vector<Pt> convexHull(std::vector<Pt> p)
{
  std::sort(p.begin(), p.end(), [](const Pt& a, const Pt& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (p.size() < 3)
    return p;
  std::vector<Pt> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
  {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0.0)
      --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;)
  {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0.0)
      --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

//! The convex polygon `p` (counter-clockwise) grown by `c` (> 0).
std::vector<Pt> grow(const std::vector<Pt>& p, double c)
{
  const std::size_t n = p.size();
  std::vector<Pt> out;
  for (std::size_t i = 0; i < n; ++i)
  {
    const Pt& prev = p[(i + n - 1) % n];
    const Pt& cur = p[i];
    const Pt& next = p[(i + 1) % n];
    // Outward normals of the sides prev->cur and cur->next (counter-clockwise: right-hand side).
    const double a1 = std::atan2(-(cur.x - prev.x), cur.y - prev.y);
    const double a2 = std::atan2(-(next.x - cur.x), next.y - cur.y);
    double turn = std::remainder(a2 - a1, 2.0 * M_PI);  // exterior angle, > 0 on a convex hull
    if (turn <= 0.0)
      turn += 2.0 * M_PI;
    const int k = std::max(1, static_cast<int>(std::ceil(turn / (M_PI / 4.0) - 1e-9)));
    const double step = turn / k, r = c / std::cos(0.5 * step);
    for (int j = 0; j < k; ++j)
    {
      const double a = a1 + (j + 0.5) * step;
      out.push_back({ cur.x + r * std::cos(a), cur.y + r * std::sin(a) });
    }
  }
  return out;
}

//! Strictly inside (boundary excluded by a small tolerance).
bool inside(const std::vector<Pt>& poly, const Pt& q)
{
  bool in = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++)
  {
    const Pt& a = poly[i];
    const Pt& b = poly[j];
    // On the boundary: not inside.
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len > 0.0 && std::abs(cross(a, b, q)) / len < 1e-9 &&
        (q.x - a.x) * (q.x - b.x) + (q.y - a.y) * (q.y - b.y) <= 0.0)
      return false;
    if ((a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x)
      in = !in;
  }
  return in;
}

//! Parameter t in [0, 1] along a->b where it meets side c->d, if it does.
std::optional<double> meet(const Pt& a, const Pt& b, const Pt& c, const Pt& d)
{
  const double rx = b.x - a.x, ry = b.y - a.y, sx = d.x - c.x, sy = d.y - c.y;
  const double den = rx * sy - ry * sx;
  if (std::abs(den) < 1e-15)
    return std::nullopt;  // parallel: collinear overlaps touch the boundary only
  const double t = ((c.x - a.x) * sy - (c.y - a.y) * sx) / den;
  const double u = ((c.x - a.x) * ry - (c.y - a.y) * rx) / den;
  if (t < -1e-12 || t > 1 + 1e-12 || u < -1e-12 || u > 1 + 1e-12)
    return std::nullopt;
  return std::clamp(t, 0.0, 1.0);
}

//! Whether the segment a-b passes through the interior of the polygon (touching is fine):
//! split it where it meets the sides and test the middle of every piece.
bool blocks(const std::vector<Pt>& poly, const Pt& a, const Pt& b)
{
  std::vector<double> ts = { 0.0, 1.0 };
  for (std::size_t i = 0; i < poly.size(); ++i)
    if (const auto t = meet(a, b, poly[i], poly[(i + 1) % poly.size()]))
      ts.push_back(*t);
  std::sort(ts.begin(), ts.end());
  for (std::size_t i = 0; i + 1 < ts.size(); ++i)
  {
    if (ts[i + 1] - ts[i] < 1e-12)
      continue;
    const double m = 0.5 * (ts[i] + ts[i + 1]);
    if (inside(poly, { a.x + m * (b.x - a.x), a.y + m * (b.y - a.y) }))
      return true;
  }
  return false;
}

bool free(const std::vector<std::vector<Pt>>& grown, const Pt& a, const Pt& b)
{
  for (const auto& g : grown)
    if (blocks(g, a, b))
      return false;
  return true;
}

bool insideAny(const std::vector<std::vector<Pt>>& grown, const Pt& q)
{
  for (const auto& g : grown)
    if (inside(g, q))
      return true;
  return false;
}

//! Dijkstra on the visibility graph; nodes[0] = a, nodes[1] = b.
std::vector<int> shortestVisible(const std::vector<std::vector<Pt>>& grown, const std::vector<Pt>& nodes)
{
  const std::size_t n = nodes.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> prev(n, -1);
  std::vector<bool> done(n, false);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[0] = 0.0;
  open.emplace(0.0, 0);
  while (!open.empty())
  {
    const auto [d, u] = open.top();
    open.pop();
    if (done[u])
      continue;
    done[u] = true;
    if (u == 1)
      break;
    for (std::size_t v = 0; v < n; ++v)
    {
      if (done[v])
        continue;
      const double nd = d + std::hypot(nodes[v].x - nodes[u].x, nodes[v].y - nodes[u].y);
      if (nd < dist[v] && free(grown, nodes[u], nodes[v]))
      {
        dist[v] = nd;
        prev[v] = u;
        open.emplace(nd, static_cast<int>(v));
      }
    }
  }
  std::vector<int> path;
  if (!std::isfinite(dist[1]))
    return path;
  for (int u = 1; u >= 0; u = prev[u])
    path.push_back(u);
  std::reverse(path.begin(), path.end());
  return path;
}

}  // namespace

double distanceToObstacles(const std::vector<MapObstacle>& obstacles, double x, double y)
{
  double best = std::numeric_limits<double>::infinity();
  const Pt q{ x, y };
  for (const MapObstacle& o : obstacles)
  {
    std::vector<Pt> p;
    for (const auto& v : o.polygon)
      p.push_back({ v.first, v.second });
    if (p.size() >= 3 && inside(p, q))
      return 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
    {
      const Pt& a = p[i];
      const Pt& b = p[(i + 1) % p.size()];
      const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
      const double t = l2 > 0.0 ? std::clamp(((x - a.x) * dx + (y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
      best = std::min(best, std::hypot(x - a.x - t * dx, y - a.y - t * dy));
    }
  }
  return best;
}

std::vector<std::pair<double, double>> avoidObstacles(const std::vector<MapObstacle>& obstacles, double clearance,
                                                      double ax, double ay, double bx, double by)
{
  const Pt a{ ax, ay }, b{ bx, by };
  std::vector<std::vector<Pt>> grown;
  for (const MapObstacle& o : obstacles)
  {
    if (o.polygon.size() < 3)
      continue;
    std::vector<Pt> p;
    for (const auto& v : o.polygon)
      p.push_back({ v.first, v.second });
    p = convexHull(p);
    if (p.size() < 3)
      continue;  // no area (the map loader refuses such polygons)
    grown.push_back(clearance > 0.0 ? grow(p, clearance) : p);
  }
  if (insideAny(grown, a) || insideAny(grown, b))
    return {};
  if (free(grown, a, b))
    return { { ax, ay }, { bx, by } };
  std::vector<Pt> nodes = { a, b };
  for (const auto& g : grown)
    for (const Pt& v : g)
      if (!insideAny(grown, v))
        nodes.push_back(v);
  std::vector<std::pair<double, double>> out;
  for (int i : shortestVisible(grown, nodes))
    out.emplace_back(nodes[i].x, nodes[i].y);
  return out;
}

}  // namespace ceiling_lamp_nav
