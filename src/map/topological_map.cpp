// Map file loading and validation (contract: interface.md, "Map file").
//
// Validation walks the whole document once and collects every problem rather than stopping at
// the first, so a user fixing a hand-written map with hundreds of lamps sees all of them at once.
// Messages follow the check_map format "FILE: <entry>: <key>: <what is wrong> (line N)" of the
// package's YAML layer (config/yaml_reader.h) and quote the offending value.

#include "ceiling_lamp_nav/map/topological_map.h"

#include "ceiling_lamp_nav/config/text_format.h"
#include "ceiling_lamp_nav/config/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace ceiling_lamp_nav
{

const char* toString(NodeType t)
{
  switch (t)
  {
    case NodeType::Corridor:
      return "corridor";
    case NodeType::TJunction:
      return "t_junction";
    case NodeType::Corner:
      return "corner";
    case NodeType::EndCorridor:
      return "end_corridor";
    case NodeType::Door:
      return "door";
    case NodeType::Room:
      return "room";
  }
  return "unknown";
}

std::optional<NodeType> parseNodeType(const std::string& s)
{
  for (NodeType t : { NodeType::Corridor, NodeType::TJunction, NodeType::Corner, NodeType::EndCorridor,
                      NodeType::Door, NodeType::Room })
    if (s == toString(t))
      return t;
  return std::nullopt;
}

namespace
{

const char* const kNodeTypeList = "corridor, t_junction, corner, end_corridor, door, room";

//! (yaml-cpp throws from IsScalar() etc. on a key looked up but absent; test IsDefined first.)
bool definedScalar(const YAML::Node& n)
{
  return n.IsDefined() && n.IsScalar();
}

std::string edgeEntryName(std::size_t i, const YAML::Node& item)
{
  std::string s = "edges[" + std::to_string(i) + "]";
  if (item.IsMap())
  {
    const YAML::Node f = item["from"], t = item["to"];
    const bool fok = definedScalar(f) && !f.Scalar().empty();
    const bool tok = definedScalar(t) && !t.Scalar().empty();
    if (fok && tok)
      s += " (" + printableExcerpt(f.Scalar(), 24) + " -> " + printableExcerpt(t.Scalar(), 24) + ")";
  }
  return s;
}

//! Whether an id appears as `id` of some mapping of the list (a list entry with other problems
//! still defines its id for the references to it).
bool idInList(const YAML::Node& list, const std::string& id)
{
  if (!list.IsDefined() || !list.IsSequence())
    return false;
  for (const auto& n : list)
    if (n.IsMap() && definedScalar(n["id"]) && n["id"].Scalar() == id)
      return true;
  return false;
}

double cross(const std::pair<double, double>& o, const std::pair<double, double>& a, const std::pair<double, double>& b)
{
  return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
}

//! Whether segments ab and cd share a point (touching counts).
bool segmentsMeet(const std::pair<double, double>& a, const std::pair<double, double>& b,
                  const std::pair<double, double>& c, const std::pair<double, double>& d)
{
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const std::pair<double, double>& p, const std::pair<double, double>& q,
               const std::pair<double, double>& r, double c) {
    return c == 0.0 && std::min(p.first, q.first) <= r.first && r.first <= std::max(p.first, q.first) &&
           std::min(p.second, q.second) <= r.second && r.second <= std::max(p.second, q.second);
  };
  return on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4);
}

//! "" for a simple polygon with area; else what is wrong (O(n^2): obstacle polygons are small).
std::string polygonProblem(const std::vector<std::pair<double, double>>& p)
{
  const std::size_t n = p.size();
  bool one_line = p[0] != p[1];  // (coinciding points are reported below)
  for (std::size_t i = 2; i < n; ++i)
    one_line = one_line && cross(p[0], p[1], p[i]) == 0.0;
  if (one_line)
    return "all points lie on one line (no area)";
  for (std::size_t i = 0; i < n; ++i)
  {
    const auto& prev = p[(i + n - 1) % n];
    const auto& next = p[(i + 1) % n];
    if (p[i] == next)
      return "points " + std::to_string(i) + " and " + std::to_string((i + 1) % n) + " coincide";
    const double back = (prev.first - p[i].first) * (next.first - p[i].first) +
                        (prev.second - p[i].second) * (next.second - p[i].second);
    if (cross(p[i], prev, next) == 0.0 && back > 0.0)
      return "the outline folds back on itself at point " + std::to_string(i);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j)
    {
      if (i == 0 && j == n - 1)
        continue;  // neighbours through the closing side
      if (segmentsMeet(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n]))
        return "self-intersecting: side " + std::to_string(i) + "-" + std::to_string((i + 1) % n) + " meets side " +
               std::to_string(j) + "-" + std::to_string((j + 1) % n);
    }
  return "";
}

//! One pass over a map document, collecting every problem.
class MapReader
{
public:
  MapReader(const YAML::Node& root, YamlProblems& problems) : root_(root, "", problems), p_(problems) {}

  std::optional<TopologicalMap> read(const std::string& name)
  {
    map_.source = name;
    if (!root_.isMap())
    {
      p_.error("", "", "top level: expected a mapping with lamps, nodes and edges, got " + describeYaml(root_.node()),
               root_.node().Mark());
      return std::nullopt;
    }
    root_.checkKeys({ "frame_id", "ceiling_height", "lamp_size", "lamps", "nodes", "edges", "obstacles" },
                    UnknownKeyPolicy::WarnIfClose, &map_.unknown_keys);
    readTopLevel();
    lamps_ = root_.child("lamps");
    nodes_ = root_.child("nodes");
    const bool lamps_ok = expectList("lamps"), nodes_ok = expectList("nodes"), edges_ok = expectList("edges");
    if (lamps_ok && lamps_.IsSequence())
      for (std::size_t i = 0; i < lamps_.size(); ++i)
        readLamp(i, lamps_[i]);
    requireDefaults();
    if (nodes_ok && nodes_.IsSequence())
      for (std::size_t i = 0; i < nodes_.size(); ++i)
        readNode(i, nodes_[i]);
    const YAML::Node edges = root_.child("edges");
    if (edges_ok && edges.IsSequence())
      for (std::size_t i = 0; i < edges.size(); ++i)
        readEdge(i, edges[i]);
    readObstacles();
    if (!p_.ok())
      return std::nullopt;
    return map_;
  }

private:
  void readTopLevel()
  {
    std::string frame;
    if (root_.string("frame_id", frame))
    {
      map_.frame_id = frame;
      if (frame[0] == '/')
        root_.warn("frame_id", quotedExcerpt(frame) + " starts with '/', which tf2 refuses in frame ids");
    }
    if (root_.has("ceiling_height") && root_.number("ceiling_height", height_, false, NumberRule::positive()))
      map_.ceiling_height = height_;
    if (!root_.has("lamp_size"))
      return;
    size_given_ = true;
    const YAML::Node ls = root_.child("lamp_size");
    if (!ls.IsMap())
    {
      root_.error("lamp_size", "expected a mapping {length: L, width: W}, got " + describeYaml(ls));
      return;
    }
    const YamlMap size(ls, "lamp_size", p_);
    size.checkKeys({ "length", "width" }, UnknownKeyPolicy::WarnIfClose);
    const bool l = size.number("length", def_len_, true, NumberRule::positive());
    const bool w = size.number("width", def_wid_, true, NumberRule::positive());
    if (l && w)
    {
      map_.lamp_length = def_len_;
      map_.lamp_width = def_wid_;
    }
  }

  //! "lamps:" with nothing is an empty list, legal though useless.
  bool expectList(const std::string& key)
  {
    const YAML::Node out = root_.child(key);
    if (!out.IsDefined())
    {
      p_.error("", key, "missing required key");
      return false;
    }
    if (out.IsNull())
      return true;
    if (!out.IsSequence())
    {
      root_.error(key, "expected a list, got " + describeYaml(out));
      return false;
    }
    return true;
  }

  //! A unique id for `first` (lamps or nodes); false (reported) when duplicate.
  bool uniqueId(const YamlMap& item, const std::string& id, std::map<std::string, std::string>& first)
  {
    auto ins = first.emplace(id, item.entry());
    if (ins.second)
      return true;
    item.error("id", "duplicate id " + quotedExcerpt(id) + ", already used by " + ins.first->second);
    return false;
  }

  //! An optional positive size or height; the map's default (and who relies on it) otherwise.
  bool sizeOrDefault(const YamlMap& item, const std::string& key, double def, double& out, std::string& first_without,
                     bool positive)
  {
    if (item.has(key))
      return positive ? item.number(key, out, false, NumberRule::positive()) : item.number(key, out);
    if (first_without.empty())
      first_without = item.entry();
    out = def;
    return true;
  }

  void readLamp(std::size_t i, const YAML::Node& node)
  {
    const YamlMap item(node, yamlListEntryName("lamps", i, node, "id"), p_);
    if (!node.IsMap())
    {
      p_.error(item.entry(), "", "expected a mapping {id, x, y, yaw}, got " + describeYaml(node), node.Mark());
      return;
    }
    MapLamp lamp;
    item.checkKeys({ "id", "x", "y", "z", "yaw", "length", "width" }, UnknownKeyPolicy::WarnIfClose, &lamp.unknown_keys);
    bool ok = item.string("id", lamp.id, true) && uniqueId(item, lamp.id, lamp_first_);
    ok &= item.number("x", lamp.x, true);
    ok &= item.number("y", lamp.y, true);
    ok &= item.number("yaw", lamp.yaw, true);
    ok &= sizeOrDefault(item, "z", height_, lamp.z, first_without_z_, false);
    ok &= sizeOrDefault(item, "length", def_len_, lamp.length, first_without_len_, true);
    ok &= sizeOrDefault(item, "width", def_wid_, lamp.width, first_without_wid_, true);
    if (ok)
      map_.lamps.push_back(std::move(lamp));
  }

  //! The defaults are required only when some lamp relies on them; one message names the first.
  void requireDefaults()
  {
    if (!root_.has("ceiling_height") && !first_without_z_.empty())
      p_.error("", "ceiling_height", "missing required key (" + first_without_z_ + " has no z)");
    if (!size_given_ && (!first_without_len_.empty() || !first_without_wid_.empty()))
    {
      const std::string who = !first_without_len_.empty() ? first_without_len_ + " has no length"
                                                          : first_without_wid_ + " has no width";
      p_.error("", "lamp_size", "missing required key (" + who + ")");
    }
  }

  void readNode(std::size_t i, const YAML::Node& node)
  {
    const YamlMap item(node, yamlListEntryName("nodes", i, node, "id"), p_);
    if (!node.IsMap())
    {
      p_.error(item.entry(), "", "expected a mapping {id, type, x, y}, got " + describeYaml(node), node.Mark());
      return;
    }
    MapNode n;
    item.checkKeys({ "id", "type", "x", "y", "yaw" }, UnknownKeyPolicy::WarnIfClose, &n.unknown_keys);
    bool ok = item.string("id", n.id, true) && uniqueId(item, n.id, node_first_);
    std::string type;
    if (item.string("type", type, true))
    {
      const auto t = parseNodeType(type);
      if (t)
        n.type = *t;
      else
      {
        item.error("type", "unknown node type " + quotedExcerpt(type) + " (expected one of " + kNodeTypeList + ")");
        ok = false;
      }
    }
    else
      ok = false;
    ok &= item.number("x", n.x, true);
    ok &= item.number("y", n.y, true);
    double yaw = 0.0;
    if (item.has("yaw"))
    {
      if (item.number("yaw", yaw))
        n.yaw = yaw;
      else
        ok = false;
    }
    if (ok)
      map_.nodes.push_back(std::move(n));
  }

  //! `from` / `to`: a node id that is nowhere in the file is unknown; a node entry with other
  //! problems has been reported already.
  bool readEdgeEnd(const YamlMap& item, const char* end, std::string& id)
  {
    if (!item.string(end, id, true))
      return false;
    if (node_first_.count(id) || idInList(nodes_, id))
      return true;
    item.error(end, "unknown node " + quotedExcerpt(id));
    return false;
  }

  bool readEdgeLamps(const YamlMap& item, MapEdge& edge)
  {
    const YAML::Node el = item.child("lamps");
    if (!el.IsDefined() || el.IsNull())
      return true;
    if (!el.IsSequence())
    {
      item.error("lamps", "expected a list of lamp ids, got " + describeYaml(el));
      return false;
    }
    bool ok = true;
    for (std::size_t k = 0; k < el.size(); ++k)
    {
      const std::string key = "lamps[" + std::to_string(k) + "]";
      const YAML::Node l = el[k];
      if (!l.IsScalar() || l.Scalar().empty())
      {
        item.error(key, "expected a lamp id, got " + describeYaml(l), item.keyMark("lamps"));
        ok = false;
        continue;
      }
      const std::string& id = l.Scalar();
      if (!lamp_first_.count(id) && !idInList(lamps_, id))
      {
        item.error(key, "unknown lamp " + quotedExcerpt(id), l.Mark().is_null() ? item.node().Mark() : l.Mark());
        ok = false;
        continue;
      }
      edge.lamps.push_back(id);
    }
    return ok;
  }

  void readEdge(std::size_t i, const YAML::Node& node)
  {
    const YamlMap item(node, edgeEntryName(i, node), p_);
    if (!node.IsMap())
    {
      p_.error(item.entry(), "", "expected a mapping {from, to, lamps}, got " + describeYaml(node), node.Mark());
      return;
    }
    MapEdge edge;
    item.checkKeys({ "from", "to", "lamps" }, UnknownKeyPolicy::WarnIfClose, &edge.unknown_keys);
    bool ok = readEdgeEnd(item, "from", edge.from);
    ok &= readEdgeEnd(item, "to", edge.to);
    ok &= readEdgeLamps(item, edge);
    if (ok)
      map_.edges.push_back(std::move(edge));
  }

  //! The optional top-level `obstacles` list (absent or null: none).
  void readObstacles()
  {
    const YAML::Node list = root_.child("obstacles");
    if (!list.IsDefined() || list.IsNull())
      return;
    if (!list.IsSequence())
    {
      root_.error("obstacles", "expected a list of {id, polygon: [[x, y], ...]}, got " + describeYaml(list));
      return;
    }
    std::map<std::string, std::string> first;
    for (std::size_t i = 0; i < list.size(); ++i)
      readObstacle(i, list[i], first);
  }

  void readObstacle(std::size_t i, const YAML::Node& node, std::map<std::string, std::string>& first)
  {
    const YamlMap item(node, yamlListEntryName("obstacles", i, node, "id"), p_);
    if (!node.IsMap())
    {
      p_.error(item.entry(), "", "expected a mapping {id, polygon: [[x, y], ...]}, got " + describeYaml(node),
               node.Mark());
      return;
    }
    MapObstacle ob;
    item.checkKeys({ "id", "polygon" }, UnknownKeyPolicy::WarnIfClose, &ob.unknown_keys);
    bool ok = item.string("id", ob.id, true) && uniqueId(item, ob.id, first);
    ok &= readPolygon(item, ob.polygon);
    if (ok)
      map_.obstacles.push_back(std::move(ob));
  }

  //! At least 3 points, each a pair of finite numbers, forming a simple polygon of some area.
  bool readPolygon(const YamlMap& item, std::vector<std::pair<double, double>>& polygon)
  {
    const YAML::Node pl = item.child("polygon");
    if (!pl.IsDefined())
    {
      item.error("polygon", "missing required key");
      return false;
    }
    if (!pl.IsSequence() || pl.size() < 3)
    {
      item.error("polygon", "expected a list of at least 3 points [x, y], got " + describeYaml(pl),
                 item.keyMark("polygon"));
      return false;
    }
    bool ok = true;
    for (std::size_t k = 0; k < pl.size(); ++k)
    {
      const YAML::Node pt = pl[k];
      double x = 0.0, y = 0.0;
      const bool pair = pt.IsSequence() && pt.size() == 2;
      if (!pair || parseYamlNumber(pt[0], &x) != true || parseYamlNumber(pt[1], &y) != true)
      {
        const YAML::Mark mark = pt.Mark().is_null() ? item.keyMark("polygon") : pt.Mark();
        item.error("polygon[" + std::to_string(k) + "]", "expected a point [x, y] of finite numbers, got " +
                   describeYaml(pt), mark);
        ok = false;
        continue;
      }
      polygon.emplace_back(x, y);
    }
    if (!ok)
      return false;
    const std::string shape = polygonProblem(polygon);
    if (!shape.empty())
      item.error("polygon", shape, item.keyMark("polygon"));
    return shape.empty();
  }

  YamlMap root_;
  YamlProblems& p_;
  TopologicalMap map_;
  YAML::Node lamps_, nodes_;
  double height_ = 0.0, def_len_ = 0.0, def_wid_ = 0.0;
  bool size_given_ = false;
  std::map<std::string, std::string> lamp_first_, node_first_;  // id -> entry that defined it first
  std::string first_without_z_, first_without_len_, first_without_wid_;
};

MapLoadResult resultOf(const YamlProblems& problems, std::optional<TopologicalMap> map)
{
  MapLoadResult r;
  r.errors = problems.errors();
  r.warnings = problems.warnings();
  if (r.errors.empty() && map)
  {
    auto w = computeDerived(*map);
    r.warnings.insert(r.warnings.end(), w.begin(), w.end());
    r.map = std::move(map);
  }
  return r;
}

}  // namespace

MapLoadResult loadMapFromString(const std::string& yaml_text, const std::string& name)
{
  YamlProblems problems(name);
  const YAML::Node root = parseYamlDocument(yaml_text, problems);
  if (!root.IsDefined())
    return resultOf(problems, std::nullopt);
  try
  {
    MapReader reader(root, problems);
    std::optional<TopologicalMap> map = reader.read(name);
    return resultOf(problems, std::move(map));
  }
  catch (const YAML::Exception& e)
  {
    // yaml-cpp throws on odd content during conversion; report, never crash.
    problems.fileError("cannot interpret the YAML: " + printableExcerpt(e.msg, 120));
    return resultOf(problems, std::nullopt);
  }
}

MapLoadResult loadMap(const std::string& path)
{
  YamlProblems problems(path);
  const std::optional<std::string> text = readTextFile(path, problems);
  if (!text)
    return resultOf(problems, std::nullopt);
  return loadMapFromString(*text, path);
}

}  // namespace ceiling_lamp_nav
