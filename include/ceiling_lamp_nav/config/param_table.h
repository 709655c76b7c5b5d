#pragma once
//! @file param_table.h
//! @brief One description of each parameter of a component: name, type, default, unit, valid
//! range and one line of meaning. The same table
//!  - reads the node's parameters from the ROS parameter server (src/ros/param_reader.h),
//!  - reads the same keys from a YAML file or a `--set KEY=VALUE` for the offline tools,
//!  - produces the message for a bad value ("gate_probability: must be in (0.5, 1), got 2"),
//!  - and writes the parameter documentation (doc/parameters.md, checked by a test).
//! Defaults are those of the configuration struct's member initializers (a default-constructed
//! `Config`), so there is no second list of defaults to keep in step.

#include "ceiling_lamp_nav/config/text_format.h"
#include "ceiling_lamp_nav/config/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace ceiling_lamp_nav
{

enum class ParamType
{
  Double,
  Int,
  Bool,
  String,
  DoubleList,
};
const char* toString(ParamType t);

//! @brief A parameter value of any ParamType (an Int travels as long long).
using ParamValue = std::variant<double, long long, bool, std::string, std::vector<double>>;

//! @brief Valid numbers: [min, max] with open or closed ends (infinite ends: unbounded).
struct ParamRange
{
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;

  static ParamRange any() { return {}; }
  static ParamRange atLeast(double lo) { return { lo, std::numeric_limits<double>::infinity(), false, false }; }
  static ParamRange above(double lo) { return { lo, std::numeric_limits<double>::infinity(), true, false }; }
  static ParamRange closed(double lo, double hi) { return { lo, hi, false, false }; }
  static ParamRange open(double lo, double hi) { return { lo, hi, true, true }; }
  static ParamRange halfOpen(double lo, double hi) { return { lo, hi, false, true }; }  //!< [lo, hi)

  bool contains(double v) const;
  //! @brief ">= 0", "> 0", "in (0.5, 1)", "in [0, 0.5)", "any" ...
  std::string text() const;
};

//! @brief One row of a parameter table.
struct ParamSpec
{
  std::string name;     //!< key on the parameter server (private namespace) and in config/*.yaml
  ParamType type = ParamType::Double;
  std::string unit;     //!< "m", "rad", "s", "px", "1" (dimensionless), "count", "path", "frame", ...
  std::string meaning;  //!< one line
  std::string section;  //!< heading it is documented under
  ParamRange range;     //!< numbers (Int too)
  std::vector<std::string> choices;  //!< strings with a fixed set of values (empty: any)
  bool ros_only = false;   //!< read by the ROS node only (frames, topics, tf, diagnostics); offline tools ignore it
  bool clamp = false;      //!< out-of-range numbers are clamped into range with a warning (dynamic_reconfigure's rule)
  bool dynamic = false;    //!< live-tunable through dynamic_reconfigure (the node reads it through its server)
  bool optional = false;   //!< no default: absent means "not given" (DoubleList)
  std::size_t list_size = 0;  //!< DoubleList: required number of elements (0: any)

  //! @brief The valid values as documentation and messages write them.
  std::string validText() const;
};

//! @brief A row's description: name, unit, one line of meaning, and the valid numbers.
ParamSpec paramSpec(const std::string& name, const std::string& unit, const std::string& meaning,
                    ParamRange range = ParamRange::any());

//! @brief A problem with one parameter's value: name + what is wrong ("must be > 0, got -1").
struct ParamProblem
{
  std::string name;
  std::string what;
  std::string text() const { return name + ": " + what; }
};

//! @brief The value as messages and documentation write it: 0.02, true, "filter", [1, 2, 0].
std::string formatParamValue(const ParamValue& v);
//! @brief Converts a value read from a file or the parameter server to the row's type, checks
//! it against the row (type, finite, range or clamp, choices, list size) and returns what is
//! wrong (empty when fine). `v` may be changed (an integer given for a double, a clamped value);
//! `warning` receives a note when a value was clamped.
std::string checkParamValue(const ParamSpec& spec, ParamValue& v, std::string* warning);
//! @brief A YAML node as a value of the row's type, or what is wrong with it.
std::optional<ParamValue> paramValueFromYaml(const ParamSpec& spec, const YAML::Node& node, std::string* why);

template <class Config>
class ParamTable
{
public:
  struct Row
  {
    ParamSpec spec;
    std::function<ParamValue(const Config&)> get;
    std::function<void(Config&, const ParamValue&)> set;
  };
  //! @brief A rule over several parameters; appends problems.
  using Check = std::function<void(const Config&, std::vector<ParamProblem>&)>;

  //! @brief Rows added after this are documented under `title`.
  ParamTable& section(const std::string& title)
  {
    section_ = title;
    return *this;
  }
  //! @brief A row whose value lives at `ref(config)` (a callable returning a reference to a
  //! double, int, bool, std::string or std::vector<double> member).
  template <class Ref>
  ParamTable& add(ParamSpec spec, Ref ref)
  {
    using T = std::remove_reference_t<decltype(ref(std::declval<Config&>()))>;
    spec.section = section_;
    spec.type = typeOf<T>();
    Row row;
    row.spec = std::move(spec);
    row.get = [ref](const Config& c) -> ParamValue { return toValue(ref(const_cast<Config&>(c))); };
    row.set = [ref](Config& c, const ParamValue& v) { fromValue(v, ref(c)); };
    rows_.push_back(std::move(row));
    return *this;
  }
  //! @brief A string row with a fixed set of choices, read and written through get/set (enums).
  ParamTable& addChoice(ParamSpec spec, std::function<std::string(const Config&)> get,
                        std::function<void(Config&, const std::string&)> set)
  {
    spec.section = section_;
    spec.type = ParamType::String;
    Row row;
    row.spec = std::move(spec);
    row.get = [get](const Config& c) -> ParamValue { return get(c); };
    row.set = [set](Config& c, const ParamValue& v) { set(c, std::get<std::string>(v)); };
    rows_.push_back(std::move(row));
    return *this;
  }
  ParamTable& check(Check c)
  {
    checks_.push_back(std::move(c));
    return *this;
  }

  const std::vector<Row>& rows() const { return rows_; }
  const Row* find(const std::string& name) const
  {
    for (const Row& r : rows_)
      if (r.spec.name == name)
        return &r;
    return nullptr;
  }
  std::vector<std::string> names(bool include_ros_only = true) const
  {
    std::vector<std::string> out;
    for (const Row& r : rows_)
      if (include_ros_only || !r.spec.ros_only)
        out.push_back(r.spec.name);
    return out;
  }
  //! @brief The default of each row: a default-constructed Config.
  ParamValue defaultValue(const Row& row) const { return row.get(Config{}); }

  //! @brief Every problem of a configuration: each row's value, then the cross-parameter rules.
  std::vector<ParamProblem> validate(const Config& c) const
  {
    std::vector<ParamProblem> out;
    for (const Row& r : rows_)
    {
      ParamValue v = r.get(c);
      if (r.spec.optional && isUnset(v))
        continue;
      ParamSpec strict = r.spec;
      strict.clamp = false;  // a value already in the config must be in range
      const std::string what = checkParamValue(strict, v, nullptr);
      if (!what.empty())
        out.push_back({ r.spec.name, what });
    }
    for (const Check& ch : checks_)
      ch(c, out);
    return out;
  }

  //! @brief Sets the parameters a YAML mapping gives (a flat `key: value` file such as
  //! config/localization.yaml); every problem goes to the map's YamlProblems with its line:
  //! unknown keys ("did you mean"), wrong types, values out of range, then the cross rules.
  void applyYaml(const YamlMap& map, Config& c) const
  {
    map.checkKeys(names(), UnknownKeyPolicy::Error);
    if (!map.isMap())
      return;
    std::vector<std::string> seen;
    for (auto it = map.node().begin(); it != map.node().end(); ++it)
    {
      if (!it->first.IsScalar())
        continue;
      const std::string& key = it->first.Scalar();
      if (std::find(seen.begin(), seen.end(), key) != seen.end())
        continue;  // a duplicate key (reported by checkKeys): only the first is used
      seen.push_back(key);
      if (const Row* r = find(key))
        applyOne(*r, it->second, map, c);
    }
    for (const ParamProblem& p : crossProblems(c))
      map.error(map.has(p.name) ? p.name : "", map.has(p.name) ? p.what : p.text());
  }
  //! @brief A parameter file (a flat `key: value` mapping) over the defaults. An empty file sets
  //! nothing; a missing, broken or non-mapping file and every bad key go to `problems`.
  Config loadFile(const std::string& path, YamlProblems& problems) const
  {
    Config c;
    const YAML::Node root = loadYamlFile(path, problems, true);
    if (!root.IsDefined() || root.IsNull())
      return c;
    if (!root.IsMap())
      problems.fileError("expected a mapping of key: value, got " + describeYaml(root));
    else
      applyYaml(YamlMap(root, "", problems), c);
    return c;
  }
  //! @brief One `KEY=VALUE` given as text (a command line): the value is parsed as YAML.
  //! Problems are reported as "<where>: KEY: what".
  void applyText(const std::string& key, const std::string& value, Config& c, YamlProblems& problems) const
  {
    YAML::Node node;
    try
    {
      node = YAML::Load(value);
    }
    catch (const YAML::Exception& e)
    {
      problems.error("", key, "value '" + printableExcerpt(value) + "' is not valid YAML: " + printableExcerpt(e.msg, 120));
      return;
    }
    YAML::Node m(YAML::NodeType::Map);
    m[key] = node;
    applyYaml(YamlMap(m, "", problems), c);
  }

  //! @brief The table as Markdown: one table per section (name, type, default, unit, valid
  //! values, meaning); `values`, when given, adds a column with another configuration's values
  //! (e.g. what a shipped config file sets).
  std::string markdown(const Config* values = nullptr, const std::string& values_title = "") const
  {
    std::string out, current = "\x01";
    for (const Row& r : rows_)
    {
      if (r.spec.section != current)
      {
        current = r.spec.section;
        out += "\n### " + current + "\n\n| name | type | default | unit | valid | meaning |" +
               (values ? " " + values_title + " |" : std::string()) + "\n|---|---|---|---|---|---|" +
               (values ? "---|" : "") + "\n";
      }
      const ParamValue def = defaultValue(r);
      out += "| `" + r.spec.name + "` | " + toString(r.spec.type) + " | " +
             (r.spec.optional && isUnset(def) ? std::string("(not set)") : formatParamValue(def)) + " | " +
             r.spec.unit + " | " + r.spec.validText() + " | " + r.spec.meaning + (r.spec.ros_only ? " (ROS node only)" : "") +
             (r.spec.dynamic ? " (live: dynamic_reconfigure)" : "") + " |";
      if (values)
      {
        const ParamValue v = r.get(*values);
        out += " " + (r.spec.optional && isUnset(v) ? std::string("") : formatParamValue(v)) + " |";
      }
      out += "\n";
    }
    return out;
  }

private:
  template <class T>
  static constexpr ParamType typeOf()
  {
    if constexpr (std::is_same_v<T, double>)
      return ParamType::Double;
    else if constexpr (std::is_same_v<T, int>)
      return ParamType::Int;
    else if constexpr (std::is_same_v<T, bool>)
      return ParamType::Bool;
    else if constexpr (std::is_same_v<T, std::string>)
      return ParamType::String;
    else
    {
      static_assert(std::is_same_v<T, std::vector<double>>, "parameter type not supported");
      return ParamType::DoubleList;
    }
  }
  template <class T>
  static ParamValue toValue(const T& v)
  {
    if constexpr (std::is_same_v<T, int>)
      return static_cast<long long>(v);
    else
      return v;
  }
  template <class T>
  static void fromValue(const ParamValue& v, T& out)
  {
    if constexpr (std::is_same_v<T, int>)
      out = static_cast<int>(std::get<long long>(v));
    else
      out = std::get<T>(v);
  }
  static bool isUnset(const ParamValue& v)
  {
    return std::holds_alternative<std::vector<double>>(v) && std::get<std::vector<double>>(v).empty();
  }
  std::vector<ParamProblem> crossProblems(const Config& c) const
  {
    std::vector<ParamProblem> out;
    for (const Check& ch : checks_)
      ch(c, out);
    return out;
  }
  void applyOne(const Row& r, const YAML::Node& node, const YamlMap& map, Config& c) const
  {
    std::string why, warning;
    std::optional<ParamValue> v = paramValueFromYaml(r.spec, node, &why);
    if (v)
      why = checkParamValue(r.spec, *v, &warning);
    if (!why.empty())
    {
      map.error(r.spec.name, why);
      return;
    }
    if (!warning.empty())
      map.warn(r.spec.name, warning);
    r.set(c, *v);
  }

  std::vector<Row> rows_;
  std::vector<Check> checks_;
  std::string section_;
};

}  // namespace ceiling_lamp_nav
