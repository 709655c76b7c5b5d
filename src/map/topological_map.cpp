// Map file loading and validation (contract: interface.md, "Map file").
//
// Validation walks the whole document once and collects every problem rather than stopping at
// the first, so a user fixing a hand-written map with hundreds of lamps sees all of them at once.
// Messages follow the check_map format "FILE: <entry>: <key>: <what is wrong> (line N)" of the
// package's YAML layer (config/yaml_reader.h) and quote the offending value.

#include "ceiling_lamp_nav/map/topological_map.h"

#include "ceiling_lamp_nav/config/yaml_reader.h"

#include <algorithm>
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
      s += " (" + f.Scalar() + " -> " + t.Scalar() + ")";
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
    root_.checkKeys({ "frame_id", "ceiling_height", "lamp_size", "lamps", "nodes", "edges" },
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
        root_.warn("frame_id", "\"" + frame + "\" starts with '/', which tf2 refuses in frame ids");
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
    item.error("id", "duplicate id \"" + id + "\", already used by " + ins.first->second);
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
        item.error("type", "unknown node type \"" + type + "\" (expected one of " + kNodeTypeList + ")");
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
    item.error(end, "unknown node \"" + id + "\"");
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
        item.error(key, "unknown lamp \"" + id + "\"", l.Mark().is_null() ? item.node().Mark() : l.Mark());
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
    problems.fileError("cannot interpret the YAML: " + e.msg);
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
