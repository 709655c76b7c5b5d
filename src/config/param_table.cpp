#include "ceiling_lamp_nav/config/param_table.h"

#include <algorithm>
#include <sstream>

namespace ceiling_lamp_nav
{

namespace
{
std::string number(double v)
{
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

const char* kindOf(const ParamValue& v)
{
  switch (v.index())
  {
    case 0:
      return "a number";
    case 1:
      return "an integer";
    case 2:
      return "a boolean";
    case 3:
      return "a string";
    default:
      return "a list";
  }
}
}  // namespace

const char* toString(ParamType t)
{
  switch (t)
  {
    case ParamType::Double:
      return "double";
    case ParamType::Int:
      return "int";
    case ParamType::Bool:
      return "bool";
    case ParamType::String:
      return "string";
    case ParamType::DoubleList:
      return "double list";
  }
  return "?";
}

ParamSpec paramSpec(const std::string& name, const std::string& unit, const std::string& meaning, ParamRange range)
{
  ParamSpec s;
  s.name = name;
  s.unit = unit;
  s.meaning = meaning;
  s.range = range;
  return s;
}

bool ParamRange::contains(double v) const
{
  return (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
}

std::string ParamRange::text() const
{
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (!lo && !hi)
    return "any";
  if (lo && !hi)
    return (min_open ? "> " : ">= ") + number(min);
  if (!lo && hi)
    return (max_open ? "< " : "<= ") + number(max);
  return std::string("in ") + (min_open ? "(" : "[") + number(min) + ", " + number(max) + (max_open ? ")" : "]");
}

std::string ParamSpec::validText() const
{
  switch (type)
  {
    case ParamType::Double:
    case ParamType::Int:
      return range.text();
    case ParamType::Bool:
      return "true, false";
    case ParamType::String:
    {
      if (choices.empty())
        return "any";
      std::string s;
      for (const auto& c : choices)
        s += (s.empty() ? "" : ", ") + c;
      return s;
    }
    case ParamType::DoubleList:
      return list_size ? std::to_string(list_size) + " finite numbers" : "finite numbers";
  }
  return "";
}

std::string formatParamValue(const ParamValue& v)
{
  switch (v.index())
  {
    case 0:
      return number(std::get<double>(v));
    case 1:
      return std::to_string(std::get<long long>(v));
    case 2:
      return std::get<bool>(v) ? "true" : "false";
    case 3:
      return "\"" + std::get<std::string>(v) + "\"";
    default:
    {
      std::string s = "[";
      for (double d : std::get<std::vector<double>>(v))
        s += (s.size() > 1 ? ", " : "") + number(d);
      return s + "]";
    }
  }
}

std::string checkParamValue(const ParamSpec& spec, ParamValue& v, std::string* warning)
{
  auto rangeCheck = [&](double x, auto store) -> std::string {
    if (spec.range.contains(x))
      return "";
    if (!spec.clamp)
      return "must be " + spec.range.text() + ", got " + formatParamValue(v);
    const double lo = spec.range.min, hi = spec.range.max;
    const double clamped = std::clamp(x, lo, hi);
    if (warning)
      *warning = formatParamValue(v) + " is outside " + spec.range.text() + ", clamped to " + number(clamped);
    store(clamped);
    return "";
  };
  switch (spec.type)
  {
    case ParamType::Double:
    {
      if (std::holds_alternative<long long>(v))
        v = static_cast<double>(std::get<long long>(v));
      if (!std::holds_alternative<double>(v))
        return std::string("expected a number, got ") + kindOf(v) + " " + formatParamValue(v);
      const double x = std::get<double>(v);
      if (!std::isfinite(x))
        return "must be a finite number, got " + formatParamValue(v);
      return rangeCheck(x, [&](double c) { v = c; });
    }
    case ParamType::Int:
    {
      if (std::holds_alternative<double>(v))
      {
        const double d = std::get<double>(v);
        if (!std::isfinite(d) || d != std::floor(d) || std::abs(d) > 2.0e9)
          return "expected an integer, got " + formatParamValue(v);
        v = static_cast<long long>(d);
      }
      if (!std::holds_alternative<long long>(v))
        return std::string("expected an integer, got ") + kindOf(v) + " " + formatParamValue(v);
      return rangeCheck(static_cast<double>(std::get<long long>(v)),
                        [&](double c) { v = static_cast<long long>(std::llround(c)); });
    }
    case ParamType::Bool:
      if (!std::holds_alternative<bool>(v))
        return std::string("expected true or false, got ") + kindOf(v) + " " + formatParamValue(v);
      return "";
    case ParamType::String:
    {
      if (!std::holds_alternative<std::string>(v))
        return std::string("expected a string, got ") + kindOf(v) + " " + formatParamValue(v);
      const std::string& s = std::get<std::string>(v);
      if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), s) == spec.choices.end())
        return "must be one of " + spec.validText() + ", got " + formatParamValue(v);
      return "";
    }
    case ParamType::DoubleList:
    {
      if (!std::holds_alternative<std::vector<double>>(v))
        return std::string("expected a list of numbers, got ") + kindOf(v) + " " + formatParamValue(v);
      const auto& l = std::get<std::vector<double>>(v);
      if (spec.list_size && l.size() != spec.list_size)
        return "must be " + spec.validText() + ", got " + formatParamValue(v);
      for (double d : l)
        if (!std::isfinite(d))
          return "must be " + spec.validText() + ", got " + formatParamValue(v);
      return "";
    }
  }
  return "";
}

std::optional<ParamValue> paramValueFromYaml(const ParamSpec& spec, const YAML::Node& node, std::string* why)
{
  switch (spec.type)
  {
    case ParamType::Double:
    case ParamType::Int:
    {
      double d = 0.0;
      const std::optional<bool> parsed = parseYamlNumber(node, &d);
      if (!parsed)
      {
        *why = (spec.type == ParamType::Int ? "expected an integer, got " : "expected a number, got ") + describeYaml(node);
        return std::nullopt;
      }
      if (!*parsed)
      {
        *why = "must be a finite number, got " + describeYaml(node);
        return std::nullopt;
      }
      return ParamValue(d);
    }
    case ParamType::Bool:
    {
      if (node.IsDefined() && node.IsScalar() && node.Tag() != "!")
      {
        try
        {
          return ParamValue(node.as<bool>());
        }
        catch (const YAML::Exception&)
        {
        }
      }
      *why = "expected true or false, got " + describeYaml(node);
      return std::nullopt;
    }
    case ParamType::String:
      if (node.IsDefined() && node.IsScalar())
        return ParamValue(node.Scalar());
      *why = "expected a string, got " + describeYaml(node);
      return std::nullopt;
    case ParamType::DoubleList:
    {
      std::vector<double> out;
      bool ok = node.IsDefined() && node.IsSequence();
      for (std::size_t i = 0; ok && i < node.size(); ++i)
      {
        double d = 0.0;
        const std::optional<bool> parsed = parseYamlNumber(node[i], &d);
        ok = parsed && *parsed;
        out.push_back(d);
      }
      if (!ok)
      {
        *why = "must be a list of " + spec.validText() + ", got " + describeYaml(node);
        return std::nullopt;
      }
      return ParamValue(out);
    }
  }
  *why = "unsupported parameter type";
  return std::nullopt;
}

}  // namespace ceiling_lamp_nav
