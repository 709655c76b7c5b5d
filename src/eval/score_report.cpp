// Presentation of a RunScore: golden-bound checks, the "[score] " report, JSON and TUM export.

#include "ceiling_lamp_nav/config/json.h"
#include "ceiling_lamp_nav/config/text_format.h"
#include "ceiling_lamp_nav/eval/run_score.h"

#include <cmath>
#include <cstdio>
#include <ostream>
#include <sstream>

namespace ceiling_lamp_nav
{
namespace
{
constexpr double kRadToDeg = 180.0 / M_PI;

// NaN and inf are not JSON numbers.
std::string jnum(double v)
{
  return std::isfinite(v) ? formatString("%.9g", v) : "null";
}

std::string jaxis(const AxisStats& a, double scale)
{
  return formatString("{\"n\": %zu, \"min_abs\": %s, \"max_abs\": %s, \"mean\": %s, \"std\": %s, \"rmse\": %s, \"p95_abs\": %s}", a.n,
             jnum(a.min_abs * scale).c_str(), jnum(a.max_abs * scale).c_str(), jnum(a.mean * scale).c_str(),
             jnum(a.std * scale).c_str(), jnum(a.rmse * scale).c_str(), jnum(a.p95_abs * scale).c_str());
}

std::string tableRow(const char* name, const AxisStats& a, double scale, const char* unit)
{
  return formatString("[score]   %-6s %9.2f %9.2f %9.2f %9.2f %9.2f %9.2f  %s\n", name, a.min_abs * scale, a.max_abs * scale,
             a.mean * scale, a.std * scale, a.rmse * scale, a.p95_abs * scale, unit);
}
}  // namespace

std::vector<std::string> checkBounds(const RunScore& score, const ScoreBounds& b)
{
  std::vector<std::string> v;
  const TrajectoryScore& t = score.trajectory;
  const LampScore& l = score.lamps;
  // NaN measured values (nothing matched) violate every bound on them: an empty run never passes.
  auto upper = [&v](const char* bound, const char* what, double value, const std::optional<double>& limit, double scale,
                    const char* unit) {
    if (limit && !(value <= *limit))
      v.push_back(formatString("%s: %s %.4g %s > %.4g %s", bound, what, value * scale, unit, *limit * scale, unit));
  };
  auto upperCount = [&v](const char* bound, const char* what, std::size_t value, const std::optional<std::size_t>& limit) {
    if (limit && value > *limit)
      v.push_back(formatString("%s: %s %zu > %zu", bound, what, value, *limit));
  };
  upper("max_rmse", "position RMSE", t.position.rmse, b.max_rmse, 1e3, "mm");
  upper("max_p95", "position p95", t.position.p95_abs, b.max_p95, 1e3, "mm");
  upper("max_error", "position max error", t.position.max_abs, b.max_error, 1e3, "mm");
  upper("max_abs_x", "max |x error|", t.x.max_abs, b.max_abs_x, 1e3, "mm");
  upper("max_abs_y", "max |y error|", t.y.max_abs, b.max_abs_y, 1e3, "mm");
  upper("max_yaw_error", "max |yaw error|", t.yaw.max_abs, b.max_yaw_error, kRadToDeg, "deg");
  upper("max_yaw_rmse", "yaw RMSE", t.yaw.rmse, b.max_yaw_rmse, kRadToDeg, "deg");
  if (b.max_rpe_trans_pct)
    for (const RpeStats& r : t.rpe)
      if (r.n > 0 && !(r.trans_mean_pct <= *b.max_rpe_trans_pct))
        v.push_back(formatString("max_rpe_trans_pct: mean translation RPE over %.1f m segments %.4g %% > %.4g %%", r.segment,
                        r.trans_mean_pct, *b.max_rpe_trans_pct));
  if (b.max_wrong_labels && !l.has_truth)
    v.push_back("max_wrong_labels: no lamp truth (ground_truth/lamps) to count wrong labels against");
  upperCount("max_wrong_labels", "wrongly labelled lamps", l.wrong, b.max_wrong_labels);
  if (b.max_not_labelled && !l.has_truth)
    v.push_back("max_not_labelled: no lamp truth (ground_truth/lamps) to count unlabelled lamps against");
  upperCount("max_not_labelled", "lamps not labelled", l.not_labelled, b.max_not_labelled);
  upper("max_pixel_error", "mean lamp-centre error", l.pixel_error_mean, b.max_pixel_error, 1.0, "px");
  if (b.min_matched && t.n_matched < *b.min_matched)
    v.push_back(formatString("min_matched: %zu estimates matched with truth < %zu", t.n_matched, *b.min_matched));
  if (b.max_unmatched_fraction)
  {
    const double f = t.n_estimate > 0 ? static_cast<double>(t.n_unmatched) / t.n_estimate : 1.0;
    upper("max_unmatched_fraction", "unmatched fraction", f, b.max_unmatched_fraction, 1.0, "");
  }
  if (b.require_nees_consistent && !t.nees.consistent_effective)
    v.push_back(t.nees.n == 0
                    ? std::string("nees_consistent: no sample with a usable covariance")
                    : formatString("nees_consistent: average NEES %.4g outside its 95%% bounds [%.4g, %.4g] (%zu samples, "
                          "autocorrelation time %.1f, %.1f effective)",
                          t.nees.average, t.nees.lower_effective, t.nees.upper_effective, t.nees.n,
                          t.nees.autocorrelation_time, t.nees.effective_n));
  upper("max_nees", "average NEES", t.nees.average, b.max_nees, 1.0, "");
  const StateScore& st = score.states;
  if ((b.max_state_changes || b.max_state_changes_per_minute) && !st.has_states)
    v.push_back("max_state_changes: no localization states to count changes in");
  else
  {
    upperCount("max_state_changes", "localization state changes", st.changes, b.max_state_changes);
    upper("max_state_changes_per_minute", "localization state changes per minute", st.changes_per_minute,
          b.max_state_changes_per_minute, 1.0, "/min");
  }
  return v;
}

std::string formatReport(const RunScore& score)
{
  const TrajectoryScore& t = score.trajectory;
  const LampScore& l = score.lamps;
  std::string r;
  r += formatString("[score] trajectory: %zu estimates, %zu matched with truth, %zu unmatched; %zu truth poses; %.2f s, %.2f m "
           "travelled\n",
           t.n_estimate, t.n_matched, t.n_unmatched, t.n_truth, t.duration, t.path_length);
  r += formatString("[score] position error: RMSE %.2f mm, p95 %.2f mm, max %.2f mm, mean %.2f mm\n", t.position.rmse * 1e3,
           t.position.p95_abs * 1e3, t.position.max_abs * 1e3, t.position.mean * 1e3);
  r += formatString("[score] yaw error: RMSE %.3f deg, p95 %.3f deg, max %.3f deg\n", t.yaw.rmse * kRadToDeg,
           t.yaw.p95_abs * kRadToDeg, t.yaw.max_abs * kRadToDeg);
  r += "[score] Table I layout (min/max of |e|, mean/std of signed e, std with N-1; e = estimate - truth):\n";
  r += formatString("[score]   %-6s %9s %9s %9s %9s %9s %9s\n", "axis", "min", "max", "mean", "std", "rmse", "p95");
  r += tableRow("x", t.x, 1e3, "mm (map)");
  r += tableRow("y", t.y, 1e3, "mm (map)");
  r += tableRow("along", t.along, 1e3, "mm (robot, along-track)");
  r += tableRow("cross", t.cross, 1e3, "mm (robot, cross-track, left +)");
  r += tableRow("phi", t.yaw, kRadToDeg, "deg");
  for (const RpeStats& p : t.rpe)
  {
    if (p.n == 0)
      r += formatString("[score] RPE over %.1f m: no segment (path %.2f m)\n", p.segment, t.path_length);
    else
      r += formatString("[score] RPE over %.1f m: %zu segments, translation mean %.3f %% (rmse %.3f %%, max %.3f %%), rotation mean "
               "%.4f deg/m (max %.4f deg/m)\n",
               p.segment, p.n, p.trans_mean_pct, p.trans_rmse_pct, p.trans_max_pct, p.rot_mean_deg_per_m,
               p.rot_max_deg_per_m);
  }
  const NeesStats& n = t.nees;
  if (n.n == 0)
    r += formatString("[score] NEES (3 DOF): no usable covariance (%zu singular, %zu without covariance)\n", n.n_singular,
             n.n_without_covariance);
  else
  {
    auto verdict = [&n](bool ok, double upper) {
      return ok ? "consistent" : (n.average > upper ? "OVERCONFIDENT" : "UNDERCONFIDENT");
    };
    r += formatString("[score] NEES (3 DOF): average %.3f (max %.3g) over %zu samples, 95%% bounds [%.3f, %.3f]: %s (%zu singular, "
             "%zu without covariance skipped)\n",
             n.average, n.max, n.n, n.lower, n.upper, verdict(n.consistent, n.upper), n.n_singular,
             n.n_without_covariance);
    r += formatString("[score] NEES, correlated samples: autocorrelation time %.1f samples, %.1f effective, 95%% bounds "
             "[%.3f, %.3f]: %s\n",
             n.autocorrelation_time, n.effective_n, n.lower_effective, n.upper_effective,
             verdict(n.consistent_effective, n.upper_effective));
  }
  const StateScore& st = score.states;
  if (!st.has_states)
    r += "[score] states: none recorded\n";
  else
    r += formatString("[score] states: %zu changes in %.2f s (%.2f per minute); %zu OK, %zu DEGRADED, %zu LOST samples\n",
             st.changes, st.duration, st.changes_per_minute, st.ok, st.degraded, st.lost);
  if (!l.has_truth)
    r += formatString("[score] lamps: %zu detections in %zu images, %zu labelled, %zu unlabelled (no lamp truth: right/wrong "
             "not scored)\n",
             l.detections, l.images, l.labelled, l.detections - l.labelled);
  else
  {
    r += formatString("[score] lamps: %zu detections in %zu images: %zu right, %zu wrong, %zu not labelled, %zu false detections, "
             "%zu true lamps missed; %zu images without truth, %zu truth images without output\n",
             l.detections, l.images, l.right, l.wrong, l.not_labelled, l.false_detections, l.missed,
             l.images_without_truth, l.truth_images_without_output);
    for (const std::string& w : l.wrong_examples)
      r += "[score]   wrong: " + w + "\n";
    if (l.pixel_pairs > 0)
      r += formatString("[score] lamp centres: mean %.3f px, max %.3f px over %zu detections\n", l.pixel_error_mean,
               l.pixel_error_max, l.pixel_pairs);
    else
      r += "[score] lamp centres: no pixel truth\n";
  }
  return r;
}

std::string toJson(const RunScore& score, const std::vector<std::string>& violations)
{
  const TrajectoryScore& t = score.trajectory;
  const LampScore& l = score.lamps;
  std::ostringstream o;
  o << "{\n  \"units\": {\"position\": \"m\", \"yaw\": \"deg\", \"rpe_translation\": \"%\", \"rpe_rotation\": \"deg/m\", "
       "\"pixel\": \"px\"},\n";
  o << formatString("  \"trajectory\": {\"n_estimate\": %zu, \"n_truth\": %zu, \"n_matched\": %zu, \"n_unmatched\": %zu, "
           "\"duration\": %s, \"path_length\": %s,\n",
           t.n_estimate, t.n_truth, t.n_matched, t.n_unmatched, jnum(t.duration).c_str(), jnum(t.path_length).c_str());
  o << "    \"position\": " << jaxis(t.position, 1.0) << ",\n";
  o << "    \"x\": " << jaxis(t.x, 1.0) << ",\n";
  o << "    \"y\": " << jaxis(t.y, 1.0) << ",\n";
  o << "    \"along\": " << jaxis(t.along, 1.0) << ",\n";
  o << "    \"cross\": " << jaxis(t.cross, 1.0) << ",\n";
  o << "    \"yaw\": " << jaxis(t.yaw, kRadToDeg) << ",\n";
  o << "    \"rpe\": [";
  for (std::size_t i = 0; i < t.rpe.size(); ++i)
  {
    const RpeStats& p = t.rpe[i];
    o << (i ? ", " : "")
      << formatString("{\"segment\": %s, \"n\": %zu, \"trans_mean_pct\": %s, \"trans_rmse_pct\": %s, \"trans_max_pct\": %s, "
             "\"rot_mean_deg_per_m\": %s, \"rot_max_deg_per_m\": %s}",
             jnum(p.segment).c_str(), p.n, jnum(p.trans_mean_pct).c_str(), jnum(p.trans_rmse_pct).c_str(),
             jnum(p.trans_max_pct).c_str(), jnum(p.rot_mean_deg_per_m).c_str(), jnum(p.rot_max_deg_per_m).c_str());
  }
  o << "],\n";
  o << formatString("    \"nees\": {\"dof\": 3, \"n\": %zu, \"n_singular\": %zu, \"n_without_covariance\": %zu, \"average\": %s, "
           "\"max\": %s, \"lower\": %s, \"upper\": %s, \"consistent\": %s, \"autocorrelation_time\": %s, "
           "\"effective_n\": %s, \"lower_effective\": %s, \"upper_effective\": %s, \"consistent_effective\": %s}},\n",
           t.nees.n, t.nees.n_singular, t.nees.n_without_covariance, jnum(t.nees.average).c_str(),
           jnum(t.nees.max).c_str(), jnum(t.nees.lower).c_str(), jnum(t.nees.upper).c_str(),
           t.nees.consistent ? "true" : "false", jnum(t.nees.autocorrelation_time).c_str(),
           jnum(t.nees.effective_n).c_str(), jnum(t.nees.lower_effective).c_str(),
           jnum(t.nees.upper_effective).c_str(), t.nees.consistent_effective ? "true" : "false");
  o << formatString("  \"lamps\": {\"has_truth\": %s, \"has_pixel_truth\": %s, \"images\": %zu, \"images_without_truth\": %zu, "
           "\"truth_images_without_output\": %zu, \"detections\": %zu, \"labelled\": %zu, \"right\": %zu, \"wrong\": %zu, "
           "\"not_labelled\": %zu, \"false_detections\": %zu, \"missed\": %zu, \"pixel_pairs\": %zu, "
           "\"pixel_error_mean\": %s, \"pixel_error_max\": %s, \"wrong_examples\": [",
           l.has_truth ? "true" : "false", l.has_pixel_truth ? "true" : "false", l.images, l.images_without_truth,
           l.truth_images_without_output, l.detections, l.labelled, l.right, l.wrong, l.not_labelled,
           l.false_detections, l.missed, l.pixel_pairs, jnum(l.pixel_error_mean).c_str(),
           jnum(l.pixel_error_max).c_str());
  for (std::size_t i = 0; i < l.wrong_examples.size(); ++i)
    o << (i ? ", " : "") << jsonString(l.wrong_examples[i]);
  o << "]},\n";
  const StateScore& st = score.states;
  o << formatString("  \"states\": {\"has_states\": %s, \"samples\": %zu, \"changes\": %zu, \"duration\": %s, "
           "\"changes_per_minute\": %s, \"ok\": %zu, \"degraded\": %zu, \"lost\": %zu},\n",
           st.has_states ? "true" : "false", st.samples, st.changes, jnum(st.duration).c_str(),
           jnum(st.changes_per_minute).c_str(), st.ok, st.degraded, st.lost);
  o << "  \"violations\": [";
  for (std::size_t i = 0; i < violations.size(); ++i)
    o << (i ? ", " : "") << jsonString(violations[i]);
  o << "],\n  \"passed\": " << (violations.empty() ? "true" : "false") << "\n}\n";
  return o.str();
}

std::string tumLine(const StampedPose2d& p)
{
  // Rotation about z by yaw: q = (0, 0, sin(yaw/2), cos(yaw/2)).
  return formatString("%.9f %.9f %.9f 0 0 0 %.9f %.9f", p.t, p.x, p.y, std::sin(0.5 * p.yaw), std::cos(0.5 * p.yaw));
}

void writeTum(std::ostream& out, const Trajectory2d& trajectory)
{
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (const StampedPose2d& p : trajectory)
    out << tumLine(p) << '\n';
}

}  // namespace ceiling_lamp_nav
