// random_world: writes a randomized world (sim/random_world.h) as a map and a scenario, so that
// it can be inspected, run offline (localize_scenario DIR/scenario.yaml), recorded
// (record_scenario) or replayed by the sim nodelet, and reproduced from its seed.
// Exit status: 0 written, 1 the world could not be written or loaded, 2 bad arguments.
#include "ceiling_lamp_nav/sim/random_world.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

using namespace ceiling_lamp_nav;

namespace
{
const char* kUsage =
    "usage: random_world --seed N [--class 352|176] --out DIR [--package-dir D]\n"
    "Draws the randomized world of seed N (layout, lamps, lens, resolution, ceiling, mount, lamp\n"
    "styles, sensor, odometry errors, latency, dropped frames and a path) and writes\n"
    "  DIR/map.yaml       the map (check_map validates it)\n"
    "  DIR/scenario.yaml  the scenario (schema: test/regression/faculty_corridor.yaml)\n"
    "  DIR/world.txt      what was drawn, one 'key: value' per line: class, layout, lens, mount,\n"
    "                     odometry errors, slip, the longest lamp-free stretch of the path, ...\n"
    "The scenario is loaded back through the scenario loader before the tool reports success.\n"
    "options:\n"
    "  --seed N          the world's seed (>= 0); also the scenario's noise seed\n"
    "  --class C         352: 352x288-class (320x240..640x480, ~0.5 m/s, ~10 fps); 176: 176x144 at\n"
    "                    1.2 m/s; default: drawn from the seed\n"
    "  --out DIR         output folder (created)\n"
    "  --package-dir D   package root for the loader's relative paths (default: none needed)\n"
    "  --help            this text\n"
    "Run it: localize_scenario DIR/scenario.yaml --package-dir <package root>\n";

[[noreturn]] void usageError(const std::string& what)
{
  std::cerr << "random_world: " << what << "\n" << kUsage;
  std::exit(2);
}
}  // namespace

int main(int argc, char** argv)
{
  long long seed = -1;
  WorldClass cls = WorldClass::Any;
  std::string out, package_dir;
  for (int i = 1; i < argc; ++i)
  {
    const std::string o = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc)
        usageError(o + " needs a value");
      return argv[++i];
    };
    if (o == "--help" || o == "-h")
    {
      std::cout << kUsage;
      return 0;
    }
    else if (o == "--seed")
    {
      const std::string v = value();
      char* end = nullptr;
      seed = std::strtoll(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || seed < 0 || seed > 0xffffffffLL)
        usageError("--seed: expected an integer 0..4294967295, got '" + v + "'");
    }
    else if (o == "--class")
    {
      const std::string v = value();
      if (v != "352" && v != "176")
        usageError("--class: expected 352 or 176, got '" + v + "'");
      cls = v == "352" ? WorldClass::Res352 : WorldClass::Res176;
    }
    else if (o == "--out")
      out = value();
    else if (o == "--package-dir")
      package_dir = value();
    else
      usageError("unknown argument '" + o + "'");
  }
  if (seed < 0)
    usageError("no --seed given");
  if (out.empty())
    usageError("no --out given");
  try
  {
    const RandomWorld world = generateRandomWorld(static_cast<uint32_t>(seed), cls);
    double stretch = 0.0;
    std::vector<std::string> roots;
    if (!package_dir.empty())
      roots.push_back(package_dir);
    const Scenario sc = writeRandomWorld(world, out, roots, &stretch);
    std::printf("random_world: seed %lld -> %s/scenario.yaml (%zu lamps, %zu path steps), lamp-free stretch %.2f m\n",
                seed, out.c_str(), sc.map.lamps.size(), sc.path.size(), stretch);
    for (const auto& kv : world.facts)
      std::printf("  %s: %s\n", kv.first.c_str(), kv.second.c_str());
  }
  catch (const std::exception& e)
  {
    std::cerr << "random_world: seed " << seed << ": " << e.what() << "\n";
    return 1;
  }
  return 0;
}
