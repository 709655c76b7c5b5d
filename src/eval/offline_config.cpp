// ROS-free readers of config/localization.yaml and config/vision.yaml for offline runs. The key
// names are the ones LocalizationRos::readParams and VisionRos read from the parameter server;
// each key is one line of a table, so a new parameter of the nodelet is one new line here.
#include "ceiling_lamp_nav/eval/offline_run.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <utility>

namespace ceiling_lamp_nav
{

namespace
{

template <typename T>
const char* typeName();
template <>
const char* typeName<double>()
{
  return "a number";
}
template <>
const char* typeName<int>()
{
  return "an integer";
}
template <>
const char* typeName<bool>()
{
  return "true or false";
}
template <>
const char* typeName<std::string>()
{
  return "a string";
}

std::string describe(const YAML::Node& n)
{
  if (n.IsScalar())
    return "'" + n.Scalar() + "'";
  if (n.IsSequence())
    return "a sequence";
  if (n.IsMap())
    return "a map";
  return "nothing";
}

template <typename T>
T as(const YAML::Node& n, const std::string& where, const std::string& key)
{
  T value{};
  bool ok = n.IsScalar();
  if (ok)
  {
    try
    {
      value = n.as<T>();
    }
    catch (const YAML::Exception&)
    {
      ok = false;
    }
  }
  if constexpr (std::is_same_v<T, double>)
    ok = ok && std::isfinite(value);
  if (!ok)
    throw ConfigError(where + ": key '" + key + "': must be " + typeName<T>() + ", got " + describe(n));
  return value;
}

// A setter per key: (config, value, where, key).
template <typename Config>
using Setter = std::function<void(Config&, const YAML::Node&, const std::string&, const std::string&)>;

template <typename Config>
struct KeyTable
{
  std::vector<std::pair<std::string, Setter<Config>>> keys;

  const Setter<Config>* find(const std::string& key) const
  {
    for (const auto& k : keys)
      if (k.first == key)
        return &k.second;
    return nullptr;
  }
  std::vector<std::string> names() const
  {
    std::vector<std::string> out;
    for (const auto& k : keys)
      out.push_back(k.first);
    return out;
  }
};

// Field of the config reached through `get` (a lambda returning a reference).
template <typename Config, typename T, typename Get>
Setter<Config> field(Get get)
{
  return [get](Config& c, const YAML::Node& n, const std::string& where, const std::string& key) {
    get(c) = as<T>(n, where, key);
  };
}

// A key the nodelet reads that has no meaning offline (frames, topics, tf, diagnostics): its
// value is accepted as it is.
template <typename Config>
Setter<Config> ignored()
{
  return [](Config&, const YAML::Node&, const std::string&, const std::string&) {};
}

// --- localization.yaml ---------------------------------------------------------------------------
using L = LocalizationConfig;
#define CLN_LP(name) { #name, field<L, decltype(LocalizerParams::name)>([](L& c) -> auto& { return c.params.name; }) }
#define CLN_LN(key, name) { key, field<L, decltype(LampNoiseParams::name)>([](L& c) -> auto& { return c.params.noise.name; }) }

const KeyTable<L>& localizationTable()
{
  static const KeyTable<L> table{ {
      // ROS-only (LocalizationRos::readParams, launch/localization.launch)
      { "map_file", ignored<L>() },
      { "start_node", ignored<L>() },
      { "start_pose", ignored<L>() },
      { "map_frame", ignored<L>() },
      { "odom_frame", ignored<L>() },
      { "base_frame", ignored<L>() },
      { "odom_source", ignored<L>() },
      { "transform_tolerance", ignored<L>() },
      { "publish_tf", ignored<L>() },
      { "node_radius", ignored<L>() },
      { "markers_min_period", ignored<L>() },
      { "odom_wait", ignored<L>() },
      { "mode",
        [](L& c, const YAML::Node& n, const std::string& where, const std::string& key) {
          const std::string s = as<std::string>(n, where, key);
          if (!parseCorrectionMode(s, &c.params.mode))
            throw ConfigError(where + ": key '" + key + "': must be 'filter' or 'reset', got '" + s + "'");
        } },
      { "initial_sigma_xy", field<L, double>([](L& c) -> double& { return c.initial_sigma_xy; }) },
      { "initial_sigma_yaw", field<L, double>([](L& c) -> double& { return c.initial_sigma_yaw; }) },
      // LocalizerParams
      CLN_LP(odom_sigma_along_per_sqrt_m),
      CLN_LP(odom_sigma_cross_per_sqrt_m),
      CLN_LP(odom_sigma_yaw_per_sqrt_m),
      CLN_LP(odom_sigma_yaw_per_sqrt_rad),
      CLN_LP(odom_sigma_xy_per_sqrt_s),
      CLN_LP(odom_max_extrapolation),
      CLN_LP(estimate_odometry_bias),
      CLN_LP(bias_yaw_per_m_sigma),
      CLN_LP(bias_scale_sigma),
      CLN_LP(bias_rot_scale_sigma),
      CLN_LP(bias_yaw_per_m_walk),
      CLN_LP(bias_scale_walk),
      CLN_LP(bias_rot_scale_walk),
      CLN_LP(gate_probability),
      CLN_LP(reacquire_gate_probability),
      CLN_LP(candidate_radius),
      CLN_LP(shape_tolerance),
      CLN_LP(shape_tolerance_px),
      CLN_LP(min_axis_ratio),
      CLN_LP(track_timeout),
      CLN_LP(use_partial_unrecovered),
      CLN_LP(min_reliability),
      CLN_LP(iterations),
      CLN_LP(pose_floor_sigma_xy),
      CLN_LP(pose_floor_sigma_yaw),
      CLN_LP(reset_reliability),
      CLN_LP(image_margin),
      CLN_LP(degraded_distance),
      CLN_LP(lost_distance),
      CLN_LP(degraded_time),
      CLN_LP(degraded_gate_failures),
      CLN_LP(lost_gate_failures),
      CLN_LP(degraded_sigma),
      CLN_LP(lost_sigma),
      CLN_LP(lost_inflate_sigma_xy),
      CLN_LP(lost_inflate_sigma_yaw),
      CLN_LP(history),
      // LampNoiseParams (key as in localization.yaml, field)
      CLN_LN("default_pixel_sigma", default_pixel_sigma),
      CLN_LN("default_theta_sigma", default_theta_sigma),
      CLN_LN("min_pixel_sigma", min_pixel_sigma),
      CLN_LN("min_theta_sigma", min_theta_sigma),
      CLN_LN("height_sigma", height_sigma),
      CLN_LN("tilt_sigma", tilt_sigma),
      CLN_LN("lamp_position_sigma", lamp_position_sigma),
      CLN_LN("lamp_yaw_sigma", lamp_yaw_sigma),
      CLN_LN("recovered_sigma_scale", recovered_sigma_scale),
      CLN_LN("partial_sigma_scale", partial_sigma_scale),
      CLN_LN("reliability_floor", min_reliability),
  } };
  return table;
}
#undef CLN_LP
#undef CLN_LN

// --- vision.yaml ------------------------------------------------------------------------------------
using V = VisionOfflineConfig;

// A detector tunable of cfg/Vision.cfg: dynamic_reconfigure clamps the parameter server's value
// into the .cfg range before configCb sees it.
template <typename T, typename Get>
Setter<V> ranged(Get get, double lo, double hi)
{
  return [get, lo, hi](V& c, const YAML::Node& n, const std::string& where, const std::string& key) {
    const T v = as<T>(n, where, key);
    get(c) = static_cast<T>(std::clamp(static_cast<double>(v), lo, hi));
  };
}
#define CLN_VD(name, T, lo, hi) { #name, ranged<T>([](V& c) -> auto& { return c.detector.name; }, lo, hi) }
#define CLN_VT(key, name) { key, field<V, decltype(LampTrackerParams::name)>([](V& c) -> auto& { return c.tracker.name; }) }

const KeyTable<V>& visionTable()
{
  static const KeyTable<V> table{ {
      // ROS-only (VisionRos constructor; map_file is the scenario's map offline, as the launch sets it)
      { "queue_size", ignored<V>() },
      { "map_file", ignored<V>() },
      { "base_frame", ignored<V>() },
      { "diagnostic_period", ignored<V>() },
      { "expected_rate_min", ignored<V>() },
      { "expected_rate_max", ignored<V>() },
      { "debug_report_image_address", ignored<V>() },
      // detector (cfg/Vision.cfg ranges)
      { "threshold", ranged<int>([](V& c) -> int& { return c.detector.threshold; }, 1, 255) },
      { "adaptive_threshold", field<V, bool>([](V& c) -> bool& { return c.detector.adaptive_threshold; }) },
      CLN_VD(adaptive_offset, double, 0.0, 255.0),
      CLN_VD(adaptive_min, int, 1, 255),
      CLN_VD(adaptive_max, int, 1, 255),
      CLN_VD(reference_width, double, 16.0, 4096.0),
      CLN_VD(min_area, double, 0.0, 1.0e6),
      CLN_VD(max_area, double, 0.0, 1.0e7),
      CLN_VD(recovery_min_area, double, 0.0, 1.0e6),
      CLN_VD(morphology_radius, int, 0, 5),
      CLN_VD(border_margin, double, 0.0, 20.0),
      // known lamp shape (fallback when the map has no sized lamps)
      { "lamp_length", field<V, double>([](V& c) -> double& { return c.lamp_length; }) },
      { "lamp_width", field<V, double>([](V& c) -> double& { return c.lamp_width; }) },
      { "lamp_distance", field<V, double>([](V& c) -> double& { return c.lamp_distance; }) },
      // tracker
      CLN_VT("tracker_gate_px", gate_px),
      CLN_VT("tracker_partial_gate_px", partial_gate_px),
      CLN_VT("tracker_max_coast_frames", max_coast_frames),
  } };
  return table;
}
#undef CLN_VD
#undef CLN_VT

template <typename Config>
void setKey(const KeyTable<Config>& table, Config& config, const std::string& key, const YAML::Node& value,
            const std::string& where)
{
  const Setter<Config>* set = table.find(key);
  if (!set)
  {
    std::ostringstream s;
    s << where << ": unknown key '" << key << "' (known:";
    for (const auto& k : table.keys)
      s << " " << k.first;
    s << ")";
    throw ConfigError(s.str());
  }
  (*set)(config, value, where, key);
}

template <typename Config>
void loadInto(const KeyTable<Config>& table, Config& config, const std::string& path)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const YAML::BadFile&)
  {
    throw ConfigError(path + ": cannot be read");
  }
  catch (const YAML::Exception& e)
  {
    throw ConfigError(path + ": not valid YAML: " + e.what());
  }
  if (root.IsNull())
    return;  // an empty file sets nothing
  if (!root.IsMap())
    throw ConfigError(path + ": must be a map of key: value");
  for (const auto& kv : root)
    setKey(table, config, kv.first.as<std::string>(), kv.second, path);
}

YAML::Node parseValue(const std::string& text, const std::string& where, const std::string& key)
{
  try
  {
    return YAML::Load(text);
  }
  catch (const YAML::Exception& e)
  {
    throw ConfigError(where + ": key '" + key + "': value '" + text + "' is not valid YAML: " + e.what());
  }
}

void validateLocalization(const LocalizationConfig& c, const std::string& where)
{
  std::vector<std::string> problems = LampLocalizer::validate(c.params);
  if (!(c.initial_sigma_xy >= 0.0))
    problems.push_back("initial_sigma_xy: must be >= 0");
  if (!(c.initial_sigma_yaw >= 0.0))
    problems.push_back("initial_sigma_yaw: must be >= 0");
  if (problems.empty())
    return;
  std::ostringstream s;
  s << where << ": invalid parameters:";
  for (const auto& p : problems)
    s << "\n  " << p;
  throw ConfigError(s.str());
}

// VisionRos' paramsFromConfig: min/max pairs put in order.
void fixVision(VisionOfflineConfig& c)
{
  c.detector.adaptive_max = std::max(c.detector.adaptive_min, c.detector.adaptive_max);
  c.detector.max_area = std::max(c.detector.min_area, c.detector.max_area);
}

}  // namespace

LocalizationConfig loadLocalizationConfig(const std::string& path)
{
  LocalizationConfig c;
  loadInto(localizationTable(), c, path);
  validateLocalization(c, path);
  return c;
}

void setLocalizationKey(LocalizationConfig& config, const std::string& key, const std::string& yaml_value,
                        const std::string& where)
{
  setKey(localizationTable(), config, key, parseValue(yaml_value, where, key), where);
  validateLocalization(config, where + " " + key + "=" + yaml_value);
}

std::vector<std::string> localizationKeys()
{
  return localizationTable().names();
}

VisionOfflineConfig loadVisionConfig(const std::string& path)
{
  VisionOfflineConfig c;
  loadInto(visionTable(), c, path);
  fixVision(c);
  return c;
}

void setVisionKey(VisionOfflineConfig& config, const std::string& key, const std::string& yaml_value,
                  const std::string& where)
{
  setKey(visionTable(), config, key, parseValue(yaml_value, where, key), where);
  fixVision(config);
}

std::vector<std::string> visionKeys()
{
  return visionTable().names();
}

}  // namespace ceiling_lamp_nav
