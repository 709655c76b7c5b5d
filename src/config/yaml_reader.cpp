#include "ceiling_lamp_nav/config/yaml_reader.h"

#include "ceiling_lamp_nav/config/text_format.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

namespace ceiling_lamp_nav
{

namespace
{
std::string lineSuffix(const YAML::Mark& m)
{
  if (m.is_null() || m.line < 0)
    return "";
  return " (line " + std::to_string(m.line + 1) + ")";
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

std::string numberText(double v)
{
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}
}  // namespace

// --- YamlProblems ---------------------------------------------------------------------------------

std::string YamlProblems::format(const std::string& file, const std::string& entry, const std::string& key,
                                 const std::string& what, const YAML::Mark& mark)
{
  // Entries and keys may come from the file (ids, unknown keys): short and printable, as values.
  std::string s = file + ": ";
  if (!entry.empty())
    s += printableExcerpt(entry, 100) + ": ";
  if (!key.empty())
    s += printableExcerpt(key) + ": ";
  return s + what + lineSuffix(mark);
}

void YamlProblems::error(const std::string& entry, const std::string& key, const std::string& what,
                         const YAML::Mark& mark)
{
  errors_.push_back(format(file_, entry, key, what, mark));
}

void YamlProblems::warn(const std::string& entry, const std::string& key, const std::string& what,
                        const YAML::Mark& mark)
{
  warnings_.push_back(format(file_, entry, key, what, mark));
}

std::string YamlProblems::joinedErrors() const
{
  std::string all;
  for (const std::string& e : errors_)
    all += (all.empty() ? "" : "\n") + e;
  return all;
}

// --- values in messages ---------------------------------------------------------------------------

std::string flowYaml(const YAML::Node& n, std::size_t max_len)
{
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  std::string s = e.c_str() ? e.c_str() : "";
  std::replace(s.begin(), s.end(), '\n', ' ');
  return printableExcerpt(s, max_len);
}

std::string describeYaml(const YAML::Node& n)
{
  if (!n.IsDefined() || n.IsNull())
    return "no value (null)";
  if (n.IsScalar())
  {
    if (n.Tag() == "!")
      return "the quoted string " + quotedExcerpt(n.Scalar());
    return quotedExcerpt(n.Scalar());
  }
  if (n.IsSequence())
    return "a list " + flowYaml(n);
  return "a mapping " + flowYaml(n);
}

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

std::string closestKey(const std::string& key, const std::vector<std::string>& known)
{
  for (const auto& k : known)
    if (editDistance(key, k) <= (k.size() > 3 ? 2u : 1u))
      return k;
  return "";
}

// --- files and documents --------------------------------------------------------------------------

std::optional<std::string> readTextFile(const std::string& path, YamlProblems& problems)
{
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
  {
    problems.fileError(std::string("cannot open: ") + std::strerror(EISDIR));
    return std::nullopt;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    const int err = errno;
    problems.fileError(std::string("cannot open: ") + std::strerror(err ? err : ENOENT));
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
  {
    const int err = errno;
    problems.fileError(std::string("cannot read: ") + std::strerror(err ? err : EIO));
    return std::nullopt;
  }
  return text.str();
}

namespace
{

//! Documents counted before parseYamlDocument gives up.
constexpr int kMaxYamlDocuments = 16;

//! Ignores the events: only the documents are counted.
class DocumentCounter : public YAML::EventHandler
{
public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

//! The documents of `text`, at most kMaxYamlDocuments: yaml-cpp 0.7's LoadAll never returns on a
//! ',' outside a flow collection (it reads empty documents forever). Throws as LoadAll does.
int countYamlDocuments(const std::string& text)
{
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentCounter counter;
  int n = 0;
  while (n < kMaxYamlDocuments && parser.HandleNextDocument(counter))
    ++n;
  return n;
}

//! Whether `text` needs its documents counted: a document marker ("---" or "...") at the start of a
//! line other than the first, or a ',' as its first token (comments and blanks skipped), which
//! yaml-cpp 0.7 reads as endless empty documents. Every other text holds one document at most.
bool mayHoldSeveralDocuments(const std::string& text)
{
  if (text.find("\n---") != std::string::npos || text.find("\n...") != std::string::npos || text.rfind("...", 0) == 0)
    return true;
  std::size_t i = 0;
  while (i < text.size())
  {
    const char c = text[i];
    if (c == '#')
      i = text.find('\n', i) == std::string::npos ? text.size() : text.find('\n', i);
    else if (c == ' ' || c == '\t' || c == '\r' || c == '\n')
      ++i;
    else
      return c == ',';
  }
  return false;
}

}  // namespace

YAML::Node parseYamlDocument(const std::string& text, YamlProblems& problems, bool allow_empty)
{
  // Binary or wrongly encoded content would reach the messages as raw bytes (a scalar quoted in
  // "expected a mapping", or a byte in the parser's message): refused here, in one line.
  const std::string not_text = describeNonText(text);
  if (!not_text.empty())
  {
    problems.fileError("not valid YAML text: " + not_text);
    return YAML::Node(YAML::NodeType::Undefined);
  }
  std::vector<YAML::Node> docs;
  int count = 0;
  try
  {
    // one pass for the usual file; documents are counted first only where a marker may start a second
    count = mayHoldSeveralDocuments(text) ? countYamlDocuments(text) : 1;
    if (count == 1)
      docs.push_back(YAML::Load(text));
    else
      docs.resize(static_cast<std::size_t>(count));
  }
  catch (const YAML::Exception& e)
  {
    std::string where;
    if (!e.mark.is_null())
      where = " at line " + std::to_string(e.mark.line + 1) + ", column " + std::to_string(e.mark.column + 1);
    problems.fileError("not valid YAML: " + printableExcerpt(e.msg, 120) + where);
    return YAML::Node(YAML::NodeType::Undefined);
  }
  if (docs.empty() ||
      (hasNoContent(text) && std::all_of(docs.begin(), docs.end(), [](const YAML::Node& d) { return d.IsNull(); })))
  {
    if (allow_empty)
      return YAML::Node(YAML::NodeType::Null);
    problems.fileError("file is empty");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  if (count >= kMaxYamlDocuments)
  {
    problems.fileError("holds " + std::to_string(count) + " or more YAML documents (a stray ',' outside brackets "
                       "reads as endless empty ones); the file must be a single document");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  if (docs.size() > 1)
  {
    problems.fileError("holds " + std::to_string(docs.size()) + " YAML documents; the file must be a single document");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return docs[0];
}

YAML::Node loadYamlFile(const std::string& path, YamlProblems& problems, bool allow_empty)
{
  const std::optional<std::string> text = readTextFile(path, problems);
  if (!text)
    return YAML::Node(YAML::NodeType::Undefined);
  return parseYamlDocument(*text, problems, allow_empty);
}

std::optional<bool> parseYamlNumber(const YAML::Node& n, double* out)
{
  if (!n.IsDefined() || !n.IsScalar() || n.Tag() == "!")
    return std::nullopt;
  const std::string& s = n.Scalar();
  static const std::set<std::string> kNonFinite = { ".inf",  ".Inf",  ".INF",  "+.inf", "+.Inf",
                                                     "+.INF", "-.inf", "-.Inf", "-.INF", ".nan",
                                                     ".NaN",  ".NAN" };
  if (kNonFinite.count(s))
    return false;
  if (s.empty())
    return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0')
    return std::nullopt;
  if (!std::isfinite(v))
    return false;  // "inf", "nan", "1e999"
  *out = v;
  return true;
}

// --- number rules ---------------------------------------------------------------------------------

NumberRule NumberRule::positive()
{
  return { "positive", [](double v) { return v > 0.0; } };
}

NumberRule NumberRule::nonNegative()
{
  return { ">= 0", [](double v) { return v >= 0.0; } };
}

NumberRule NumberRule::fraction()
{
  return interval(0.0, 1.0);
}

NumberRule NumberRule::interval(double lo, double hi, bool lo_open, bool hi_open)
{
  NumberRule r;
  r.need = std::string("in ") + (lo_open ? "(" : "[") + numberText(lo) + ", " + numberText(hi) + (hi_open ? ")" : "]");
  r.ok = [=](double v) { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); };
  return r;
}

// --- YamlMap ----------------------------------------------------------------------------------------

YamlMap::YamlMap(const YAML::Node& node, std::string entry, YamlProblems& problems)
  : node_(node), entry_(std::move(entry)), problems_(&problems)
{
}

YAML::Node YamlMap::child(const std::string& key) const
{
  if (!node_.IsDefined() || !node_.IsMap())
    return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node c = node_[key];
  return c.IsDefined() ? c : YAML::Node(YAML::NodeType::Undefined);
}

YAML::Mark YamlMap::keyMark(const std::string& key) const
{
  if (node_.IsDefined() && node_.IsMap())
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key)
        return it->first.Mark();
  return node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark();
}

YamlMap YamlMap::mapping(const std::string& key) const
{
  const std::string name = entry_.empty() ? key : entry_ + "." + key;
  const YAML::Node c = child(key);
  if (c.IsDefined() && !c.IsNull() && !c.IsMap())
  {
    error(key, "expected a mapping, got " + describeYaml(c));
    return YamlMap(YAML::Node(YAML::NodeType::Undefined), name, *problems_);
  }
  return YamlMap(c, name, *problems_);
}

void YamlMap::checkKeys(const std::vector<std::string>& known, UnknownKeyPolicy policy,
                        std::vector<std::pair<std::string, std::string>>* unknown) const
{
  if (!node_.IsDefined() || !node_.IsMap())
    return;
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it)
  {
    if (!it->first.IsScalar())
    {
      error("", "a key is not a plain name: " + describeYaml(it->first), it->first.Mark());
      continue;
    }
    const std::string k = it->first.Scalar();
    if (!seen.insert(k).second)
    {
      error(k, "duplicate key (only the first is used)", it->first.Mark());
      continue;
    }
    if (std::find(known.begin(), known.end(), k) != known.end())
      continue;
    const std::string near = closestKey(k, known);
    if (policy == UnknownKeyPolicy::Error)
    {
      std::string list;
      for (const auto& a : known)
        list += (list.empty() ? "" : ", ") + a;
      error(k, near.empty() ? "unknown key (expected one of: " + list + ")" : "unknown key (did you mean \"" + near + "\"?)",
            it->first.Mark());
      continue;
    }
    if (unknown)
      unknown->emplace_back(k, flowYaml(it->second, 4096));
    if (!near.empty())
      problems_->warn(entry_, k, "unknown key, ignored (did you mean \"" + near + "\"?)", it->first.Mark());
  }
}

bool YamlMap::number(const std::string& key, double& out, bool required, const NumberRule& rule) const
{
  const YAML::Node v = child(key);
  if (!v.IsDefined())
  {
    if (required)
      error(key, "missing required key", node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark());
    return false;
  }
  double value = 0.0;
  const std::optional<bool> parsed = parseYamlNumber(v, &value);
  if (!parsed)
  {
    error(key, "expected a number, got " + describeYaml(v));
    return false;
  }
  if (!*parsed)
  {
    error(key, "not a finite number: " + quotedExcerpt(v.Scalar()));
    return false;
  }
  if (rule.ok && !rule.ok(value))
  {
    error(key, "must be " + rule.need + ", got " + describeYaml(v));
    return false;
  }
  out = value;
  return true;
}

double YamlMap::numberOr(const std::string& key, double def, const NumberRule& rule) const
{
  double v = def;
  return number(key, v, false, rule) ? v : def;
}

bool YamlMap::integer(const std::string& key, long long& out, bool required, const NumberRule& rule) const
{
  double v = 0.0;
  if (!number(key, v, required, rule))
    return false;
  if (v != std::floor(v) || std::abs(v) > 9.0e15)
  {
    error(key, "expected an integer, got " + describeYaml(child(key)));
    return false;
  }
  out = static_cast<long long>(v);
  return true;
}

bool YamlMap::string(const std::string& key, std::string& out, bool required, bool allow_empty) const
{
  const YAML::Node v = child(key);
  if (!v.IsDefined())
  {
    if (required)
      error(key, "missing required key", node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark());
    return false;
  }
  if (!v.IsScalar())
  {
    error(key, "expected a string, got " + describeYaml(v));
    return false;
  }
  if (v.Scalar().empty() && !allow_empty)
  {
    error(key, "must not be empty");
    return false;
  }
  out = v.Scalar();
  return true;
}

std::string YamlMap::stringOr(const std::string& key, const std::string& def) const
{
  std::string s = def;
  return string(key, s, false, true) ? s : def;
}

bool YamlMap::boolean(const std::string& key, bool& out, bool required) const
{
  const YAML::Node v = child(key);
  if (!v.IsDefined())
  {
    if (required)
      error(key, "missing required key", node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark());
    return false;
  }
  bool value = false;
  bool ok = v.IsScalar() && v.Tag() != "!";
  if (ok)
  {
    try
    {
      value = v.as<bool>();
    }
    catch (const YAML::Exception&)
    {
      ok = false;
    }
  }
  if (!ok)
  {
    error(key, "expected true or false, got " + describeYaml(v));
    return false;
  }
  out = value;
  return true;
}

bool YamlMap::booleanOr(const std::string& key, bool def) const
{
  bool b = def;
  return boolean(key, b) ? b : def;
}

std::optional<double> YamlMap::angle(const std::string& key) const
{
  const bool rad = has(key), deg = has(key + "_deg");
  if (rad && deg)
    error(key, "give either " + key + " (rad) or " + key + "_deg, not both");
  double v = 0.0;
  if (rad)
    return number(key, v) ? v : 0.0;
  if (deg)
    return number(key + "_deg", v) ? v * M_PI / 180.0 : 0.0;
  return std::nullopt;
}

void YamlMap::error(const std::string& key, const std::string& what) const
{
  error(key, what, key.empty() ? (node_.IsDefined() ? node_.Mark() : YAML::Mark::null_mark()) : keyMark(key));
}

void YamlMap::error(const std::string& key, const std::string& what, const YAML::Mark& mark) const
{
  problems_->error(entry_, key, what, mark);
}

void YamlMap::warn(const std::string& key, const std::string& what) const
{
  problems_->warn(entry_, key, what, key.empty() ? node_.Mark() : keyMark(key));
}

std::string yamlListEntryName(const std::string& list, std::size_t i, const YAML::Node& item, const char* id_key)
{
  std::string s = list + "[" + std::to_string(i) + "]";
  if (item.IsDefined() && item.IsMap())
  {
    const YAML::Node id = item[id_key];
    if (id.IsDefined() && id.IsScalar() && !id.Scalar().empty())
      s += " (" + printableExcerpt(id.Scalar(), 24) + ")";
  }
  return s;
}

}  // namespace ceiling_lamp_nav
