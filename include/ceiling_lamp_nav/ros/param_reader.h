#pragma once
//! @file param_reader.h
//! @brief Reads a component's parameter table (config/param_table.h) from the ROS parameter
//! server: each row's value from the node's private namespace when it is set, checked and
//! converted by the table (an integer given for a double is fine; a string for a number, a value
//! out of range or an unknown choice is an error naming the parameter); then the table's
//! cross-parameter rules. Parameters left unset keep the configuration's defaults.

#include "ceiling_lamp_nav/config/param_table.h"

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief A parameter server value as a ParamValue; nullopt for a type no table row can take
//! (a mapping, a list of non-numbers, a date, binary).
std::optional<ParamValue> paramValueFromXmlRpc(const XmlRpc::XmlRpcValue& v);

//! @brief Reads every row of `table` that `use` selects (all when null) from `pnh` into `config`.
//! @return every problem, "<namespace>: parameter <name>: <what is wrong>"; `warnings` (if given)
//! receives notes such as values clamped into range.
template <class Config>
std::vector<std::string> readParams(const ros::NodeHandle& pnh, const ParamTable<Config>& table, Config& config,
                                    std::vector<std::string>* warnings = nullptr,
                                    const std::function<bool(const ParamSpec&)>& use = nullptr)
{
  std::vector<std::string> errors;
  const std::string ns = pnh.getNamespace();
  for (const auto& row : table.rows())
  {
    if ((use && !use(row.spec)) || !pnh.hasParam(row.spec.name))
      continue;
    XmlRpc::XmlRpcValue x;
    pnh.getParam(row.spec.name, x);
    std::optional<ParamValue> v = paramValueFromXmlRpc(x);
    std::string warning;
    const std::string what =
        v ? checkParamValue(row.spec, *v, &warning) : std::string("has a type no parameter takes: ") + x.toXml();
    if (!what.empty())
    {
      errors.push_back(ns + ": parameter " + row.spec.name + ": " + what);
      continue;
    }
    if (!warning.empty() && warnings)
      warnings->push_back(ns + ": parameter " + row.spec.name + ": " + warning);
    row.set(config, *v);
  }
  for (const ParamProblem& p : table.validate(config))
    errors.push_back(ns + ": parameter " + p.text());
  return errors;
}

}  // namespace ceiling_lamp_nav
