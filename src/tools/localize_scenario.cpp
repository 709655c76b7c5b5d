// localize_scenario: runs a simulation scenario through vision and localization in-process (no
// ROS master, no bag; eval/offline_run.h) and scores it, for one seed or many (Monte-Carlo NEES).
// Exit status: 0 done, 1 a run failed (simulator / detector error), 2 bad arguments or configs.
#include "ceiling_lamp_nav/config/text_format.h"
#include "ceiling_lamp_nav/eval/offline_run.h"
#include "ceiling_lamp_nav/localization/chi_square.h"
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/sim/scenario.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
const char* kUsage =
    "usage: localize_scenario SCENARIO.yaml [options]\n"
    "Simulates the scenario and runs vision + localization on it in-process (what the regression\n"
    "rostests do through ROS), then scores the estimate against the ground truth.\n"
    "options:\n"
    "  --package-dir D            package directory: roots for the scenario's relative paths and the\n"
    "                             default configs (default: the first parent of the scenario with\n"
    "                             config/localization.yaml)\n"
    "  --localization-config F    default D/config/localization.yaml\n"
    "  --vision-config F          default D/config/vision.yaml\n"
    "  --seed S                   seed of the (first) run (default: the scenario's)\n"
    "  --seeds N                  N runs with seeds S, S+1, ..., S+N-1, and their aggregate (default 1)\n"
    "  --duration T               simulate T s (default: the scenario's)\n"
    "  --set KEY=VALUE            override a localization.yaml key (repeatable), e.g.\n"
    "                             --set odom_sigma_along_per_sqrt_m=0.004\n"
    "  --vision-set KEY=VALUE     override a vision.yaml key (repeatable)\n"
    "  --at-capture               hand each image to localization at its capture time, not its\n"
    "                             publication time (odometry extrapolated: lagging odom messages)\n"
    "  --report                   also print the full score report of every run ('[score] ' lines)\n"
    "                             and every localization state change with its reason ('[state] ')\n"
    "  --json F                   write the score of the (last) run as JSON to F (run_score.h toJson)\n"
    "  --trace F                  write every estimate of the (last) run as CSV to F: stamp, the error\n"
    "                             along / across the true heading and in yaw, their 1-sigma from the\n"
    "                             covariance, the position and yaw NEES, lamps labelled, state, then\n"
    "                             the absolute stamp and the error in map axes (x, y, yaw)\n"
    "  --help                     this text\n"
    "Per run one line: position RMSE and max error (mm), yaw max (deg), right / wrong labels, average\n"
    "NEES (3 dof) and its two-sided 95 % chi-square bounds for the number of samples, localization\n"
    "state changes (every change of OK / DEGRADED / LOST) and their number per minute.\n";

[[noreturn]] void usageError(const std::string& what)
{
  std::cerr << "localize_scenario: " << what << "\n" << kUsage;
  std::exit(2);
}

long long parseInteger(const std::string& opt, const std::string& value, long long min)
{
  try
  {
    std::size_t used = 0;
    const long long v = std::stoll(value, &used);
    if (used == value.size() && v >= min)
      return v;
  }
  catch (const std::exception&)
  {
  }
  usageError(opt + ": expected an integer >= " + std::to_string(min) + ", got '" + value + "'");
}

double parsePositive(const std::string& opt, const std::string& value)
{
  try
  {
    std::size_t used = 0;
    const double v = std::stod(value, &used);
    if (used == value.size() && std::isfinite(v) && v > 0.0)
      return v;
  }
  catch (const std::exception&)
  {
  }
  usageError(opt + ": expected a number > 0, got '" + value + "'");
}

std::pair<std::string, std::string> parseAssignment(const std::string& opt, const std::string& value)
{
  const auto eq = value.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == value.size())
    usageError(opt + ": expected KEY=VALUE, got '" + value + "'");
  return { value.substr(0, eq), value.substr(eq + 1) };
}

// The package directory: the first parent of the scenario holding config/localization.yaml.
std::string findPackageDir(const std::string& scenario)
{
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(scenario, ec).parent_path();
  while (!p.empty())
  {
    if (std::filesystem::exists(p / "config" / "localization.yaml", ec))
      return p.string();
    if (p == p.root_path())
      break;
    p = p.parent_path();
  }
  return "";
}

struct Arguments
{
  std::string scenario_path, package_dir, localization_path, vision_path, json_path, trace_path;
  long long seed = -1, seeds = 1;
  double duration = 0.0;
  bool report = false, at_capture = false;
  std::vector<std::pair<std::string, std::string>> sets, vision_sets;
};

Arguments parseArguments(int argc, char** argv)
{
  Arguments a;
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
      std::exit(0);
    }
    else if (o == "--package-dir")
      a.package_dir = value();
    else if (o == "--localization-config")
      a.localization_path = value();
    else if (o == "--vision-config")
      a.vision_path = value();
    else if (o == "--seed")
      a.seed = parseInteger(o, value(), 0);
    else if (o == "--seeds")
      a.seeds = parseInteger(o, value(), 1);
    else if (o == "--duration")
      a.duration = parsePositive(o, value());
    else if (o == "--set")
      a.sets.push_back(parseAssignment(o, value()));
    else if (o == "--vision-set")
      a.vision_sets.push_back(parseAssignment(o, value()));
    else if (o == "--json")
      a.json_path = value();
    else if (o == "--trace")
      a.trace_path = value();
    else if (o == "--report")
      a.report = true;
    else if (o == "--at-capture")
      a.at_capture = true;
    else if (o.rfind("--", 0) == 0)
      usageError("unknown option '" + o + "'");
    else if (a.scenario_path.empty())
      a.scenario_path = o;
    else
      usageError("more than one scenario given ('" + a.scenario_path + "', '" + o + "')");
  }
  if (a.scenario_path.empty())
    usageError("no scenario given");
  if (a.package_dir.empty())
    a.package_dir = findPackageDir(a.scenario_path);
  if (a.localization_path.empty() || a.vision_path.empty())
  {
    if (a.package_dir.empty())
      usageError("no config/localization.yaml found above " + a.scenario_path +
                 "; give --package-dir or --localization-config and --vision-config");
    if (a.localization_path.empty())
      a.localization_path = a.package_dir + "/config/localization.yaml";
    if (a.vision_path.empty())
      a.vision_path = a.package_dir + "/config/vision.yaml";
  }
  return a;
}

//! The two parameter files and the --set overrides, read through the nodelets' parameter tables.
bool loadConfigs(const Arguments& a, OfflineRunOptions& options)
{
  YamlProblems lp(a.localization_path), vp(a.vision_path), sets("--set"), vision_sets("--vision-set");
  options.localization = loadLocalizationParams(a.localization_path, lp);
  for (const auto& kv : a.sets)
    localizationParamTable().applyText(kv.first, kv.second, options.localization, sets);
  options.vision = loadVisionParams(a.vision_path, vp);
  for (const auto& kv : a.vision_sets)
    visionParamTable().applyText(kv.first, kv.second, options.vision, vision_sets);
  options.vision.detector = orderedDetectorParams(options.vision.detector);
  bool ok = true;
  for (const YamlProblems* p : { &lp, &sets, &vp, &vision_sets })
  {
    for (const std::string& w : p->warnings())
      std::cerr << "localize_scenario: warning: " << w << "\n";
    for (const std::string& e : p->errors())
      std::cerr << "localize_scenario: " << e << "\n";
    ok = ok && p->ok();
  }
  return ok;
}

//! Sums over the runs for the aggregate line.
struct Aggregate
{
  double rmse_sum = 0.0, worst_max = 0.0, worst_yaw = 0.0, nees_weighted = 0.0;
  std::size_t nees_samples = 0, consistent = 0, consistent_effective = 0, wrong_total = 0, right_total = 0, runs = 0;
  double effective_samples = 0.0;

  void add(const RunScore& score)
  {
    const TrajectoryScore& t = score.trajectory;
    const NeesStats& nees = t.nees;
    ++runs;
    rmse_sum += std::isfinite(t.position.rmse) ? t.position.rmse : 0.0;
    if (std::isfinite(t.position.max_abs))
      worst_max = std::max(worst_max, t.position.max_abs);
    if (std::isfinite(t.yaw.max_abs))
      worst_yaw = std::max(worst_yaw, t.yaw.max_abs);
    if (nees.n > 0)
    {
      nees_weighted += nees.average * static_cast<double>(nees.n);
      nees_samples += nees.n;
    }
    consistent += nees.consistent ? 1 : 0;
    consistent_effective += nees.consistent_effective ? 1 : 0;
    if (nees.n > 0)
      effective_samples += nees.effective_n;
    wrong_total += score.lamps.wrong;
    right_total += score.lamps.right;
  }
};

void printRun(const std::string& name, long long seed, const OfflineRunResult& run, const RunScore& score)
{
  const TrajectoryScore& t = score.trajectory;
  const NeesStats& nees = t.nees;
  const OfflineRunCounts& c = run.counts;
  std::cout << formatString("[run] %s seed %lld: %zu frames (%zu forced, %zu lost), %zu lamps detected, %zu labelled; "
                   "RMSE %.2f mm, max %.2f mm, yaw max %.3f deg; labels right %zu wrong %zu; "
                   "NEES %.3f [%.3f, %.3f] over %zu%s, [%.3f, %.3f] over %.1f effective%s; state changes %zu "
                   "(%.2f/min); %zu dropped frames; %.1f m in %.1f s sim, %.2f s wall\n",
                   name.c_str(), seed, c.frames, c.forced, c.lost_frames, c.lamps_detected, c.lamps_labelled,
                   t.position.rmse * 1e3, t.position.max_abs * 1e3, t.yaw.max_abs * 180.0 / M_PI, score.lamps.right,
                   score.lamps.wrong, nees.average, nees.lower, nees.upper, nees.n,
                   nees.consistent ? " consistent" : " NOT consistent", nees.lower_effective, nees.upper_effective,
                   nees.effective_n, nees.consistent_effective ? " consistent" : " NOT consistent",
                   score.states.changes, score.states.changes_per_minute, c.dropped_frames, c.distance, c.sim_seconds,
                   c.wall_seconds);
}

bool writeJson(const std::string& path, const RunScore& score)
{
  std::FILE* f = std::fopen(path.c_str(), "w");
  const std::string text = toJson(score);
  const bool ok = f && std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (f)
    std::fclose(f);
  if (!ok)
    std::cerr << "localize_scenario: cannot write " << path << "\n";
  return ok;
}

//! Every estimate against the interpolated truth, in the true robot frame (along, across its
//! heading), with the covariance rotated into the same frame: where a run's NEES comes from.
bool writeTrace(const std::string& path, const RunData& data)
{
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f)
  {
    std::cerr << "localize_scenario: cannot write " << path << "\n";
    return false;
  }
  std::fprintf(f, "t,e_along_m,e_cross_m,e_yaw_rad,sigma_along_m,sigma_cross_m,sigma_yaw_rad,nees_xy,nees_yaw,"
                  "lamps_labelled,state,t_abs,ex,ey,eyaw\n");
  const double t0 = data.truth.empty() ? 0.0 : data.truth.front().t;
  for (std::size_t i = 0; i < data.estimate.size(); ++i)
  {
    const StampedPose2d& e = data.estimate[i];
    StampedPose2d truth;
    if (!e.has_covariance || !interpolatePose(data.truth, e.t, ScoreOptions().max_truth_gap, truth))
      continue;
    const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
    Eigen::Matrix2d R;
    R << c, s, -s, c;  // map -> true robot frame
    const Eigen::Vector2d d = R * Eigen::Vector2d(e.x - truth.x, e.y - truth.y);
    const Eigen::Matrix2d P = R * e.covariance.topLeftCorner<2, 2>() * R.transpose();
    const double dyaw = std::remainder(e.yaw - truth.yaw, 2.0 * M_PI);
    std::size_t labelled = 0;
    if (i < data.lamps.size())
      for (const ImageLamp& l : data.lamps[i].lamps)
        labelled += l.id.empty() ? 0 : 1;
    const std::string state = i < data.states.size() ? data.states[i].state : std::string();
    std::fprintf(f, "%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%zu,%s,%.6f,%.9g,%.9g,%.9g\n", e.t - t0, d.x(), d.y(), dyaw,
                 std::sqrt(P(0, 0)), std::sqrt(P(1, 1)), std::sqrt(e.covariance(2, 2)), d.dot(P.ldlt().solve(d)),
                 dyaw * dyaw / e.covariance(2, 2), labelled, state.c_str(), e.t, e.x - truth.x, e.y - truth.y, dyaw);
  }
  const bool ok = std::fclose(f) == 0;
  if (!ok)
    std::cerr << "localize_scenario: cannot write " << path << "\n";
  return ok;
}

void printAggregate(const std::string& name, long long first_seed, long long seeds, const Aggregate& g)
{
  const double nees_mean = g.nees_samples > 0 ? g.nees_weighted / static_cast<double>(g.nees_samples)
                                              : std::numeric_limits<double>::quiet_NaN();
  const auto bounds = averageNeesBounds(g.nees_samples, 3, 0.95);
  const bool all_consistent = g.nees_samples > 0 && nees_mean >= bounds.first && nees_mean <= bounds.second;
  const auto eff = averageNeesBounds(g.effective_samples, 3, 0.95);
  const bool all_consistent_eff = g.nees_samples > 0 && nees_mean >= eff.first && nees_mean <= eff.second;
  std::cout << formatString("[aggregate] %s, %zu runs (seeds %lld..%lld): RMSE mean %.2f mm, worst max %.2f mm, worst yaw "
                   "%.3f deg; labels right %zu wrong %zu; NEES mean %.3f [%.3f, %.3f] over %zu samples%s; "
                   "%zu of %zu runs consistent; [%.3f, %.3f] over %.1f effective samples%s, %zu of %zu runs "
                   "consistent for their effective sample counts\n",
                   name.c_str(), g.runs, first_seed, first_seed + seeds - 1, g.rmse_sum / g.runs * 1e3,
                   g.worst_max * 1e3, g.worst_yaw * 180.0 / M_PI, g.right_total, g.wrong_total, nees_mean, bounds.first,
                   bounds.second, g.nees_samples, all_consistent ? " consistent" : " NOT consistent", g.consistent,
                   g.runs, eff.first, eff.second, g.effective_samples,
                   all_consistent_eff ? " consistent" : " NOT consistent", g.consistent_effective, g.runs);
}

}  // namespace

int main(int argc, char** argv)
{
  const Arguments a = parseArguments(argc, argv);
  OfflineRunOptions options;
  if (!loadConfigs(a, options))
    return 2;
  Scenario scenario;
  try
  {
    std::vector<std::string> roots;
    if (!a.package_dir.empty())
      roots.push_back(a.package_dir);
    scenario = loadScenario(a.scenario_path, roots);
  }
  catch (const std::exception& e)
  {
    std::cerr << "localize_scenario: cannot load scenario " << a.scenario_path << ":\n" << e.what() << "\n";
    return 2;
  }
  options.scenario = &scenario;
  options.duration = a.duration;
  options.arrive_at_capture = a.at_capture;
  const long long first_seed = a.seed >= 0 ? a.seed : static_cast<long long>(scenario.seed);
  std::cout << "[offline] scenario " << scenario.name << " (" << a.scenario_path << "), map " << scenario.map_file
            << ", configs " << a.localization_path << " + " << a.vision_path;
  for (const auto& kv : a.sets)
    std::cout << ", " << kv.first << "=" << kv.second;
  for (const auto& kv : a.vision_sets)
    std::cout << ", vision " << kv.first << "=" << kv.second;
  std::cout << "\n";

  Aggregate aggregate;
  for (long long k = 0; k < a.seeds; ++k)
  {
    options.seed = first_seed + k;
    OfflineRunResult run;
    try
    {
      run = runOffline(options);
    }
    catch (const std::exception& e)
    {
      std::cerr << "localize_scenario: run with seed " << options.seed << " failed: " << e.what() << "\n";
      return 1;
    }
    const RunScore score = scoreRun(run.data);
    printRun(scenario.name, static_cast<long long>(options.seed), run, score);
    if (a.report)
    {
      std::cout << formatReport(score);
      for (const std::string& change : run.state_changes)
        std::cout << "[state] " << change << "\n";
    }
    if (!a.json_path.empty() && !writeJson(a.json_path, score))
      return 1;
    if (!a.trace_path.empty() && !writeTrace(a.trace_path, run.data))
      return 1;
    aggregate.add(score);
  }
  if (a.seeds > 1)
    printAggregate(scenario.name, first_seed, a.seeds, aggregate);
  return 0;
}
