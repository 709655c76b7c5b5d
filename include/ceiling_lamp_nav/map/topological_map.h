#pragma once
//! @file topological_map.h
//! @brief The augmented topological map (contract: ../shared/interface.md, "Map file"), ROS-free.
//! Units: metres, radians, map frame.
//!
//! The paper's "augmented" map: a graph of places (nodes) and corridors (edges) tagged with the
//! metric information a user expects (corridor length, number of lamps, lamp spacing, doors on
//! the left and right) and with the ordered sequence of ceiling lamps met along each edge.
//! loadMap() validates a file in one pass and fills the derived tags; graph queries and planning
//! live in map_queries.h.

#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Keys of a map entry that the contract does not know: kept (key, YAML text in flow
//! style) so tools can show or re-emit them, and otherwise ignored.
using UnknownKeys = std::vector<std::pair<std::string, std::string>>;

//! @brief One ceiling lamp: centre and yaw of its long axis in the map frame.
struct MapLamp
{
  std::string id;
  double x = 0.0, y = 0.0, z = 0.0;  //!< centre (m); z defaults to the map's ceiling_height
  double yaw = 0.0;                  //!< long axis (rad)
  double length = 0.0, width = 0.0;  //!< (m)
  UnknownKeys unknown_keys;
};

enum class NodeType
{
  Corridor,
  TJunction,
  Corner,
  EndCorridor,
  Door,
  Room,
};

//! @brief "corridor", "t_junction", ... (the map file's spelling).
const char* toString(NodeType t);
std::optional<NodeType> parseNodeType(const std::string& s);

//! @brief A place of the topological graph.
struct MapNode
{
  std::string id;
  NodeType type = NodeType::Corridor;
  double x = 0.0, y = 0.0;  //!< (m)
  std::optional<double> yaw;  //!< (rad); required for start and goal nodes
  UnknownKeys unknown_keys;
};

//! @brief A traversable connection (both ways); lamps listed in the order met going from -> to.
struct MapEdge
{
  std::string from, to;
  std::vector<std::string> lamps;
  double length = 0.0;  //!< derived: distance between the two nodes (m)

  // --- derived metric tags (computeDerived()), all for travel from -> to ----------------------
  //! @brief Per entry of `lamps`: projection of the lamp centre onto the from->to segment, as
  //! distance from `from` (m); may be < 0 or > length for a lamp beyond an end.
  std::vector<double> lamp_progress;
  //! @brief Per entry of `lamps`: signed distance of the lamp centre from the from->to line (m),
  //! positive to the left of the travel direction (REP-103: y left of x).
  std::vector<double> lamp_lateral;
  //! @brief Mean distance between consecutive lamps along the edge (m); 0 with fewer than 2.
  double mean_lamp_spacing = 0.0;
  //! @brief Door nodes beside this corridor, left / right of travel from -> to, ordered by
  //! progress (see computeDerived() for the rule). Travelling to -> from swaps the sides.
  std::vector<std::string> doors_left, doors_right;
  UnknownKeys unknown_keys;

  std::size_t lampCount() const { return lamps.size(); }
};

//! @brief An area the robot must not enter (the map's optional top-level `obstacles` list):
//! a simple polygon of at least 3 points in the map frame (m), either winding.
struct MapObstacle
{
  std::string id;
  std::vector<std::pair<double, double>> polygon;
  UnknownKeys unknown_keys;
};

//! @brief Map file contents plus derived indices. Built by loadMap(); immutable afterwards.
//! A map built in code should be passed through computeDerived() before use.
struct TopologicalMap
{
  std::string frame_id = "map";
  double ceiling_height = 0.0;  //!< z of the lamp plane (m); 0 when the file has none
  std::optional<double> lamp_length, lamp_width;  //!< the file's default lamp_size (m), if any
  std::vector<MapLamp> lamps;
  std::vector<MapNode> nodes;
  std::vector<MapEdge> edges;
  std::vector<MapObstacle> obstacles;  //!< optional; empty when the file has none
  std::string source;  //!< the file (or name) the map came from, used in messages
  UnknownKeys unknown_keys;

  const MapLamp* lamp(const std::string& id) const;
  const MapNode* node(const std::string& id) const;
  int lampIndex(const std::string& id) const;  //!< -1 when unknown
  int nodeIndex(const std::string& id) const;  //!< -1 when unknown

  //! @brief id -> index; rebuilt by computeDerived(). Lookups verify the hit and fall back to a
  //! scan, so a stale index (map edited after computeDerived) never gives a wrong answer.
  std::unordered_map<std::string, int> lamp_index_, node_index_;
};

//! @brief Outcome of loading a map: the map when valid, and every problem found in one pass,
//! each formatted as the contract's check_map line: "FILE: <entry>: <key>: <what is wrong>".
struct MapLoadResult
{
  std::optional<TopologicalMap> map;
  std::vector<std::string> errors;
  //! @brief Suspicious but legal content (lamp list out of order, lamp far from its edge, ...),
  //! same format as errors. Never makes the map invalid.
  std::vector<std::string> warnings;
  bool ok() const { return map.has_value() && errors.empty(); }
};

//! @brief Loads and validates a map file (contract table of required keys and defaults).
MapLoadResult loadMap(const std::string& path);
//! @brief Same, from YAML text; `name` stands for the file in messages.
MapLoadResult loadMapFromString(const std::string& yaml_text, const std::string& name);

//! @brief Distance (m) from an edge beyond which a lamp listed on it draws a warning.
constexpr double kLampFarFromEdgeWarning = 2.0;
//! @brief A door node counts as beside an edge when its projection falls on the segment (within
//! this margin, m, past either end) and it lies at most kDoorMaxLateral (m) from the line, but
//! not on it (kDoorMinLateral, m): doors are on the corridor walls, reached by a short edge.
constexpr double kDoorProgressMargin = 0.5;
constexpr double kDoorMaxLateral = 3.0;
constexpr double kDoorMinLateral = 0.05;

//! @brief Recomputes the derived fields: edge lengths, lamp progress and lateral offsets, mean
//! lamp spacing, doors left/right, id indices. Unknown references are skipped (the loader
//! reports them as errors). Returns warnings in the check_map format (using `map.source`):
//! lamp list not in increasing progress, lamp farther than kLampFarFromEdgeWarning from its
//! edge, lamp listed twice on an edge, edge from a node to itself, duplicate edges, zero-length
//! edges, nodes without edges.
std::vector<std::string> computeDerived(TopologicalMap& map);

//! @brief Checks that `node_id` exists and has a yaw, as a start or goal pose needs; `role`
//! names the use in the message (e.g. "start_node"). Returns "" when fine, else one message
//! in the check_map format, e.g.
//! "maps/x.yaml: nodes[2] (corner): yaw: missing, but start_node needs a node with a yaw".
std::string requireYaw(const TopologicalMap& map, const std::string& node_id,
                       const std::string& role);

}  // namespace ceiling_lamp_nav
