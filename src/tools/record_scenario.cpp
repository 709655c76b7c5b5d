// record_scenario SCENARIO.yaml OUT.bag [--seed N] [--duration S]
// Simulates a scenario in-process (no ROS master) and writes its bag; see scenario_recorder.h.

#include "ceiling_lamp_nav/bag/scenario_recorder.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

namespace
{
int usage(const char* why)
{
  std::cerr << "record_scenario: " << why << "\n"
            << "usage: record_scenario SCENARIO.yaml OUT.bag [--seed N] [--duration S]\n"
            << "  Simulates the scenario (map, path, camera, odometry errors) and writes OUT.bag with\n"
            << "  camera/image_raw, camera/camera_info, joint_states, odom, /tf, /tf_static,\n"
            << "  ground_truth/pose and ground_truth/lamps. Same scenario and seed: same bytes.\n";
  return 2;
}

bool parseNumber(const std::string& s, double& out)
{
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && !s.empty();
}
}  // namespace

int main(int argc, char** argv)
{
  std::string scenario_path, bag_path;
  long long seed = -1;
  double duration = 0.0;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help")
      return usage("help"), 0;
    if (a == "--seed" || a == "--duration")
    {
      if (i + 1 >= argc)
        return usage((a + " needs a value").c_str());
      double v = 0.0;
      if (!parseNumber(argv[++i], v) || v < 0)
        return usage((a + ": '" + argv[i] + "' is not a non-negative number").c_str());
      if (a == "--seed")
        seed = static_cast<long long>(v);
      else
        duration = v;
    }
    else if (!a.empty() && a[0] == '-')
      return usage(("unknown option " + a).c_str());
    else if (scenario_path.empty())
      scenario_path = a;
    else if (bag_path.empty())
      bag_path = a;
    else
      return usage(("unexpected argument " + a).c_str());
  }
  if (scenario_path.empty() || bag_path.empty())
    return usage("needs SCENARIO.yaml and OUT.bag");
  try
  {
    const char* root = std::getenv("CLN_PACKAGE_ROOT");
    std::vector<std::string> roots;
    if (root && *root)
      roots.push_back(root);
    const ceiling_lamp_nav::Scenario sc = ceiling_lamp_nav::loadScenario(scenario_path, roots, seed);
    ceiling_lamp_nav::RecordOptions opt;
    opt.duration = duration;
    const ceiling_lamp_nav::RecordResult r = ceiling_lamp_nav::recordScenario(sc, bag_path, opt);
    std::fprintf(stderr,
                 "record_scenario: %s -> %s: %zu frames, %zu encoder samples, %.2f s simulated, %.2f m driven%s, "
                 "%.2f s wall (%.1f frames/s); final truth (%.3f, %.3f, %.2f deg), dead reckoning in odom "
                 "(%.3f, %.3f, %.2f deg)\n",
                 sc.name.c_str(), bag_path.c_str(), r.frames, r.encoder_samples, r.sim_seconds, r.distance,
                 r.path_done ? "" : " (path NOT completed)", r.wall_seconds,
                 r.wall_seconds > 0 ? r.frames / r.wall_seconds : 0.0, r.final_truth.x, r.final_truth.y,
                 r.final_truth.yaw * 180.0 / M_PI, r.final_odometry.x, r.final_odometry.y,
                 r.final_odometry.yaw * 180.0 / M_PI);
  }
  catch (const std::exception& e)
  {
    std::cerr << "record_scenario: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
