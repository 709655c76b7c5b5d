#pragma once
//! @file map_queries.h
//! @brief Graph and spatial queries on the augmented topological map, and shortest-path
//! planning (paper section IV: "the result of this plan is a sequence of ceiling lamps").
//! ROS-free. Units: metres, radians, map frame. Indices refer to the vectors of map().

#include "ceiling_lamp_nav/map/topological_map.h"

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief The lamp sizes a camera will see: (length, width; m) of the map's lamps, the most
//! common size first, then the other sizes in increasing (length, width); and the most common
//! lamp height z (m). Empty when the map has no lamps.
struct MapLampSizes
{
  std::vector<std::pair<double, double>> sizes;
  double plane_height = 0.0;
};
MapLampSizes mapLampSizes(const TopologicalMap& map);

//! @brief An edge with a travel direction: forward = from -> to as written in the map.
struct DirectedEdge
{
  int edge = -1;
  bool forward = true;
  bool operator==(const DirectedEdge& o) const { return edge == o.edge && forward == o.forward; }
};

//! @brief A node reachable from another over one edge.
struct Neighbour
{
  int node = -1;       //!< index of the neighbour
  DirectedEdge edge;   //!< the edge leading there, directed away from the queried node
  double length = 0.0; //!< (m)
};

//! @brief A lamp of an edge, seen from a travel direction.
struct LampOnEdge
{
  int lamp = -1;          //!< index into map().lamps
  double progress = 0.0;  //!< distance along the travel direction from the start node (m)
  double lateral = 0.0;   //!< signed offset from the edge line, + left of travel (m)
};

//! @brief Where a point projects onto an edge.
struct EdgeProjection
{
  int edge = -1;
  double progress = 0.0;  //!< from edge.from, clamped to [0, length] (m)
  double lateral = 0.0;   //!< signed offset from the from->to line, + left (m)
  double distance = 0.0;  //!< Euclidean distance from the point to the segment (m), >= 0
};

//! @brief A position on the graph, as the contract's GraphPosition message carries it.
struct GraphLocation
{
  std::string node;  //!< node within the node radius, empty when between nodes
  std::string edge_from, edge_to;  //!< the nearest edge, as written in the map
  double progress = 0.0;  //!< m from edge_from
  double lateral = 0.0;   //!< m, + left of edge_from -> edge_to
  double distance = 0.0;  //!< m from the edge segment
  int edge = -1;          //!< index of the edge, -1 when the map has no edge
};

//! @brief A planned path on the graph.
struct MapPath
{
  //! @brief Nodes in travel order. Starting at a node: start first, goal last. Starting on an
  //! edge: the first node reached, ..., goal.
  std::vector<int> nodes;
  //! @brief Edges in travel order, each directed. Starting on an edge, edges[0] is that edge
  //! (travelled from start_progress to its end), so edges.size() == nodes.size(); otherwise
  //! edges.size() == nodes.size() - 1.
  std::vector<DirectedEdge> edges;
  //! @brief Lamp indices in the order met; a lamp shared by consecutive edges (over a junction)
  //! appears once. On a partial first edge only the lamps ahead of the start count.
  std::vector<int> lamps;
  //! @brief Heading change at each intermediate node (rad, + left, in (-pi, pi]): turns[i] is
  //! the turn from edges[i] onto edges[i+1]; size edges.size() - 1 (0 for an empty path).
  std::vector<double> turns;
  double length = 0.0;          //!< total travel distance (m)
  bool starts_on_edge = false;  //!< planned from an edge position rather than a node
  double start_progress = 0.0;  //!< starting on an edge: m along edges[0] in its travel direction
};

//! @brief Immutable query object over a map: adjacency, a uniform grid over lamp centres for
//! fast neighbourhood lookups (maps may hold hundreds of lamps), and planning. Thread-safe for
//! concurrent const use. Holds its own copy of the map, with derived tags recomputed.
class MapQueries
{
public:
  //! @brief `grid_cell` (m): side of the lamp grid cells; about the lamp spacing is right.
  explicit MapQueries(TopologicalMap map, double grid_cell = 2.0);

  const TopologicalMap& map() const { return map_; }

  // --- graph --------------------------------------------------------------------------------
  //! @brief Nodes one edge away from `node`, in edge order. Empty for an unknown index.
  const std::vector<Neighbour>& neighbours(int node) const;
  //! @brief Neighbour ids of a node id; empty when the id is unknown.
  std::vector<std::string> neighbourIds(const std::string& node_id) const;
  //! @brief The edge joining two nodes, directed a -> b (the shortest if several).
  std::optional<DirectedEdge> edgeBetween(int a, int b) const;
  int startNode(const DirectedEdge& e) const;  //!< node the directed edge leaves (-1 if invalid)
  int endNode(const DirectedEdge& e) const;    //!< node the directed edge reaches (-1 if invalid)
  //! @brief Heading of travel along a directed edge (rad); 0 for a zero-length edge.
  double heading(const DirectedEdge& e) const;
  //! @brief Lamps of an edge in the order met in the travel direction (the map's list order
  //! going forward, reversed going backward), with progress measured from the start node.
  std::vector<LampOnEdge> lampsAlongEdge(const DirectedEdge& e) const;
  //! @brief Doors beside a directed edge: left and right of that travel direction, in order met.
  void doorsAlongEdge(const DirectedEdge& e, std::vector<std::string>& left, std::vector<std::string>& right) const;

  // --- metric -------------------------------------------------------------------------------
  //! @brief Projection of (x, y) onto one edge.
  EdgeProjection projectOnEdge(int edge, double x, double y) const;
  //! @brief The edge nearest to (x, y) (ties: lowest index); nullopt when the map has no edge.
  std::optional<EdgeProjection> nearestEdge(double x, double y) const;
  //! @brief Nearest edge plus the node within `node_radius` (m), if any: the GraphPosition.
  GraphLocation locate(double x, double y, double node_radius = 0.5) const;
  //! @brief Lamps whose centre lies within `radius` (m) of (x, y), nearest first.
  std::vector<int> lampsNear(double x, double y, double radius) const;
  //! @brief The lamp whose centre is nearest to (x, y) in the plane; -1 for a map without lamps.
  int nearestLamp(double x, double y) const;
  //! @brief Lamps expected in a circular camera footprint of `radius` (m) centred at the camera
  //! position (x, y) projected on the ceiling (same as lampsNear).
  std::vector<int> lampsInFootprint(double x, double y, double radius) const;
  //! @brief Lamps whose centre lies in the rectangle centred at (x, y) with half extents
  //! `half_x` along direction `yaw` and `half_y` across it (m, rad): the image footprint on
  //! the ceiling. Nearest first.
  std::vector<int> lampsInFootprint(double x, double y, double half_x, double half_y, double yaw) const;

  // --- planning (Dijkstra on edge lengths) --------------------------------------------------
  //! @brief Shortest path between nodes; nullopt when unreachable or an index is invalid.
  //! from == to gives a one-node path of length 0.
  std::optional<MapPath> shortestPath(int from_node, int to_node) const;
  std::optional<MapPath> shortestPath(const std::string& from_id, const std::string& to_id) const;
  //! @brief Shortest path from a position on an edge (`progress` m from edge.from, clamped) to
  //! a node, leaving the edge through whichever end gives the shorter total.
  std::optional<MapPath> shortestPath(int edge, double progress, int to_node) const;

  //! @brief Ids of path elements, for logs and messages.
  std::vector<std::string> nodeIds(const MapPath& p) const;
  std::vector<std::string> lampIds(const MapPath& p) const;

private:
  std::int64_t cellKey(long cx, long cy) const;
  long cellOf(double v) const;
  void sortByDistance(std::vector<int>& lamps, double x, double y) const;

  //! Edge endpoints resolved once: the per-frame queries must not hash id strings.
  struct EdgeGeometry
  {
    int a = -1, b = -1;                     // node indices, -1 when unknown
    double ax = 0, ay = 0, ux = 1, uy = 0;  // start and unit direction
    double length = 0;
    std::vector<int> lamps;  // lamp indices of MapEdge::lamps, -1 when unknown
  };

  TopologicalMap map_;
  double cell_;
  std::vector<EdgeGeometry> edge_geom_;
  std::vector<std::vector<Neighbour>> adjacency_;
  std::unordered_map<std::int64_t, std::vector<int>> grid_;
  static const std::vector<Neighbour> kNoNeighbours;
};

}  // namespace ceiling_lamp_nav
