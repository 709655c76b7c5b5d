#include "ceiling_lamp_nav/localization/lamp_localizer.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ceiling_lamp_nav
{

bool parseCorrectionMode(const std::string& s, CorrectionMode* mode)
{
  if (s == "filter")
    *mode = CorrectionMode::Filter;
  else if (s == "reset")
    *mode = CorrectionMode::Reset;
  else
    return false;
  return true;
}

const char* toString(LocalizationState s)
{
  switch (s)
  {
    case LocalizationState::Ok:
      return "OK";
    case LocalizationState::Degraded:
      return "DEGRADED";
    case LocalizationState::Lost:
      return "LOST";
  }
  return "?";
}

const char* toString(LabelOutcome o)
{
  switch (o)
  {
    case LabelOutcome::Matched:
      return "matched";
    case LabelOutcome::LabelOnly:
      return "label_only";
    case LabelOutcome::TrackKept:
      return "track_kept";
    case LabelOutcome::Ambiguous:
      return "ambiguous";
    case LabelOutcome::GateFailed:
      return "gate_failed";
    case LabelOutcome::NoCandidate:
      return "no_candidate";
    case LabelOutcome::ShapeMismatch:
      return "shape_mismatch";
    case LabelOutcome::Conflict:
      return "conflict";
    case LabelOutcome::Invalid:
      return "invalid";
  }
  return "?";
}

namespace
{
//! Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
double normalQuantile(double p)
{
  static const double a[] = { -3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                              1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00 };
  static const double b[] = { -5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                              6.680131188771972e+01,  -1.328068155288572e+01 };
  static const double c[] = { -7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                              -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00 };
  static const double d[] = { 7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                              3.754408661907416e+00 };
  const double plow = 0.02425;
  if (p < plow)
  {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - plow)
  {
    const double q = std::sqrt(-2 * std::log(1 - p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

double maxPositionSigma(const Eigen::Matrix3d& P)
{
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(P.topLeftCorner<2, 2>());
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

std::string fmt(double v, int prec = 2)
{
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(prec);
  s << v;
  return s.str();
}
}  // namespace

double chiSquareQuantile(double p, int dof)
{
  const double k = dof;
  const double z = normalQuantile(p);
  const double h = 2.0 / (9.0 * k);
  const double t = 1.0 - h + z * std::sqrt(h);
  return k * t * t * t;
}

LampLocalizer::LampLocalizer(const MapQueries& queries, const LocalizerParams& params)
  : queries_(queries), map_(queries.map())
{
  setParams(params);
}

void LampLocalizer::setParams(const LocalizerParams& p)
{
  params_ = p;
  gate_chi2_3_ = chiSquareQuantile(p.gate_probability, 3);
  gate_chi2_2_ = chiSquareQuantile(p.gate_probability, 2);
  reacq_chi2_3_ = chiSquareQuantile(p.reacquire_gate_probability, 3);
  reacq_chi2_2_ = chiSquareQuantile(p.reacquire_gate_probability, 2);
  odom_.setHistory(p.history);
}

std::vector<std::string> LampLocalizer::validate(const LocalizerParams& p)
{
  std::vector<std::string> e;
  auto nonneg = [&e](const char* n, double v) {
    if (!(std::isfinite(v) && v >= 0.0))
      e.push_back(std::string(n) + ": must be a finite number >= 0, got " + fmt(v, 6));
  };
  auto pos = [&e](const char* n, double v) {
    if (!(std::isfinite(v) && v > 0.0))
      e.push_back(std::string(n) + ": must be a finite number > 0, got " + fmt(v, 6));
  };
  auto prob = [&e](const char* n, double v) {
    if (!(v > 0.5 && v < 1.0))
      e.push_back(std::string(n) + ": must be a probability in (0.5, 1), got " + fmt(v, 6));
  };
  nonneg("odom_sigma_along_per_sqrt_m", p.odom_sigma_along_per_sqrt_m);
  nonneg("odom_sigma_cross_per_sqrt_m", p.odom_sigma_cross_per_sqrt_m);
  nonneg("odom_sigma_yaw_per_sqrt_m", p.odom_sigma_yaw_per_sqrt_m);
  nonneg("odom_sigma_yaw_per_sqrt_rad", p.odom_sigma_yaw_per_sqrt_rad);
  nonneg("odom_sigma_xy_per_sqrt_s", p.odom_sigma_xy_per_sqrt_s);
  nonneg("odom_max_extrapolation", p.odom_max_extrapolation);
  nonneg("bias_yaw_per_m_sigma", p.bias_yaw_per_m_sigma);
  nonneg("bias_scale_sigma", p.bias_scale_sigma);
  nonneg("bias_rot_scale_sigma", p.bias_rot_scale_sigma);
  nonneg("bias_yaw_per_m_walk", p.bias_yaw_per_m_walk);
  nonneg("bias_scale_walk", p.bias_scale_walk);
  nonneg("bias_rot_scale_walk", p.bias_rot_scale_walk);
  prob("gate_probability", p.gate_probability);
  prob("reacquire_gate_probability", p.reacquire_gate_probability);
  if (p.reacquire_gate_probability < p.gate_probability)
    e.push_back("reacquire_gate_probability: must not be below gate_probability");
  pos("candidate_radius", p.candidate_radius);
  nonneg("shape_tolerance", p.shape_tolerance);
  nonneg("shape_tolerance_px", p.shape_tolerance_px);
  nonneg("min_axis_ratio", p.min_axis_ratio);
  pos("track_timeout", p.track_timeout);
  nonneg("min_reliability", p.min_reliability);
  nonneg("pose_floor_sigma_xy", p.pose_floor_sigma_xy);
  nonneg("pose_floor_sigma_yaw", p.pose_floor_sigma_yaw);
  if (p.iterations < 1 || p.iterations > 20)
    e.push_back("iterations: must be 1..20, got " + std::to_string(p.iterations));
  nonneg("reset_reliability", p.reset_reliability);
  if (!(p.image_margin >= 0.0 && p.image_margin < 0.5))
    e.push_back("image_margin: must be in [0, 0.5), got " + fmt(p.image_margin, 6));
  pos("degraded_distance", p.degraded_distance);
  pos("lost_distance", p.lost_distance);
  pos("degraded_time", p.degraded_time);
  if (p.degraded_gate_failures < 1)
    e.push_back("degraded_gate_failures: must be >= 1");
  if (p.lost_gate_failures < p.degraded_gate_failures)
    e.push_back("lost_gate_failures: must be >= degraded_gate_failures");
  pos("degraded_sigma", p.degraded_sigma);
  pos("lost_sigma", p.lost_sigma);
  nonneg("lost_inflate_sigma_xy", p.lost_inflate_sigma_xy);
  nonneg("lost_inflate_sigma_yaw", p.lost_inflate_sigma_yaw);
  pos("history", p.history);
  pos("noise.default_pixel_sigma", p.noise.default_pixel_sigma);
  pos("noise.default_theta_sigma", p.noise.default_theta_sigma);
  nonneg("noise.min_pixel_sigma", p.noise.min_pixel_sigma);
  nonneg("noise.min_theta_sigma", p.noise.min_theta_sigma);
  nonneg("noise.height_sigma", p.noise.height_sigma);
  nonneg("noise.tilt_sigma", p.noise.tilt_sigma);
  nonneg("noise.lamp_position_sigma", p.noise.lamp_position_sigma);
  nonneg("noise.lamp_yaw_sigma", p.noise.lamp_yaw_sigma);
  pos("noise.recovered_sigma_scale", p.noise.recovered_sigma_scale);
  pos("noise.partial_sigma_scale", p.noise.partial_sigma_scale);
  pos("noise.min_reliability", p.noise.min_reliability);
  return e;
}

void LampLocalizer::initialize(double t, const Pose2d& pose, const Eigen::Matrix3d& covariance)
{
  initialized_ = true;
  t_ = t;
  x_ = pose;
  x_.yaw = wrapAngle(x_.yaw);
  // The odometry errors belong to the robot, not to the pose: a re-initialisation keeps their
  // estimate (and its covariance) but forgets their correlation with the old pose.
  StateCov P = StateCov::Zero();
  P.topLeftCorner<3, 3>() = 0.5 * (covariance + covariance.transpose());
  if (!bias_initialized_)
  {
    bias_.setZero();
    P.bottomRightCorner<3, 3>() = biasPrior().bottomRightCorner<3, 3>();
    bias_initialized_ = true;
  }
  else
    P.bottomRightCorner<3, 3>() = P_.bottomRightCorner<3, 3>();
  P_ = P;
  tracks_.clear();
  state_ = LocalizationState::Ok;
  reason_.clear();
  last_match_t_ = t;
  dist_unmatched_expected_ = 0.0;
  time_unmatched_expected_ = 0.0;
  gate_failure_streak_ = 0;
  anchor_pending_ = true;
  ++stats_.resets;
  // Anchor now if the odometry covers t (or t is older than everything we keep).
  if (!odom_.empty())
  {
    if (auto o = odom_.at(t))
    {
      odom_at_t_ = *o;
      anchor_pending_ = false;
    }
    else if (t < odom_.oldest())
    {
      t_ = odom_.oldest();
      odom_at_t_ = odom_.at(t_).value();
      anchor_pending_ = false;
    }
  }
  if (!anchor_pending_)
    map_T_odom_ = composePose(x_, invertPose(odom_at_t_));
}

bool LampLocalizer::addOdometry(double t, const Pose2d& odom_pose)
{
  if (!odom_.add(t, odom_pose))
    return false;
  if (initialized_ && anchor_pending_)
  {
    // The first sample at or after the init stamp anchors it: the robot stood at `pose` then.
    if (auto o = odom_.at(t_))
      odom_at_t_ = *o;
    else
    {
      t_ = t;
      odom_at_t_ = odom_pose;
    }
    anchor_pending_ = false;
    map_T_odom_ = composePose(x_, invertPose(odom_at_t_));
  }
  return true;
}

bool LampLocalizer::canProcess(double stamp) const
{
  if (!initialized_ || anchor_pending_ || odom_.empty())
    return false;
  return stamp <= odom_.newest() + params_.odom_max_extrapolation;
}

LampLocalizer::StateCov LampLocalizer::biasPrior() const
{
  StateCov P = StateCov::Zero();
  if (params_.estimate_odometry_bias)
  {
    P(3, 3) = params_.bias_yaw_per_m_sigma * params_.bias_yaw_per_m_sigma;
    P(4, 4) = params_.bias_scale_sigma * params_.bias_scale_sigma;
    P(5, 5) = params_.bias_rot_scale_sigma * params_.bias_rot_scale_sigma;
  }
  return P;
}

bool LampLocalizer::propagate(double t0, const Pose2d& x0, const StateCov& P0, double t1, bool force, Pose2d* x1,
                              StateCov* P1, Pose2d* odom1, double* distance) const
{
  const auto steps = odom_.stepsBetween(t0, t1, params_.odom_max_extrapolation, force);
  if (steps.empty())
    return false;
  Pose2d x = x0;
  StateCov P = P0;
  Pose2d prev = odom_at_t_;
  double tprev = t0;
  double dist = 0.0;
  const double qalong_m = params_.odom_sigma_along_per_sqrt_m * params_.odom_sigma_along_per_sqrt_m;
  const double qcross_m = params_.odom_sigma_cross_per_sqrt_m * params_.odom_sigma_cross_per_sqrt_m;
  const double qxy_s = params_.odom_sigma_xy_per_sqrt_s * params_.odom_sigma_xy_per_sqrt_s;
  const double qyaw_m = params_.odom_sigma_yaw_per_sqrt_m * params_.odom_sigma_yaw_per_sqrt_m;
  const double qyaw_r = params_.odom_sigma_yaw_per_sqrt_rad * params_.odom_sigma_yaw_per_sqrt_rad;
  const bool bias = params_.estimate_odometry_bias;
  const double wb = params_.bias_yaw_per_m_walk * params_.bias_yaw_per_m_walk;
  const double ws = params_.bias_scale_walk * params_.bias_scale_walk;
  const double wr = params_.bias_rot_scale_walk * params_.bias_rot_scale_walk;
  for (const auto& s : steps)
  {
    const Pose2d d = relativePose(prev, s.pose);
    const double ds = std::hypot(d.x, d.y);
    // Odometry corrected by its estimated systematic errors: distance scale (1 + k_s), rotation
    // scale (1 + k_r), heading drift b per metre driven (signed: reversing reverses a wheel-radius drift).
    const double ds_signed = d.x >= 0.0 ? ds : -ds;
    // The rotation scale applies to turning only: driving straight, the odometry's heading change
    // is the wheel-radius drift (bias_(0)); scaling it too would make the rotation scale soak up
    // the lamps' yaw residuals there (unobservable, it wandered to -9 % on a straight corridor and
    // then twisted the next turn in place). Quantisation jitter (~1e-4 rad a step) is no turn.
    const bool turning = std::abs(d.yaw) > 0.1 * ds + 2e-3;
    const double ks = 1.0 + bias_(1), kr = turning ? 1.0 + bias_(2) : 1.0;
    const Pose2d dc{ ks * d.x, ks * d.y, kr * d.yaw + bias_(0) * ds_signed };
    const double c = std::cos(x.yaw), sn = std::sin(x.yaw);
    StateCov F = StateCov::Identity();
    F(0, 2) = -sn * dc.x - c * dc.y;
    F(1, 2) = c * dc.x - sn * dc.y;
    F(0, 4) = c * d.x - sn * d.y;
    F(1, 4) = sn * d.x + c * d.y;
    F(2, 3) = ds_signed;
    F(2, 5) = turning ? d.yaw : 0.0;
    const double dt = std::max(0.0, s.t - tprev);
    // Variance linear in distance and rotation: a random walk whose size does not depend on how
    // finely the odometry is sampled. Position noise along and across the step's mean heading.
    const double qa = qalong_m * ds + qxy_s * dt;
    const double qc = qcross_m * ds + qxy_s * dt;
    const double qyaw = qyaw_m * ds + qyaw_r * std::abs(d.yaw);
    const double hm = x.yaw + 0.5 * dc.yaw;
    const double ch = std::cos(hm), sh = std::sin(hm);
    P = F * P * F.transpose();
    P(0, 0) += ch * ch * qa + sh * sh * qc;
    P(1, 1) += sh * sh * qa + ch * ch * qc;
    P(0, 1) += ch * sh * (qa - qc);
    P(1, 0) += ch * sh * (qa - qc);
    P(2, 2) += qyaw;
    if (bias)
    {
      P(3, 3) += wb * ds;
      P(4, 4) += ws * ds;
      P(5, 5) += wr * std::abs(d.yaw);
    }
    x = composePose(x, dc);
    dist += ds;
    prev = s.pose;
    tprev = s.t;
  }
  *x1 = x;
  *P1 = 0.5 * (P + P.transpose());
  *odom1 = prev;
  *distance = dist;
  return true;
}

bool LampLocalizer::predict(double t, Pose2d* pose, Eigen::Matrix3d* cov) const
{
  if (!initialized_ || anchor_pending_ || t < t_)
    return false;
  Pose2d o;
  double d;
  StateCov P;
  if (!propagate(t_, x_, P_, t, false, pose, &P, &o, &d))
    return false;
  *cov = P.topLeftCorner<3, 3>();
  return true;
}

bool LampLocalizer::lampUsesAxis(int index) const
{
  const MapLamp& l = map_.lamps[index];
  return l.width > 0.0 && l.length / l.width >= params_.min_axis_ratio;
}

void LampLocalizer::innovation(const Observation& obs, int index, const Pose2d& x, bool use_axis, Eigen::Vector3d* nu,
                               Eigen::Matrix3d* H) const
{
  const MapLamp& l = map_.lamps[index];
  const double c = std::cos(x.yaw), s = std::sin(x.yaw);
  const double dx = l.x - x.x, dy = l.y - x.y;
  const double h1 = c * dx + s * dy;
  const double h2 = -s * dx + c * dy;
  (*nu)(0) = obs.z.position.x() - h1;
  (*nu)(1) = obs.z.position.y() - h2;
  (*nu)(2) = use_axis ? wrapAxisAngle(obs.z.axis - (l.yaw - x.yaw)) : 0.0;
  *H << -c, -s, h2, s, -c, -h1, 0.0, 0.0, use_axis ? -1.0 : 0.0;
}

bool LampLocalizer::shapeFits(const LampDetection& d, const CameraGeometry& cam, const LampInBase& z,
                              int index) const
{
  if (d.partial || d.length <= 0.0 || d.width <= 0.0)
    return true;  // nothing to compare (cut by the border, or the detector gives no size)
  const MapLamp& l = map_.lamps[index];
  const Eigen::Vector3d p(z.position.x(), z.position.y(), l.z);
  const double el = expectedSidePixels(cam, p, l.length);
  const double ew = expectedSidePixels(cam, p, l.width);
  auto fits = [&](double meas, double exp) {
    return std::abs(meas - exp) <= params_.shape_tolerance * exp + params_.shape_tolerance_px;
  };
  return fits(d.length, el) && fits(d.width, ew);
}

void LampLocalizer::associate(const LampImage& image, const std::vector<Observation>& obs, const Pose2d& x,
                              const Eigen::Matrix3d& P, std::vector<LampLabel>* labels,
                              std::vector<Candidate>* chosen)
{
  const bool lost = state_ == LocalizationState::Lost;
  const double g3 = lost ? reacq_chi2_3_ : gate_chi2_3_;
  const double g2 = lost ? reacq_chi2_2_ : gate_chi2_2_;
  const double radius = params_.candidate_radius + 3.0 * maxPositionSigma(P);
  const double c = std::cos(x.yaw), s = std::sin(x.yaw);
  labels->assign(obs.size(), LampLabel{});
  chosen->assign(obs.size(), Candidate{});

  auto evaluate = [&](const Observation& o, int index, Candidate* cand) {
    cand->index = index;
    cand->use_axis = lampUsesAxis(index);
    Eigen::Matrix3d H;
    innovation(o, index, x, cand->use_axis, &cand->innovation, &H);
    Eigen::Matrix3d S = H * P * H.transpose() + o.z.covariance;
    if (cand->use_axis)
      cand->d2 = cand->innovation.dot(S.ldlt().solve(cand->innovation));
    else
    {
      const Eigen::Vector2d n = cand->innovation.head<2>();
      cand->d2 = n.dot(S.topLeftCorner<2, 2>().ldlt().solve(n));
    }
    return cand->d2 <= (cand->use_axis ? g3 : g2);
  };

  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    LampLabel& lab = (*labels)[i];
    if (!obs[i].valid)
    {
      lab.outcome = LabelOutcome::Invalid;
      continue;
    }
    const LampDetection& det = image.lamps[i];
    const Observation& o = obs[i];
    // A track once labelled keeps its label while it stays consistent (inside the gate).
    if (!lost && det.track_id != 0)
    {
      auto it = tracks_.find(det.track_id);
      if (it != tracks_.end())
      {
        Candidate cand;
        if (evaluate(o, it->second.index, &cand) && shapeFits(det, image.camera, o.z, cand.index))
        {
          lab.outcome = o.usable ? LabelOutcome::TrackKept : LabelOutcome::LabelOnly;
          lab.map_index = cand.index;
          lab.mahalanobis2 = cand.d2;
          (*chosen)[i] = cand;
          continue;
        }
        tracks_.erase(it);  // inconsistent: associate afresh
      }
    }
    const double wx = x.x + c * o.z.position.x() - s * o.z.position.y();
    const double wy = x.y + s * o.z.position.x() + c * o.z.position.y();
    int near = 0, shape_ok = 0, passing = 0;
    Candidate best, nearest;
    best.d2 = nearest.d2 = std::numeric_limits<double>::infinity();
    for (int j : queries_.lampsNear(wx, wy, radius))
    {
      ++near;
      if (!shapeFits(det, image.camera, o.z, j))
        continue;
      ++shape_ok;
      Candidate cand;
      const bool pass = evaluate(o, j, &cand);
      if (cand.d2 < nearest.d2)
        nearest = cand;
      if (pass)
      {
        ++passing;
        if (cand.d2 < best.d2)
          best = cand;
      }
    }
    if (near == 0)
      lab.outcome = LabelOutcome::NoCandidate;
    else if (shape_ok == 0)
      lab.outcome = LabelOutcome::ShapeMismatch;
    else if (passing == 0)
    {
      lab.outcome = LabelOutcome::GateFailed;
      lab.mahalanobis2 = nearest.d2;
    }
    else if (passing > 1)
    {
      lab.outcome = LabelOutcome::Ambiguous;
      lab.mahalanobis2 = best.d2;
    }
    else
    {
      lab.outcome = o.usable ? LabelOutcome::Matched : LabelOutcome::LabelOnly;
      lab.map_index = best.index;
      lab.mahalanobis2 = best.d2;
      (*chosen)[i] = best;
    }
  }
  // Two lamps of one image cannot be the same map lamp: the closer one keeps it.
  for (std::size_t i = 0; i < obs.size(); ++i)
    for (std::size_t k = i + 1; k < obs.size(); ++k)
    {
      LampLabel& a = (*labels)[i];
      LampLabel& b = (*labels)[k];
      if (a.map_index < 0 || a.map_index != b.map_index)
        continue;
      LampLabel& loser = a.mahalanobis2 <= b.mahalanobis2 ? b : a;
      loser.outcome = LabelOutcome::Conflict;
      loser.map_index = -1;
    }
  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    LampLabel& lab = (*labels)[i];
    if (lab.map_index >= 0)
    {
      // An id says "this is lamp X's centre": a partial detection of a lamp whose centre lies
      // off the image (a big lamp leaving it) is used as measured but carries no id.
      if (!(image.lamps[i].partial && !centreInImage(image.camera, x, lab.map_index)))
        lab.id = map_.lamps[lab.map_index].id;
      if (image.lamps[i].track_id != 0)
        tracks_[image.lamps[i].track_id] = TrackLabel{ lab.map_index, image.stamp };
    }
    else
      (*chosen)[i].index = -1;
  }
}

bool LampLocalizer::filterUpdate(const std::vector<Observation>& obs, const std::vector<LampLabel>& labels,
                                 const std::vector<Candidate>& chosen, Pose2d* x, Eigen::Vector3d* bias, StateCov* P,
                                 double* nis, int* dof) const
{
  std::vector<std::size_t> used;
  int n = 0;
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (labels[i].outcome == LabelOutcome::Matched || labels[i].outcome == LabelOutcome::TrackKept)
    {
      used.push_back(i);
      n += chosen[i].use_axis ? 3 : 2;
    }
  if (used.empty())
    return false;
  const Pose2d xp = *x;
  const Eigen::Vector3d bp = *bias;
  const StateCov Pp = *P;
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd r(n);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, 6);
  Eigen::MatrixXd K;
  Pose2d xi = xp;
  Eigen::Vector3d bi = bp;
  for (int it = 0; it < params_.iterations; ++it)
  {
    int row = 0;
    for (std::size_t i : used)
    {
      Eigen::Vector3d nu;
      Eigen::Matrix3d Hi;
      innovation(obs[i], chosen[i].index, xi, chosen[i].use_axis, &nu, &Hi);
      const int m = chosen[i].use_axis ? 3 : 2;
      r.segment(row, m) = nu.head(m);
      H.block(row, 0, m, 3) = Hi.topRows(m);
      if (it == 0)
        R.block(row, row, m, m) = obs[i].z.covariance.topLeftCorner(m, m);
      row += m;
    }
    // Iterated EKF: linearise at the current iterate, keep the prior as the anchor.
    Eigen::Matrix<double, 6, 1> dxp;
    dxp << xp.x - xi.x, xp.y - xi.y, wrapAngle(xp.yaw - xi.yaw), bp - bi;
    const Eigen::VectorXd innov = r - H * dxp;
    const Eigen::MatrixXd S = H * Pp * H.transpose() + R;
    K = Pp * H.transpose() * S.inverse();
    if (it == 0)
    {
      *nis = r.dot(S.ldlt().solve(r));
      *dof = n;
    }
    const Eigen::Matrix<double, 6, 1> dx = K * innov;
    Pose2d next{ xp.x + dx(0), xp.y + dx(1), wrapAngle(xp.yaw + dx(2)) };
    const double change = std::hypot(next.x - xi.x, next.y - xi.y) + std::abs(wrapAngle(next.yaw - xi.yaw));
    xi = next;
    bi = bp + dx.tail<3>();
    if (change < 1e-9)
      break;
  }
  // Joseph form keeps P symmetric positive definite with any gain.
  const StateCov IKH = StateCov::Identity() - K * H;
  StateCov Pn = IKH * Pp * IKH.transpose() + K * R * K.transpose();
  *P = 0.5 * (Pn + Pn.transpose());
  *x = xi;
  *bias = bi;
  return true;
}

bool LampLocalizer::resetUpdate(const LampImage& image, const std::vector<Observation>& obs,
                                const std::vector<LampLabel>& labels, const std::vector<Candidate>& chosen, Pose2d* x,
                                StateCov* P) const
{
  int best = -1;
  double best_rel = -1.0, best_range = 0.0;
  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    if (labels[i].outcome != LabelOutcome::Matched && labels[i].outcome != LabelOutcome::TrackKept)
      continue;
    // reliability 0 means "not given by the detector": a full lamp then counts as reliable.
    const double rel = image.lamps[i].reliability > 0.0 ? image.lamps[i].reliability : 1.0;
    if (rel < params_.reset_reliability)
      continue;
    if (rel > best_rel || (rel == best_rel && obs[i].z.range < best_range))
    {
      best = static_cast<int>(i);
      best_rel = rel;
      best_range = obs[i].z.range;
    }
  }
  if (best < 0)
    return false;
  const Observation& o = obs[best];
  const MapLamp& l = map_.lamps[chosen[best].index];
  const bool use_axis = chosen[best].use_axis;
  double yaw = x->yaw;
  if (use_axis)
  {
    // The axis gives yaw up to pi; the branch nearest the prediction is the one.
    yaw = wrapAngle(l.yaw - o.z.axis);
    if (std::abs(wrapAngle(yaw - x->yaw)) > M_PI / 2.0)
      yaw = wrapAngle(yaw + M_PI);
  }
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2d zp = o.z.position;
  Pose2d r{ l.x - (c * zp.x() - s * zp.y()), l.y - (s * zp.x() + c * zp.y()), yaw };
  // Covariance of the lamp-derived pose: d(pose)/d(z).
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  J.topLeftCorner<2, 2>() << -c, s, -s, -c;
  if (use_axis)
  {
    J(0, 2) = -s * zp.x() - c * zp.y();  // dR/dyaw z, times dyaw/daxis = -1, times -1
    J(1, 2) = c * zp.x() - s * zp.y();
    J(2, 2) = -1.0;
  }
  Eigen::Matrix3d Pn = J * o.z.covariance * J.transpose();
  if (!use_axis)
  {
    // Position from the lamp given the predicted yaw: its uncertainty adds through the lever arm.
    Eigen::Vector2d lever(-s * zp.x() - c * zp.y(), c * zp.x() - s * zp.y());
    Pn.topLeftCorner<2, 2>() += (*P)(2, 2) * lever * lever.transpose();
    Pn(2, 2) = (*P)(2, 2);
  }
  *x = r;
  // The pose is replaced, so it no longer correlates with anything; the bias block stays.
  P->topRightCorner<3, 3>().setZero();
  P->bottomLeftCorner<3, 3>().setZero();
  P->topLeftCorner<3, 3>() = 0.5 * (Pn + Pn.transpose());
  return true;
}

bool LampLocalizer::centreInImage(const CameraGeometry& cam, const Pose2d& x, int index) const
{
  const MapLamp& l = map_.lamps[index];
  const double c = std::cos(x.yaw), s = std::sin(x.yaw);
  const double dx = l.x - x.x, dy = l.y - x.y;
  const auto px = projectToImage(cam, Eigen::Vector3d(c * dx + s * dy, -s * dx + c * dy, l.z));
  if (!px)
    return false;
  // Raw pixels: the image's own border (barrel distortion pulls rectified points inward).
  const Point2d raw = cam.intrinsics.rectifiedToRaw(*px);
  const double w = cam.intrinsics.width, h = cam.intrinsics.height;
  return raw.x >= -0.5 && raw.x < w - 0.5 && raw.y >= -0.5 && raw.y < h - 0.5;
}

int LampLocalizer::expectedInView(const CameraGeometry& cam, const Pose2d& x) const
{
  const double w = cam.intrinsics.width, h = cam.intrinsics.height;
  if (w <= 0 || h <= 0)
    return 0;
  const double mu = params_.image_margin * w, mv = params_.image_margin * h;
  const double c = std::cos(x.yaw), s = std::sin(x.yaw);
  int n = 0;
  // The footprint of any ceiling camera is far smaller than this radius (m).
  constexpr double kViewRadius = 10.0;
  for (int j : queries_.lampsNear(x.x, x.y, kViewRadius))
  {
    const MapLamp& l = map_.lamps[j];
    const double dx = l.x - x.x, dy = l.y - x.y;
    const Eigen::Vector3d pb(c * dx + s * dy, -s * dx + c * dy, l.z);
    const auto px = projectToImage(cam, pb);
    if (px && px->x >= mu && px->x <= w - 1 - mu && px->y >= mv && px->y <= h - 1 - mv)
      ++n;
  }
  return n;
}

void LampLocalizer::updateHealth(double t, double distance, int expected, int used_full, int used_partial,
                                 int gate_failures, int in_view_observations)
{
  (void)in_view_observations;
  const double dt = std::max(0.0, t - t_);
  const bool matched = used_full + used_partial > 0;
  if (matched)
  {
    last_match_t_ = t;
    dist_unmatched_expected_ = 0.0;
    time_unmatched_expected_ = 0.0;
    gate_failure_streak_ = 0;
  }
  else
  {
    if (expected > 0)
    {
      dist_unmatched_expected_ += distance;
      time_unmatched_expected_ += dt;
    }
    if (gate_failures > 0)
      ++gate_failure_streak_;
  }
  const double sigma = maxPositionSigma(P_.topLeftCorner<3, 3>());
  std::string lost_reason;
  if (gate_failure_streak_ >= params_.lost_gate_failures)
    lost_reason = "innovations too large: lamps in view failed the gate or were ambiguous in " +
                  std::to_string(gate_failure_streak_) + " consecutive images";
  else if (dist_unmatched_expected_ >= params_.lost_distance)
    lost_reason = "no lamp matched for " + fmt(dist_unmatched_expected_) + " m while lamps were expected in view";
  else if (sigma >= params_.lost_sigma)
    lost_reason = "position uncertainty " + fmt(sigma) + " m (1 sigma) exceeds lost_sigma";

  if (!lost_reason.empty() || (state_ == LocalizationState::Lost && !matched))
  {
    if (state_ != LocalizationState::Lost)
    {
      ++stats_.lost_events;
      // Never a confident wrong pose: the covariance says we do not know better than this.
      const double sxy = params_.lost_inflate_sigma_xy * params_.lost_inflate_sigma_xy;
      const double syaw = params_.lost_inflate_sigma_yaw * params_.lost_inflate_sigma_yaw;
      P_(0, 0) = std::max(P_(0, 0), sxy);
      P_(1, 1) = std::max(P_(1, 1), sxy);
      P_(2, 2) = std::max(P_(2, 2), syaw);
      tracks_.clear();
      reason_ = lost_reason;
    }
    else if (!lost_reason.empty())
      reason_ = lost_reason;
    state_ = LocalizationState::Lost;
    return;
  }
  std::string deg;
  if (gate_failure_streak_ >= params_.degraded_gate_failures)
    deg = "lamps in view failed the gate or were ambiguous in " + std::to_string(gate_failure_streak_) +
          " consecutive images";
  else if (dist_unmatched_expected_ >= params_.degraded_distance)
    deg = "no lamp matched for " + fmt(dist_unmatched_expected_) + " m while lamps were expected in view";
  else if (time_unmatched_expected_ >= params_.degraded_time)
    deg = "no lamp matched for " + fmt(time_unmatched_expected_, 1) + " s while lamps were expected in view";
  else if (sigma >= params_.degraded_sigma)
    deg = "position uncertainty " + fmt(sigma) + " m (1 sigma) exceeds degraded_sigma";
  else if (used_full == 0 && used_partial > 0)
    deg = "only partial lamps matched";
  state_ = deg.empty() ? LocalizationState::Ok : LocalizationState::Degraded;
  reason_ = deg;
}

bool LampLocalizer::processImage(const LampImage& image, LocalizationResult* out, bool force)
{
  if (!initialized_ || anchor_pending_ || odom_.empty() || !std::isfinite(image.stamp))
    return false;
  LocalizationResult res;
  res.stamp = image.stamp;
  const double plane_z_default = map_.ceiling_height > 0.0 ? map_.ceiling_height
                                                           : (map_.lamps.empty() ? 0.0 : map_.lamps.front().z);

  Pose2d xp;
  StateCov Pp;
  Pose2d odom1;
  double distance = 0.0;
  const bool old = image.stamp < t_;
  if (old)
  {
    // Older than the state: label from the pose odometry gives at that stamp, no correction.
    const auto o = odom_.at(image.stamp);
    if (!o)
      return false;
    odom1 = *o;
    xp = composePose(x_, relativePose(odom_at_t_, odom1));
    Pp = P_;
  }
  else if (!propagate(t_, x_, P_, image.stamp, force, &xp, &Pp, &odom1, &distance))
    return false;

  // Measurements in base_link; the plane is the ceiling, refined per candidate lamp below if the
  // map gives lamps their own z.
  std::vector<Observation> obs(image.lamps.size());
  for (std::size_t i = 0; i < image.lamps.size(); ++i)
  {
    const LampDetection& d = image.lamps[i];
    auto z = measureLamp(d, image.camera, plane_z_default, params_.noise);
    if (!z)
      continue;
    obs[i].valid = true;
    obs[i].z = *z;
    obs[i].full = !d.partial;
    obs[i].usable = !old && (!d.partial || d.recovered || params_.use_partial_unrecovered) &&
                    !(d.reliability > 0.0 && d.reliability < params_.min_reliability);
  }
  std::vector<LampLabel> labels;
  std::vector<Candidate> chosen;
  associate(image, obs, xp, Pp.topLeftCorner<3, 3>(), &labels, &chosen);
  // Lamps at their own height: re-measure against the chosen lamp's plane.
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (chosen[i].index >= 0 && std::abs(map_.lamps[chosen[i].index].z - plane_z_default) > 1e-4)
      if (auto z = measureLamp(image.lamps[i], image.camera, map_.lamps[chosen[i].index].z, params_.noise))
        obs[i].z = *z;

  int used_full = 0, used_partial = 0, gate_failures = 0;
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    switch (labels[i].outcome)
    {
      case LabelOutcome::Matched:
      case LabelOutcome::TrackKept:
        (obs[i].full ? used_full : used_partial)++;
        ++stats_.matched;
        break;
      // Only lamps that could correct the pose say anything about its health: a partial lamp too
      // small to use is often ambiguous (its sigma spans two lamps) however good the pose is.
      case LabelOutcome::Ambiguous:
        ++stats_.ambiguous;
        gate_failures += obs[i].usable ? 1 : 0;
        break;
      case LabelOutcome::GateFailed:
        ++stats_.gate_failed;
        gate_failures += obs[i].usable ? 1 : 0;
        break;
      case LabelOutcome::NoCandidate:
        ++stats_.no_candidate;
        break;
      case LabelOutcome::ShapeMismatch:
        ++stats_.shape_mismatch;
        break;
      case LabelOutcome::Conflict:
        ++stats_.conflicts;
        break;
      default:
        break;
    }
  }
  ++stats_.images;
  res.labels = labels;
  res.expected_in_view = expectedInView(image.camera, xp);

  // Forget tracks not seen for a while (the tracker reuses no ids, but keep the map small).
  for (auto it = tracks_.begin(); it != tracks_.end();)
    it = image.stamp - it->second.last_seen > params_.track_timeout ? tracks_.erase(it) : std::next(it);

  if (old)
  {
    ++stats_.out_of_order_images;
    res.out_of_order = true;
    finishResult(xp, Pp, odom1, &res);
    *out = std::move(res);
    return true;
  }

  bool corrected = false;
  if (params_.mode == CorrectionMode::Filter)
    corrected = filterUpdate(obs, labels, chosen, &xp, &bias_, &Pp, &res.nis, &res.nis_dof);
  else
    corrected = resetUpdate(image, obs, labels, chosen, &xp, &Pp);
  if (corrected)
  {
    ++stats_.corrections;
    applyPoseFloor(&Pp);
    for (std::size_t i = 0; i < labels.size(); ++i)
      if (labels[i].outcome == LabelOutcome::Matched || labels[i].outcome == LabelOutcome::TrackKept)
      {
        last_lamp_ = labels[i].id.empty() ? map_.lamps[labels[i].map_index].id : labels[i].id;
        ++res.used;
      }
  }
  else
    used_full = used_partial = 0;

  x_ = xp;
  P_ = Pp;
  updateHealth(image.stamp, distance, res.expected_in_view, used_full, used_partial, gate_failures,
               static_cast<int>(image.lamps.size()));
  t_ = image.stamp;
  odom_at_t_ = odom1;
  map_T_odom_ = composePose(x_, invertPose(odom_at_t_));

  res.corrected = corrected;
  finishResult(x_, P_, odom1, &res);
  *out = std::move(res);
  return true;
}

void LampLocalizer::applyPoseFloor(StateCov* P) const
{
  const double fxy = params_.pose_floor_sigma_xy * params_.pose_floor_sigma_xy;
  if (fxy > 0.0)
  {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(P->topLeftCorner<2, 2>());
    for (int k = 0; k < 2; ++k)
      if (es.eigenvalues()(k) < fxy)
      {
        const Eigen::Vector2d e = es.eigenvectors().col(k);
        P->topLeftCorner<2, 2>() += (fxy - es.eigenvalues()(k)) * e * e.transpose();
      }
  }
  const double fyaw = params_.pose_floor_sigma_yaw * params_.pose_floor_sigma_yaw;
  if ((*P)(2, 2) < fyaw)
    (*P)(2, 2) = fyaw;
}

void LampLocalizer::finishResult(const Pose2d& pose, const StateCov& P, const Pose2d& odom_pose,
                                 LocalizationResult* res) const
{
  res->pose = pose;
  res->covariance = P.topLeftCorner<3, 3>();
  res->odom_pose = odom_pose;
  res->map_T_odom = map_T_odom_;
  res->state = state_;
  res->reason = reason_;
  res->last_lamp = last_lamp_;
  res->since_last_lamp = std::max(0.0, t_ - last_match_t_);
}

}  // namespace ceiling_lamp_nav
