// score_run: scores a replay's outputs (localization/pose, lamps) against ground truth from bags.
// No ROS master needed. Exit status: 0 scored (and every given bound holds), 1 a bound is
// violated (each named on a "[score] FAIL" line), 2 bad arguments or unreadable bags.
#include "ceiling_lamp_nav/eval/run_score.h"
#include "ceiling_lamp_nav/bag/bag_trajectories.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

using namespace ceiling_lamp_nav;

namespace
{
const char* kUsage =
    "usage: score_run --truth TRUTH.bag --estimate OUTPUT.bag [options] [bounds]\n"
    "Scores localization/pose and lamps of OUTPUT.bag against ground_truth/pose (and ground_truth/lamps\n"
    "when present) of TRUTH.bag (the same file may be given twice). Report lines start with '[score] '.\n"
    "options:\n"
    "  --tum-prefix PREFIX        write PREFIX_truth.tum and PREFIX_estimate.tum (timestamp tx ty tz qx qy qz qw)\n"
    "  --json OUT.json            write the figures (and violated bounds) as JSON\n"
    "  --truth-topic T            default ground_truth/pose (geometry_msgs/PoseStamped)\n"
    "  --truth-lamps-topic T      default ground_truth/lamps (ceiling_lamp_nav/LampArray, optional)\n"
    "  --estimate-topic T         default localization/pose (geometry_msgs/PoseWithCovarianceStamped)\n"
    "  --lamps-topic T            default lamps (ceiling_lamp_nav/LampArray with ids, optional)\n"
    "  --status-topic T           default localization/status (ceiling_lamp_nav/LocalizationStatus, optional)\n"
    "  --max-truth-gap S          longest truth gap interpolated across (s, default 0.5)\n"
    "  --rpe-segments D1,D2,..    relative-pose-error segment lengths (m, default 1,5)\n"
    "  --lamp-match-px PX         detection-to-true-lamp pairing gate (px, default 25)\n"
    "  --lamp-stamp-tolerance S   image stamp matching tolerance (s, default 1e-4)\n"
    "bounds (exit 1 when violated):\n"
    "  --max-rmse M  --max-p95 M  --max-error M  --max-abs-x M  --max-abs-y M      position (m)\n"
    "  --max-yaw-error DEG  --max-yaw-rmse DEG                                      heading (deg)\n"
    "  --max-rpe-trans PCT         mean translation RPE for every segment length (%)\n"
    "  --max-wrong-labels N  --max-not-labelled N  --max-pixel-error PX\n"
    "  --min-matched N  --max-unmatched-fraction F  --max-nees X  --require-nees-consistent\n"
    "  --max-state-changes N  --max-state-changes-per-minute R   localization/status changes (every\n"
    "                             change of OK / DEGRADED / LOST counts)\n";

[[noreturn]] void usageError(const std::string& what)
{
  std::cerr << "score_run: " << what << "\n" << kUsage;
  std::exit(2);
}

double parseDouble(const std::string& opt, const std::string& value)
{
  try
  {
    std::size_t used = 0;
    const double v = std::stod(value, &used);
    if (used == value.size() && std::isfinite(v))
      return v;
  }
  catch (const std::exception&)
  {
  }
  usageError(opt + ": expected a finite number, got '" + value + "'");
}

std::size_t parseCount(const std::string& opt, const std::string& value)
{
  const double v = parseDouble(opt, value);
  if (v < 0.0 || std::floor(v) != v)
    usageError(opt + ": expected a non-negative integer, got '" + value + "'");
  return static_cast<std::size_t>(v);
}

bool writeFile(const std::string& path, const std::function<void(std::ostream&)>& write)
{
  std::ofstream out(path);
  if (!out)
  {
    std::cerr << "score_run: cannot write " << path << "\n";
    return false;
  }
  write(out);
  out.close();
  if (!out)
  {
    std::cerr << "score_run: error while writing " << path << "\n";
    return false;
  }
  std::cout << "[score] wrote " << path << "\n";
  return true;
}

using ValueOptions = std::map<std::string, std::function<void(const std::string&, const std::string&)>>;

//! Applies the arguments (`with_value`: the options taking a value); false after --help.
bool parseCommandLine(int argc, char** argv, const ValueOptions& with_value, ScoreBounds& bounds)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help")
    {
      std::cout << kUsage;
      return false;
    }
    if (arg == "--require-nees-consistent")
    {
      bounds.require_nees_consistent = true;
      continue;
    }
    const auto it = with_value.find(arg);
    if (it == with_value.end())
      usageError("unknown argument '" + arg + "'");
    if (i + 1 >= argc)
      usageError(arg + ": missing value");
    it->second(arg, argv[++i]);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv)
{
  std::string truth_bag, estimate_bag, tum_prefix, json_path;
  BagTopics topics;
  ScoreOptions options;
  ScoreBounds bounds;
  constexpr double deg = M_PI / 180.0;

  // Options taking a value.
  const ValueOptions with_value = {
      {"--truth", [&](const std::string&, const std::string& v) { truth_bag = v; }},
      {"--estimate", [&](const std::string&, const std::string& v) { estimate_bag = v; }},
      {"--tum-prefix", [&](const std::string&, const std::string& v) { tum_prefix = v; }},
      {"--json", [&](const std::string&, const std::string& v) { json_path = v; }},
      {"--truth-topic", [&](const std::string&, const std::string& v) { topics.truth_pose = v; }},
      {"--truth-lamps-topic", [&](const std::string&, const std::string& v) { topics.truth_lamps = v; }},
      {"--estimate-topic", [&](const std::string&, const std::string& v) { topics.estimate_pose = v; }},
      {"--lamps-topic", [&](const std::string&, const std::string& v) { topics.lamps = v; }},
      {"--status-topic", [&](const std::string&, const std::string& v) { topics.status = v; }},
      {"--max-truth-gap", [&](const std::string& o, const std::string& v) { options.max_truth_gap = parseDouble(o, v); }},
      {"--lamp-match-px", [&](const std::string& o, const std::string& v) { options.lamp_match_px = parseDouble(o, v); }},
      {"--lamp-stamp-tolerance",
       [&](const std::string& o, const std::string& v) { options.lamp_stamp_tolerance = parseDouble(o, v); }},
      {"--rpe-segments",
       [&](const std::string& o, const std::string& v) {
         options.rpe_segments.clear();
         std::stringstream ss(v);
         std::string item;
         while (std::getline(ss, item, ','))
         {
           const double d = parseDouble(o, item);
           if (d <= 0.0)
             usageError(o + ": segment lengths must be > 0 m, got '" + item + "'");
           options.rpe_segments.push_back(d);
         }
       }},
      {"--max-rmse", [&](const std::string& o, const std::string& v) { bounds.max_rmse = parseDouble(o, v); }},
      {"--max-p95", [&](const std::string& o, const std::string& v) { bounds.max_p95 = parseDouble(o, v); }},
      {"--max-error", [&](const std::string& o, const std::string& v) { bounds.max_error = parseDouble(o, v); }},
      {"--max-abs-x", [&](const std::string& o, const std::string& v) { bounds.max_abs_x = parseDouble(o, v); }},
      {"--max-abs-y", [&](const std::string& o, const std::string& v) { bounds.max_abs_y = parseDouble(o, v); }},
      {"--max-yaw-error", [&](const std::string& o, const std::string& v) { bounds.max_yaw_error = parseDouble(o, v) * deg; }},
      {"--max-yaw-rmse", [&](const std::string& o, const std::string& v) { bounds.max_yaw_rmse = parseDouble(o, v) * deg; }},
      {"--max-rpe-trans", [&](const std::string& o, const std::string& v) { bounds.max_rpe_trans_pct = parseDouble(o, v); }},
      {"--max-wrong-labels", [&](const std::string& o, const std::string& v) { bounds.max_wrong_labels = parseCount(o, v); }},
      {"--max-not-labelled", [&](const std::string& o, const std::string& v) { bounds.max_not_labelled = parseCount(o, v); }},
      {"--max-pixel-error", [&](const std::string& o, const std::string& v) { bounds.max_pixel_error = parseDouble(o, v); }},
      {"--min-matched", [&](const std::string& o, const std::string& v) { bounds.min_matched = parseCount(o, v); }},
      {"--max-state-changes",
       [&](const std::string& o, const std::string& v) { bounds.max_state_changes = parseCount(o, v); }},
      {"--max-state-changes-per-minute",
       [&](const std::string& o, const std::string& v) { bounds.max_state_changes_per_minute = parseDouble(o, v); }},
      {"--max-unmatched-fraction",
       [&](const std::string& o, const std::string& v) { bounds.max_unmatched_fraction = parseDouble(o, v); }},
      {"--max-nees", [&](const std::string& o, const std::string& v) { bounds.max_nees = parseDouble(o, v); }},
  };
  if (!parseCommandLine(argc, argv, with_value, bounds))
    return 0;
  if (truth_bag.empty() || estimate_bag.empty())
    usageError("--truth and --estimate are required");

  RunData data;
  BagReadInfo info;
  try
  {
    info = readRunFromBags(truth_bag, estimate_bag, topics, data);
  }
  catch (const std::exception& e)
  {
    std::cerr << "score_run: " << e.what() << "\n";
    return 2;
  }
  std::cout << "[score] truth: " << truth_bag << " (" << data.truth.size() << " poses on " << topics.truth_pose << ", "
            << (info.has_truth_lamps ? std::to_string(data.truth_lamps.size()) + " images on " + topics.truth_lamps
                                     : "no " + topics.truth_lamps)
            << ")\n";
  std::cout << "[score] estimate: " << estimate_bag << " (" << data.estimate.size() << " poses on "
            << topics.estimate_pose << ", "
            << (info.has_lamps ? std::to_string(data.lamps.size()) + " images on " + topics.lamps : "no " + topics.lamps)
            << ")\n";

  const RunScore score = scoreRun(data, options);
  std::cout << formatReport(score);
  const std::vector<std::string> violations = checkBounds(score, bounds);
  for (const std::string& v : violations)
    std::cout << "[score] FAIL " << v << "\n";

  bool io_ok = true;
  if (!tum_prefix.empty())
  {
    io_ok &= writeFile(tum_prefix + "_truth.tum", [&](std::ostream& o) { writeTum(o, data.truth); });
    io_ok &= writeFile(tum_prefix + "_estimate.tum", [&](std::ostream& o) { writeTum(o, data.estimate); });
  }
  if (!json_path.empty())
    io_ok &= writeFile(json_path, [&](std::ostream& o) { o << toJson(score, violations); });

  if (!violations.empty())
  {
    std::cout << "[score] result: FAILED (" << violations.size() << " bound(s) violated)\n";
    return 1;
  }
  std::cout << "[score] result: " << (io_ok ? "OK" : "OK but an output file could not be written") << "\n";
  return io_ok ? 0 : 2;
}
