// Map file loading and validation (contract: interface.md, "Map file").
//
// Validation walks the whole document once and collects every problem rather than stopping at
// the first, so a user fixing a hand-written map with hundreds of lamps sees all of them at once.
// Messages follow the check_map format "FILE: <entry>: <key>: <what is wrong>" and quote the
// offending value; a " (line N)" suffix (1-based) points into the file.

#include "ceiling_lamp_nav/map/topological_map.h"

#include <yaml-cpp/yaml.h>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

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

//! Flow-style YAML text of a node, shortened: messages quote values, they do not dump subtrees.
std::string flowText(const YAML::Node& n, std::size_t max_len = 60)
{
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  std::string s = e.c_str() ? e.c_str() : "";
  std::replace(s.begin(), s.end(), '\n', ' ');
  if (s.size() > max_len)
    s = s.substr(0, max_len - 3) + "...";
  return s;
}

//! The offending value as a message quotes it: "abc", null, a list [...], a mapping {...}.
std::string describe(const YAML::Node& n)
{
  if (!n.IsDefined() || n.IsNull())
    return "no value (null)";
  if (n.IsScalar())
  {
    if (n.Tag() == "!")
      return "the quoted string \"" + n.Scalar() + "\"";
    return "\"" + n.Scalar() + "\"";
  }
  if (n.IsSequence())
    return "a list " + flowText(n);
  return "a mapping " + flowText(n);
}

std::string lineSuffix(const YAML::Mark& m)
{
  if (m.is_null() || m.line < 0)
    return "";
  return " (line " + std::to_string(m.line + 1) + ")";
}

//! Levenshtein distance, for "did you mean" hints on misspelt keys.
std::size_t editDistance(const std::string& a, const std::string& b)
{
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
  {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
    {
      const std::size_t up = row[j];
      row[j] = std::min({ row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1) });
      diag = up;
    }
  }
  return row[b.size()];
}

enum class NumberStatus
{
  Ok,
  NotANumber,
  NotFinite,
};

//! YAML 1.2 core-schema numbers, plain (unquoted) scalars only: "1.2" in quotes is a string.
NumberStatus parseNumber(const YAML::Node& n, double& out)
{
  if (!n.IsScalar() || n.Tag() == "!")
    return NumberStatus::NotANumber;
  const std::string& s = n.Scalar();
  static const std::set<std::string> kNonFinite = { ".inf",  ".Inf",  ".INF",  "+.inf", "+.Inf",
                                                     "+.INF", "-.inf", "-.Inf", "-.INF", ".nan",
                                                     ".NaN",  ".NAN" };
  if (kNonFinite.count(s))
    return NumberStatus::NotFinite;
  if (s.empty())
    return NumberStatus::NotANumber;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0')
    return NumberStatus::NotANumber;
  if (!std::isfinite(v))
    return NumberStatus::NotFinite;  // "inf", "nan", "1e999"
  out = v;
  return NumberStatus::Ok;
}

//! Collects the problems of one document and knows how to name things in messages.
class Validator
{
public:
  explicit Validator(std::string file) : file_(std::move(file)) {}

  void error(const std::string& entry, const std::string& key, const std::string& what,
             const YAML::Mark& mark = YAML::Mark::null_mark())
  {
    errors_.push_back(format(entry, key, what, mark));
  }
  void warn(const std::string& entry, const std::string& key, const std::string& what,
            const YAML::Mark& mark = YAML::Mark::null_mark())
  {
    warnings_.push_back(format(entry, key, what, mark));
  }

  //! Reports duplicate keys and unknown keys close to a known one; keeps the unknown ones.
  void checkKeys(const YAML::Node& m, const std::string& entry, const std::vector<std::string>& known,
                 UnknownKeys* unknown)
  {
    std::set<std::string> seen;
    for (auto it = m.begin(); it != m.end(); ++it)
    {
      if (!it->first.IsScalar())
        continue;
      const std::string k = it->first.Scalar();
      if (!seen.insert(k).second)
      {
        error(entry, k, "duplicate key (only the first is used)", it->first.Mark());
        continue;
      }
      if (std::find(known.begin(), known.end(), k) != known.end())
        continue;
      if (unknown)
        unknown->emplace_back(k, flowText(it->second, 4096));
      for (const auto& kk : known)
        if (editDistance(k, kk) <= (kk.size() > 3 ? 2u : 1u))
        {
          warn(entry, k, "unknown key, ignored (did you mean \"" + kk + "\"?)", it->first.Mark());
          break;
        }
    }
  }

  //! Required or optional number; returns false when absent or invalid (invalid is reported).
  bool number(const YAML::Node& m, const std::string& entry, const std::string& key, bool required,
              double& out)
  {
    const YAML::Node v = m[key];
    if (!v.IsDefined())
    {
      if (required)
        error(entry, key, "missing required key", m.Mark());
      return false;
    }
    const YAML::Mark mark = keyMark(m, key);
    switch (parseNumber(v, out))
    {
      case NumberStatus::Ok:
        return true;
      case NumberStatus::NotFinite:
        error(entry, key, "not a finite number: \"" + v.Scalar() + "\"", mark);
        return false;
      case NumberStatus::NotANumber:
        error(entry, key, "expected a number, got " + describe(v), mark);
        return false;
    }
    return false;
  }

  //! Number that must be > 0 (sizes, heights).
  bool positive(const YAML::Node& m, const std::string& entry, const std::string& key, bool required,
                double& out)
  {
    if (!number(m, entry, key, required, out))
      return false;
    if (out > 0.0)
      return true;
    error(entry, key, "must be positive, got \"" + m[key].Scalar() + "\"", keyMark(m, key));
    return false;
  }

  bool string(const YAML::Node& m, const std::string& entry, const std::string& key, bool required,
              std::string& out)
  {
    const YAML::Node v = m[key];
    if (!v.IsDefined())
    {
      if (required)
        error(entry, key, "missing required key", m.Mark());
      return false;
    }
    if (!v.IsScalar())
    {
      error(entry, key, "expected a string, got " + describe(v), keyMark(m, key));
      return false;
    }
    if (v.Scalar().empty())
    {
      error(entry, key, "must not be empty", keyMark(m, key));
      return false;
    }
    out = v.Scalar();
    return true;
  }

  static YAML::Mark keyMark(const YAML::Node& m, const std::string& key)
  {
    for (auto it = m.begin(); it != m.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key)
        return it->first.Mark();
    return m.Mark();
  }

  std::vector<std::string> errors_, warnings_;

private:
  std::string format(const std::string& entry, const std::string& key, const std::string& what,
                     const YAML::Mark& mark) const
  {
    std::string s = file_ + ": ";
    if (!entry.empty())
      s += entry + ": ";
    if (!key.empty())
      s += key + ": ";
    return s + what + lineSuffix(mark);
  }

  std::string file_;
};

//! (yaml-cpp throws from IsScalar() etc. on a key looked up but absent; test IsDefined first.)
bool definedScalar(const YAML::Node& n)
{
  return n.IsDefined() && n.IsScalar();
}

//! "lamps[3] (L04)" when the item has a usable id, else "lamps[3]".
std::string entryName(const std::string& list, std::size_t i, const YAML::Node& item, const char* id_key)
{
  std::string s = list + "[" + std::to_string(i) + "]";
  if (item.IsMap())
  {
    const YAML::Node id = item[id_key];
    if (definedScalar(id) && !id.Scalar().empty())
      s += " (" + id.Scalar() + ")";
  }
  return s;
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

//! The entry's kind of value, for "expected a list, got ..." messages.
//! (yaml-cpp: a node looked up in a const mapping may be a "zombie"; assigning one throws, so
//! nodes are only ever copy-constructed here.)
bool expectList(Validator& v, const YAML::Node& root, const std::string& key)
{
  const YAML::Node out = root[key];
  if (!out.IsDefined())
  {
    v.error("", key, "missing required key");
    return false;
  }
  if (out.IsNull())
    return true;  // "lamps:" with nothing: an empty list, legal though useless
  if (!out.IsSequence())
  {
    v.error("", key, "expected a list, got " + describe(out), Validator::keyMark(root, key));
    return false;
  }
  return true;
}

MapLoadResult validateDocument(const YAML::Node& root, const std::string& name)
{
  MapLoadResult result;
  Validator v(name);
  TopologicalMap map;
  map.source = name;

  if (!root.IsMap())
  {
    v.error("", "", "top level: expected a mapping with lamps, nodes and edges, got " + describe(root),
            root.Mark());
    result.errors = v.errors_;
    return result;
  }
  v.checkKeys(root, "", { "frame_id", "ceiling_height", "lamp_size", "lamps", "nodes", "edges" },
              &map.unknown_keys);

  // ---- top level scalars ----
  {
    std::string frame;
    if (v.string(root, "", "frame_id", false, frame))
    {
      map.frame_id = frame;
      if (frame[0] == '/')
        v.warn("", "frame_id", "\"" + frame + "\" starts with '/', which tf2 refuses in frame ids",
               Validator::keyMark(root, "frame_id"));
    }
  }
  bool have_height = false;
  double height = 0.0;
  if (root["ceiling_height"].IsDefined())
    have_height = v.positive(root, "", "ceiling_height", false, height);
  bool have_size = false, size_given = false;
  double def_len = 0.0, def_wid = 0.0;
  if (root["lamp_size"].IsDefined())
  {
    size_given = true;
    const YAML::Node ls = root["lamp_size"];
    if (!ls.IsMap())
      v.error("", "lamp_size", "expected a mapping {length: L, width: W}, got " + describe(ls),
              Validator::keyMark(root, "lamp_size"));
    else
    {
      v.checkKeys(ls, "lamp_size", { "length", "width" }, nullptr);
      const bool l = v.positive(ls, "lamp_size", "length", true, def_len);
      const bool w = v.positive(ls, "lamp_size", "width", true, def_wid);
      have_size = l && w;
    }
  }
  if (have_height)
    map.ceiling_height = height;
  if (have_size)
  {
    map.lamp_length = def_len;
    map.lamp_width = def_wid;
  }

  // ---- lamps ----
  const YAML::Node lamps = root["lamps"], nodes = root["nodes"], edges = root["edges"];
  const bool lamps_ok = expectList(v, root, "lamps");
  const bool nodes_ok = expectList(v, root, "nodes");
  const bool edges_ok = expectList(v, root, "edges");

  std::map<std::string, std::string> lamp_first;  // id -> entry that defined it first
  std::string first_without_z, first_without_len, first_without_wid;
  if (lamps_ok && lamps.IsSequence())
  {
    for (std::size_t i = 0; i < lamps.size(); ++i)
    {
      const YAML::Node item = lamps[i];
      const std::string entry = entryName("lamps", i, item, "id");
      if (!item.IsMap())
      {
        v.error(entry, "", "expected a mapping {id, x, y, yaw}, got " + describe(item), item.Mark());
        continue;
      }
      MapLamp lamp;
      v.checkKeys(item, entry, { "id", "x", "y", "z", "yaw", "length", "width" }, &lamp.unknown_keys);
      bool ok = v.string(item, entry, "id", true, lamp.id);
      if (ok)
      {
        auto ins = lamp_first.emplace(lamp.id, entry);
        if (!ins.second)
        {
          v.error(entry, "id", "duplicate id \"" + lamp.id + "\", already used by " + ins.first->second,
                  Validator::keyMark(item, "id"));
          ok = false;
        }
      }
      ok &= v.number(item, entry, "x", true, lamp.x);
      ok &= v.number(item, entry, "y", true, lamp.y);
      ok &= v.number(item, entry, "yaw", true, lamp.yaw);
      if (item["z"].IsDefined())
        ok &= v.number(item, entry, "z", false, lamp.z);
      else
      {
        if (first_without_z.empty())
          first_without_z = entry;
        lamp.z = height;
      }
      if (item["length"].IsDefined())
        ok &= v.positive(item, entry, "length", false, lamp.length);
      else
      {
        if (first_without_len.empty())
          first_without_len = entry;
        lamp.length = def_len;
      }
      if (item["width"].IsDefined())
        ok &= v.positive(item, entry, "width", false, lamp.width);
      else
      {
        if (first_without_wid.empty())
          first_without_wid = entry;
        lamp.width = def_wid;
      }
      if (ok)
        map.lamps.push_back(std::move(lamp));
    }
  }
  // The defaults are required only when some lamp relies on them; one message names the first.
  if (!root["ceiling_height"].IsDefined() && !first_without_z.empty())
    v.error("", "ceiling_height", "missing required key (" + first_without_z + " has no z)");
  if (!size_given && (!first_without_len.empty() || !first_without_wid.empty()))
  {
    const std::string who = !first_without_len.empty() ? first_without_len + " has no length"
                                                        : first_without_wid + " has no width";
    v.error("", "lamp_size", "missing required key (" + who + ")");
  }

  // ---- nodes ----
  std::map<std::string, std::string> node_first;
  if (nodes_ok && nodes.IsSequence())
  {
    for (std::size_t i = 0; i < nodes.size(); ++i)
    {
      const YAML::Node item = nodes[i];
      const std::string entry = entryName("nodes", i, item, "id");
      if (!item.IsMap())
      {
        v.error(entry, "", "expected a mapping {id, type, x, y}, got " + describe(item), item.Mark());
        continue;
      }
      static const std::vector<std::string> kKnown = { "id", "type", "x", "y", "yaw" };
      MapNode node;
      v.checkKeys(item, entry, kKnown, &node.unknown_keys);
      bool ok = v.string(item, entry, "id", true, node.id);
      if (ok)
      {
        auto ins = node_first.emplace(node.id, entry);
        if (!ins.second)
        {
          v.error(entry, "id", "duplicate id \"" + node.id + "\", already used by " + ins.first->second,
                  Validator::keyMark(item, "id"));
          ok = false;
        }
      }
      std::string type;
      if (v.string(item, entry, "type", true, type))
      {
        const auto t = parseNodeType(type);
        if (t)
          node.type = *t;
        else
        {
          v.error(entry, "type", "unknown node type \"" + type + "\" (expected one of " + kNodeTypeList + ")",
                  Validator::keyMark(item, "type"));
          ok = false;
        }
      }
      else
        ok = false;
      ok &= v.number(item, entry, "x", true, node.x);
      ok &= v.number(item, entry, "y", true, node.y);
      double yaw = 0.0;
      if (item["yaw"].IsDefined())
      {
        if (v.number(item, entry, "yaw", false, yaw))
          node.yaw = yaw;
        else
          ok = false;
      }
      if (ok)
        map.nodes.push_back(std::move(node));
    }
  }

  // ---- edges ----
  if (edges_ok && edges.IsSequence())
  {
    for (std::size_t i = 0; i < edges.size(); ++i)
    {
      const YAML::Node item = edges[i];
      const std::string entry = edgeEntryName(i, item);
      if (!item.IsMap())
      {
        v.error(entry, "", "expected a mapping {from, to, lamps}, got " + describe(item), item.Mark());
        continue;
      }
      MapEdge edge;
      v.checkKeys(item, entry, { "from", "to", "lamps" }, &edge.unknown_keys);
      bool ok = true;
      for (const char* end : { "from", "to" })
      {
        std::string id;
        if (!v.string(item, entry, end, true, id))
        {
          ok = false;
          continue;
        }
        // Only a node id that is nowhere in the file is unknown; a node entry with other
        // problems has been reported already.
        bool known = node_first.count(id) > 0;
        if (!known && nodes.IsDefined() && nodes.IsSequence())
          for (const auto& n : nodes)
            if (n.IsMap() && definedScalar(n["id"]) && n["id"].Scalar() == id)
              known = true;
        if (!known)
        {
          v.error(entry, end, "unknown node \"" + id + "\"", Validator::keyMark(item, end));
          ok = false;
        }
        (std::string(end) == "from" ? edge.from : edge.to) = id;
      }
      const YAML::Node el = item["lamps"];
      if (el.IsDefined() && !el.IsNull())
      {
        if (!el.IsSequence())
        {
          v.error(entry, "lamps", "expected a list of lamp ids, got " + describe(el),
                  Validator::keyMark(item, "lamps"));
          ok = false;
        }
        else
          for (std::size_t k = 0; k < el.size(); ++k)
          {
            const std::string key = "lamps[" + std::to_string(k) + "]";
            const YAML::Node l = el[k];
            if (!l.IsScalar() || l.Scalar().empty())
            {
              v.error(entry, key, "expected a lamp id, got " + describe(l), Validator::keyMark(item, "lamps"));
              ok = false;
              continue;
            }
            const std::string& id = l.Scalar();
            bool known = lamp_first.count(id) > 0;
            if (!known && lamps.IsDefined() && lamps.IsSequence())
              for (const auto& n : lamps)
                if (n.IsMap() && definedScalar(n["id"]) && n["id"].Scalar() == id)
                  known = true;
            if (!known)
            {
              v.error(entry, key, "unknown lamp \"" + id + "\"", l.Mark().is_null() ? item.Mark() : l.Mark());
              ok = false;
              continue;
            }
            edge.lamps.push_back(id);
          }
      }
      if (ok)
        map.edges.push_back(std::move(edge));
    }
  }

  result.warnings = v.warnings_;
  result.errors = v.errors_;
  if (result.errors.empty())
  {
    auto w = computeDerived(map);
    result.warnings.insert(result.warnings.end(), w.begin(), w.end());
    result.map = std::move(map);
  }
  return result;
}

//! True when the text has nothing but blanks, comments and document markers.
bool hasNoContent(const std::string& text)
{
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
  {
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#')
      continue;
    const std::string t = line.substr(b, line.find_last_not_of(" \t\r") - b + 1);
    if (t == "---" || t == "..." || t == "~" || t == "null")
      continue;
    return false;
  }
  return true;
}

}  // namespace

MapLoadResult loadMapFromString(const std::string& yaml_text, const std::string& name)
{
  MapLoadResult r;
  std::vector<YAML::Node> docs;
  try
  {
    docs = YAML::LoadAll(yaml_text);
  }
  catch (const YAML::Exception& e)
  {
    std::string where;
    if (!e.mark.is_null())
      where = " at line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
    r.errors.push_back(name + ": not valid YAML: " + e.msg + where);
    return r;
  }
  if (docs.empty() || (hasNoContent(yaml_text) && std::all_of(docs.begin(), docs.end(), [](const YAML::Node& d) {
                         return d.IsNull();
                       })))
  {
    r.errors.push_back(name + ": file is empty");
    return r;
  }
  if (docs.size() > 1)
  {
    r.errors.push_back(name + ": holds " + std::to_string(docs.size()) +
                       " YAML documents; a map file is a single document");
    return r;
  }
  try
  {
    return validateDocument(docs[0], name);
  }
  catch (const YAML::Exception& e)
  {
    // yaml-cpp throws on odd content (e.g. non-scalar keys) during conversion; report, never crash.
    r.errors.push_back(name + ": cannot interpret the YAML: " + e.msg);
    return r;
  }
}

MapLoadResult loadMap(const std::string& path)
{
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
  {
    MapLoadResult r;
    r.errors.push_back(path + ": cannot open: " + std::strerror(EISDIR));
    return r;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    const int err = errno;
    MapLoadResult r;
    r.errors.push_back(path + ": cannot open: " + std::strerror(err ? err : ENOENT));
    return r;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
  {
    const int err = errno;
    MapLoadResult r;
    r.errors.push_back(path + ": cannot read: " + std::strerror(err ? err : EIO));
    return r;
  }
  return loadMapFromString(text.str(), path);
}

}  // namespace ceiling_lamp_nav
