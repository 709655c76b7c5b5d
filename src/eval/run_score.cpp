#include "ceiling_lamp_nav/eval/run_score.h"

#include "ceiling_lamp_nav/localization/chi_square.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace ceiling_lamp_nav
{
namespace
{
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxWrongExamples = 10;

struct Se2
{
  double x, y, yaw;
};

Se2 between(const Se2& a, const Se2& b)  // a^-1 * b
{
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const double dx = b.x - a.x, dy = b.y - a.y;
  return {c * dx + s * dy, -s * dx + c * dy, wrapAngle(b.yaw - a.yaw)};
}

Trajectory2d sortedByTime(const Trajectory2d& in)
{
  Trajectory2d out = in;
  std::stable_sort(out.begin(), out.end(), [](const StampedPose2d& a, const StampedPose2d& b) { return a.t < b.t; });
  return out;
}

// Cumulative path length (m) of a sorted truth trajectory at each of its samples.
std::vector<double> cumulativePath(const Trajectory2d& truth)
{
  std::vector<double> s(truth.size(), 0.0);
  for (std::size_t i = 1; i < truth.size(); ++i)
    s[i] = s[i - 1] + std::hypot(truth[i].x - truth[i - 1].x, truth[i].y - truth[i - 1].y);
  return s;
}

double pathAt(const Trajectory2d& truth, const std::vector<double>& s, double t)
{
  const auto it = std::lower_bound(truth.begin(), truth.end(), t, [](const StampedPose2d& p, double tt) { return p.t < tt; });
  if (it == truth.end())
    return s.back();
  const std::size_t j = static_cast<std::size_t>(it - truth.begin());
  if (j == 0 || it->t == t)
    return s[j];
  const double f = (t - truth[j - 1].t) / (truth[j].t - truth[j - 1].t);
  return s[j - 1] + f * (s[j] - s[j - 1]);
}

bool isFiniteNonEmpty(const ImageLamp& l)
{
  return std::isfinite(l.u) && std::isfinite(l.v);
}

std::string describeLamp(const ImageLamp& l)
{
  std::ostringstream o;
  o.precision(1);
  o << std::fixed << "(" << l.u << ", " << l.v << ") px";
  return o.str();
}

//! Estimates paired with the truth interpolated at their stamps (time order), and their errors.
struct MatchedPoses
{
  std::vector<StampedPose2d> est, truth;
  std::vector<double> ex, ey, ealong, ecross, eyaw, epos;  // estimate - truth: map axes, robot axes, yaw, norm
  std::vector<double> path;                                 // truth path length (m) at each pair
  std::size_t unmatched = 0;                                // estimates without truth
};

// Both trajectories sorted by time.
MatchedPoses matchPoses(const Trajectory2d& estimate, const Trajectory2d& truth, double max_truth_gap)
{
  MatchedPoses m;
  const std::vector<double> s_truth = truth.empty() ? std::vector<double>{} : cumulativePath(truth);
  for (const StampedPose2d& e : estimate)
  {
    StampedPose2d g;
    if (!interpolatePose(truth, e.t, max_truth_gap, g))
    {
      ++m.unmatched;
      continue;
    }
    const double dx = e.x - g.x, dy = e.y - g.y;
    const double c = std::cos(g.yaw), s = std::sin(g.yaw);
    m.ex.push_back(dx);
    m.ey.push_back(dy);
    m.ealong.push_back(c * dx + s * dy);
    m.ecross.push_back(-s * dx + c * dy);
    m.eyaw.push_back(wrapAngle(e.yaw - g.yaw));
    m.epos.push_back(std::hypot(dx, dy));
    m.path.push_back(pathAt(truth, s_truth, e.t));
    m.est.push_back(e);
    m.truth.push_back(g);
  }
  return m;
}

// Relative pose error over every stretch of at least `d` m of truth path, each from one pair on.
RpeStats rpeStats(const MatchedPoses& m, double d)
{
  const std::vector<StampedPose2d>& est_m = m.est;
  const std::vector<StampedPose2d>& truth_m = m.truth;
  const std::vector<double>& path = m.path;
  RpeStats r;
  r.segment = d;
  double sum_t = 0.0, sum_t2 = 0.0, sum_r = 0.0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < est_m.size() && d > 0.0; ++i)
  {
    j = std::max(j, i + 1);
    while (j < est_m.size() && path[j] - path[i] < d)
      ++j;
    if (j >= est_m.size())
      break;
    const double travelled = path[j] - path[i];
    const Se2 rel_truth = between({truth_m[i].x, truth_m[i].y, truth_m[i].yaw}, {truth_m[j].x, truth_m[j].y, truth_m[j].yaw});
    const Se2 rel_est = between({est_m[i].x, est_m[i].y, est_m[i].yaw}, {est_m[j].x, est_m[j].y, est_m[j].yaw});
    const Se2 err = between(rel_truth, rel_est);
    const double tp = 100.0 * std::hypot(err.x, err.y) / travelled;
    const double rd = std::abs(err.yaw) * 180.0 / M_PI / travelled;
    ++r.n;
    sum_t += tp;
    sum_t2 += tp * tp;
    sum_r += rd;
    r.trans_max_pct = std::max(r.trans_max_pct, tp);
    r.rot_max_deg_per_m = std::max(r.rot_max_deg_per_m, rd);
  }
  if (r.n > 0)
  {
    r.trans_mean_pct = sum_t / r.n;
    r.trans_rmse_pct = std::sqrt(sum_t2 / r.n);
    r.rot_mean_deg_per_m = sum_r / r.n;
  }
  else
  {
    r.trans_mean_pct = r.trans_rmse_pct = r.trans_max_pct = r.rot_mean_deg_per_m = r.rot_max_deg_per_m = kNaN;
  }
  return r;
}

enum class NeesSample
{
  Used,
  WithoutCovariance,
  Singular,
};

// NEES (3 dof) of pair i into `nees`, or why the pair has none.
NeesSample pairNees(const MatchedPoses& m, std::size_t i, double& nees)
{
  const StampedPose2d& est = m.est[i];
  if (!est.has_covariance)
    return NeesSample::WithoutCovariance;
  const Eigen::Matrix3d P = 0.5 * (est.covariance + est.covariance.transpose());
  if (!P.allFinite())
    return NeesSample::Singular;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(P);
  const Eigen::Vector3d ev = es.eigenvalues();
  // A (near) zero eigenvalue claims perfect knowledge of some direction: the NEES is not
  // defined there, so the sample is skipped and counted rather than inflating the average.
  if (!(ev.minCoeff() > 1e-12 * std::max(ev.maxCoeff(), 0.0)) || !(ev.minCoeff() > 0.0))
    return NeesSample::Singular;
  const Eigen::Vector3d e(m.ex[i], m.ey[i], m.eyaw[i]);
  const Eigen::Vector3d z = es.eigenvectors().transpose() * e;
  nees = (z.array().square() / ev.array()).sum();
  return NeesSample::Used;
}

NeesStats neesStats(const MatchedPoses& m, double confidence)
{
  NeesStats nees;
  nees.max = 0.0;
  double sum = 0.0;
  std::vector<double> series;
  series.reserve(m.est.size());
  for (std::size_t i = 0; i < m.est.size(); ++i)
  {
    double v = 0.0;
    const NeesSample sample = pairNees(m, i, v);
    if (sample == NeesSample::WithoutCovariance)
      ++nees.n_without_covariance;
    if (sample == NeesSample::Singular)
      ++nees.n_singular;
    if (sample != NeesSample::Used)
      continue;
    sum += v;
    series.push_back(v);
    nees.max = std::max(nees.max, v);
    ++nees.n;
  }
  if (nees.n > 0)
  {
    nees.average = sum / nees.n;
    const auto bounds = averageNeesBounds(nees.n, 3, confidence);
    nees.lower = bounds.first;
    nees.upper = bounds.second;
    nees.consistent = nees.average >= nees.lower && nees.average <= nees.upper;
    nees.autocorrelation_time = integratedAutocorrelationTime(series);
    nees.effective_n = static_cast<double>(nees.n) / nees.autocorrelation_time;
    const auto eff = averageNeesBounds(nees.effective_n, 3, confidence);
    nees.lower_effective = eff.first;
    nees.upper_effective = eff.second;
    nees.consistent_effective = nees.average >= nees.lower_effective && nees.average <= nees.upper_effective;
  }
  else
  {
    nees.average = nees.max = nees.lower = nees.upper = kNaN;
  }
  return nees;
}

void addWrong(LampScore& score, double t, const std::string& what)
{
  ++score.wrong;
  if (score.wrong_examples.size() < kMaxWrongExamples)
  {
    std::ostringstream o;
    o.precision(3);
    o << std::fixed << "t=" << t << " s: " << what;
    score.wrong_examples.push_back(o.str());
  }
}

// Index of the truth image (sorted by time) with the stamp closest to t within `tolerance` (s);
// truth.size() when there is none.
std::size_t closestTruthImage(const std::vector<ImageLamps>& truth, double t, double tolerance)
{
  const auto it =
      std::lower_bound(truth.begin(), truth.end(), t, [](const ImageLamps& a, double tt) { return a.t < tt; });
  std::size_t best = truth.size();
  double best_dt = tolerance;
  for (auto c : {it, it == truth.begin() ? truth.end() : it - 1})
  {
    if (c == truth.end())
      continue;
    const double dt = std::abs(c->t - t);
    if (dt <= best_dt)
    {
      best_dt = dt;
      best = static_cast<std::size_t>(c - truth.begin());
    }
  }
  return best;
}

struct LampPair
{
  double d;  // (px)
  std::size_t det, tru;
};

// Detection-truth pairs within `match_px`, closest first.
std::vector<LampPair> candidatePairs(const std::vector<ImageLamp>& detected, const std::vector<ImageLamp>& true_lamps,
                                     double match_px)
{
  std::vector<LampPair> pairs;
  for (std::size_t i = 0; i < detected.size(); ++i)
    for (std::size_t k = 0; k < true_lamps.size(); ++k)
    {
      const double d = std::hypot(detected[i].u - true_lamps[k].u, detected[i].v - true_lamps[k].v);
      if (d <= match_px)
        pairs.push_back({d, i, k});
    }
  std::sort(pairs.begin(), pairs.end(), [](const LampPair& a, const LampPair& b) { return a.d < b.d; });
  return pairs;
}

// One image against pixel truth (or no true lamp in view): pairs by pixel distance; adds the lamp
// centre errors to `pixel_sum` (px).
void scoreImageByPixels(const ImageLamps& image, const std::vector<ImageLamp>& true_lamps, double match_px,
                        LampScore& score, double& pixel_sum)
{
  // Greedy assignment, closest pairs first: with lamps metres apart and errors of pixels the
  // greedy and the optimal assignment agree.
  const std::vector<LampPair> pairs = candidatePairs(image.lamps, true_lamps, match_px);
  std::vector<bool> det_done(image.lamps.size(), false), tru_done(true_lamps.size(), false);
  for (const LampPair& p : pairs)
  {
    if (det_done[p.det] || tru_done[p.tru])
      continue;
    det_done[p.det] = tru_done[p.tru] = true;
    const ImageLamp& det = image.lamps[p.det];
    const ImageLamp& tru = true_lamps[p.tru];
    ++score.pixel_pairs;
    pixel_sum += p.d;
    score.pixel_error_max = std::max(score.pixel_error_max, p.d);
    if (det.id.empty())
      ++score.not_labelled;
    else if (det.id == tru.id)
      ++score.right;
    else
      addWrong(score, image.t, "lamp at " + describeLamp(det) + " labelled " + det.id + ", truth " + tru.id);
  }
  for (std::size_t i = 0; i < image.lamps.size(); ++i)
  {
    if (det_done[i])
      continue;
    ++score.false_detections;
    if (!image.lamps[i].id.empty())
      addWrong(score, image.t, "detection at " + describeLamp(image.lamps[i]) + " labelled " + image.lamps[i].id +
                                   " is no lamp of the truth image");
  }
  score.missed += static_cast<std::size_t>(std::count(tru_done.begin(), tru_done.end(), false));
}

// One image against truth with ids only: each true id can be claimed once.
void scoreImageByIds(const ImageLamps& image, const std::vector<ImageLamp>& true_lamps, LampScore& score)
{
  std::vector<bool> claimed(true_lamps.size(), false);
  for (const ImageLamp& det : image.lamps)
  {
    if (det.id.empty())
    {
      ++score.not_labelled;
      continue;
    }
    bool found = false;
    for (std::size_t k = 0; k < true_lamps.size() && !found; ++k)
      if (!claimed[k] && true_lamps[k].id == det.id)
        found = claimed[k] = true;
    if (found)
      ++score.right;
    else
      addWrong(score, image.t, "labelled " + det.id + ", not among the lamps in view");
  }
  if (true_lamps.size() > image.lamps.size())
    score.missed += true_lamps.size() - image.lamps.size();
}
}  // namespace

double percentile(std::vector<double> values, double p)
{
  if (values.empty())
    return kNaN;
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (rank - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

AxisStats axisStats(const std::vector<double>& e)
{
  AxisStats s;
  s.n = e.size();
  if (e.empty())
  {
    s.min_abs = s.max_abs = s.mean = s.std = s.rmse = s.p95_abs = kNaN;
    return s;
  }
  std::vector<double> abs_e(e.size());
  std::transform(e.begin(), e.end(), abs_e.begin(), [](double v) { return std::abs(v); });
  s.min_abs = *std::min_element(abs_e.begin(), abs_e.end());
  s.max_abs = *std::max_element(abs_e.begin(), abs_e.end());
  const double n = static_cast<double>(e.size());
  s.mean = std::accumulate(e.begin(), e.end(), 0.0) / n;
  double ss = 0.0, sq = 0.0;
  for (double v : e)
  {
    ss += (v - s.mean) * (v - s.mean);
    sq += v * v;
  }
  s.std = e.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  s.rmse = std::sqrt(sq / n);
  s.p95_abs = percentile(abs_e, 95.0);
  return s;
}

bool interpolatePose(const Trajectory2d& truth, double t, double max_gap, StampedPose2d& out)
{
  if (truth.empty() || !std::isfinite(t))
    return false;
  const auto it = std::lower_bound(truth.begin(), truth.end(), t, [](const StampedPose2d& p, double tt) { return p.t < tt; });
  if (it != truth.end() && it->t == t)
  {
    out = *it;
    return true;
  }
  if (it == truth.begin() || it == truth.end())
    return false;
  const StampedPose2d& a = *(it - 1);
  const StampedPose2d& b = *it;
  if (b.t - a.t > max_gap)
    return false;
  const double f = (t - a.t) / (b.t - a.t);
  out = StampedPose2d{};
  out.t = t;
  out.x = a.x + f * (b.x - a.x);
  out.y = a.y + f * (b.y - a.y);
  out.yaw = wrapAngle(a.yaw + f * wrapAngle(b.yaw - a.yaw));
  return true;
}

TrajectoryScore scoreTrajectory(const Trajectory2d& estimate_in, const Trajectory2d& truth_in, const ScoreOptions& options)
{
  const Trajectory2d estimate = sortedByTime(estimate_in);
  const Trajectory2d truth = sortedByTime(truth_in);
  TrajectoryScore score;
  score.n_estimate = estimate.size();
  score.n_truth = truth.size();

  const MatchedPoses m = matchPoses(estimate, truth, options.max_truth_gap);
  score.n_unmatched = m.unmatched;
  score.n_matched = m.est.size();
  score.x = axisStats(m.ex);
  score.y = axisStats(m.ey);
  score.along = axisStats(m.ealong);
  score.cross = axisStats(m.ecross);
  score.yaw = axisStats(m.eyaw);
  score.position = axisStats(m.epos);
  if (!m.est.empty())
  {
    score.duration = m.est.back().t - m.est.front().t;
    score.path_length = m.path.back() - m.path.front();
  }
  for (double d : options.rpe_segments)
    score.rpe.push_back(rpeStats(m, d));
  score.nees = neesStats(m, options.nees_confidence);
  return score;
}

double integratedAutocorrelationTime(const std::vector<double>& x)
{
  const std::size_t n = x.size();
  if (n < 4)
    return 1.0;
  double mean = 0.0;
  for (double v : x)
    mean += v;
  mean /= static_cast<double>(n);
  double c0 = 0.0;
  for (double v : x)
    c0 += (v - mean) * (v - mean);
  if (!(c0 > 0.0))
    return 1.0;
  double tau = 1.0;
  for (std::size_t k = 1; k < n / 2; ++k)
  {
    double ck = 0.0;
    for (std::size_t i = 0; i + k < n; ++i)
      ck += (x[i] - mean) * (x[i + k] - mean);
    tau += 2.0 * ck / c0;
    if (static_cast<double>(k) >= 5.0 * tau)
      break;
  }
  return std::max(1.0, tau);
}

LampScore scoreLamps(const std::vector<ImageLamps>& labelled_in, const std::vector<ImageLamps>& truth_in,
                     const ScoreOptions& options)
{
  LampScore score;
  score.has_truth = !truth_in.empty();
  std::vector<ImageLamps> truth = truth_in;
  std::stable_sort(truth.begin(), truth.end(), [](const ImageLamps& a, const ImageLamps& b) { return a.t < b.t; });
  std::vector<bool> truth_used(truth.size(), false);
  double pixel_sum = 0.0;
  score.pixel_error_max = 0.0;

  for (const ImageLamps& image : labelled_in)
  {
    ++score.images;
    score.detections += image.lamps.size();
    for (const ImageLamp& l : image.lamps)
      score.labelled += l.id.empty() ? 0 : 1;
    if (!score.has_truth)
      continue;

    // The truth image with the closest stamp.
    const std::size_t best = closestTruthImage(truth, image.t, options.lamp_stamp_tolerance);
    if (best == truth.size())
    {
      ++score.images_without_truth;
      continue;
    }
    truth_used[best] = true;
    const std::vector<ImageLamp>& true_lamps = truth[best].lamps;

    const bool pixel_mode = !true_lamps.empty() && std::all_of(true_lamps.begin(), true_lamps.end(), isFiniteNonEmpty);
    if (pixel_mode || true_lamps.empty())
    {
      score.has_pixel_truth = score.has_pixel_truth || pixel_mode;
      scoreImageByPixels(image, true_lamps, options.lamp_match_px, score, pixel_sum);
    }
    else
      scoreImageByIds(image, true_lamps, score);
  }
  for (std::size_t k = 0; k < truth.size(); ++k)
    if (!truth_used[k] && !truth[k].lamps.empty())
      ++score.truth_images_without_output;
  score.pixel_error_mean = score.pixel_pairs > 0 ? pixel_sum / score.pixel_pairs : kNaN;
  if (score.pixel_pairs == 0)
    score.pixel_error_max = kNaN;
  return score;
}

StateScore scoreStates(const std::vector<StampedState>& states_in)
{
  StateScore score;
  std::vector<StampedState> states = states_in;
  std::stable_sort(states.begin(), states.end(),
                   [](const StampedState& a, const StampedState& b) { return a.t < b.t; });
  score.has_states = !states.empty();
  score.samples = states.size();
  for (std::size_t i = 0; i < states.size(); ++i)
  {
    const std::string& s = states[i].state;
    score.ok += s == "OK" ? 1 : 0;
    score.degraded += s == "DEGRADED" ? 1 : 0;
    score.lost += s == "LOST" ? 1 : 0;
    if (i > 0 && s != states[i - 1].state)
      ++score.changes;
  }
  if (states.size() >= 2)
    score.duration = states.back().t - states.front().t;
  if (score.duration > 0.0)
    score.changes_per_minute = 60.0 * static_cast<double>(score.changes) / score.duration;
  return score;
}

RunScore scoreRun(const RunData& data, const ScoreOptions& options)
{
  RunScore score;
  score.trajectory = scoreTrajectory(data.estimate, data.truth, options);
  score.lamps = scoreLamps(data.lamps, data.truth_lamps, options);
  score.states = scoreStates(data.states);
  return score;
}

}  // namespace ceiling_lamp_nav
