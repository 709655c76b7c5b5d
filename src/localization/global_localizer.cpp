#include "ceiling_lamp_nav/localization/global_localizer.h"

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/localization/chi_square.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace ceiling_lamp_nav
{

void poseFromLamp(const LampObservation& o, const MapLamp& lamp, double yaw, bool use_axis, double yaw_var,
                  Pose2d* pose, Eigen::Matrix3d* cov)
{
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Eigen::Vector2d zp = o.z.position;
  *pose = Pose2d{ lamp.x - (c * zp.x() - s * zp.y()), lamp.y - (s * zp.x() + c * zp.y()), wrapAngle(yaw) };
  // d(pose)/d(z): the position through the rotation, the heading through the axis.
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  J.topLeftCorner<2, 2>() << -c, s, -s, -c;
  const Eigen::Vector2d lever(-s * zp.x() - c * zp.y(), c * zp.x() - s * zp.y());
  Eigen::Matrix3d P;
  if (use_axis)
  {
    J(0, 2) = lever.x();
    J(1, 2) = lever.y();
    J(2, 2) = -1.0;
    P = J * o.z.covariance * J.transpose();
  }
  else
  {
    P = J * o.z.covariance * J.transpose();
    // Heading known only to yaw_var: its uncertainty reaches the position through the lever arm.
    P.topLeftCorner<2, 2>() += yaw_var * lever * lever.transpose();
    P.block<2, 1>(0, 2) = yaw_var * lever;
    P.block<1, 2>(2, 0) = yaw_var * lever.transpose();
    P(2, 2) = yaw_var;
  }
  *cov = 0.5 * (P + P.transpose());
}

GlobalLocalizer::GlobalLocalizer(const MapQueries& queries, const LampAssociator& associator)
  : queries_(queries), map_(queries.map()), associator_(associator)
{
  setParams(GlobalLocalizationParams{}, OdometryNoise{});
}

void GlobalLocalizer::setParams(const GlobalLocalizationParams& p, const OdometryNoise& noise)
{
  params_ = p;
  noise_ = noise;
  const double k = std::max(1.0, p.process_inflation);
  const double cross = std::max(noise.cross, 0.5 * noise.along);
  q_along_ = k * noise.along * noise.along;
  q_cross_ = k * cross * cross;
  q_yaw_m_ = k * noise.yaw_per_m * noise.yaw_per_m;
  q_yaw_rad_ = k * noise.yaw_per_rad * noise.yaw_per_rad;
  gate3_ = chiSquareQuantileWilsonHilferty(p.gate_probability, 3);
  gate2_ = chiSquareQuantileWilsonHilferty(p.gate_probability, 2);
}

void GlobalLocalizer::reset(bool prior_known)
{
  prior_known_ = prior_known;
  hyps_.clear();
  have_odom_ = false;
  unexplained_streak_ = 0;
}

namespace
{

//! Whether observation o may seed or test hypotheses: a lamp whose centre is known.
bool testable(const LampImage& image, const std::vector<LampObservation>& obs, std::size_t i)
{
  return obs[i].valid && obs[i].usable && (!image.lamps[i].partial || image.lamps[i].recovered);
}

//! The largest eigenvalue of a symmetric 2 x 2 matrix (closed form).
double largestEigenvalue(const Eigen::Matrix2d& A)
{
  const double mean = 0.5 * (A(0, 0) + A(1, 1)), half = 0.5 * (A(0, 0) - A(1, 1));
  return mean + std::sqrt(half * half + A(0, 1) * A(1, 0));
}

//! Squared Mahalanobis distance of the first M rows of nu under the top-left M x M block of S
//! (fixed size: this runs for every lamp pair of every hypothesis).
template <int M>
double mahalanobis(const Eigen::Vector3d& nu, const Eigen::Matrix3d& S)
{
  const Eigen::Matrix<double, M, M> Sm = S.topLeftCorner<M, M>();
  const Eigen::Matrix<double, M, 1> v = nu.head<M>();
  return v.dot(Sm.ldlt().solve(v));
}

//! EKF update of (x, P) with the first M rows of the innovation nu, Jacobian H and covariance R
//! (Joseph form).
template <int M>
void kalmanUpdate(const Eigen::Vector3d& nu, const Eigen::Matrix3d& H, const Eigen::Matrix3d& R3, Pose2d* x,
                  Eigen::Matrix3d* P)
{
  const Eigen::Matrix<double, M, 3> Hm = H.topRows<M>();
  const Eigen::Matrix<double, M, M> R = R3.topLeftCorner<M, M>();
  const Eigen::Matrix<double, M, M> S = Hm * *P * Hm.transpose() + R;
  const Eigen::Matrix<double, 3, M> K = *P * Hm.transpose() * S.inverse();
  const Eigen::Vector3d dx = K * nu.head<M>();
  *x = Pose2d{ x->x + dx(0), x->y + dx(1), wrapAngle(x->yaw + dx(2)) };
  const Eigen::Matrix3d IKH = Eigen::Matrix3d::Identity() - K * Hm;
  const Eigen::Matrix3d Pn = IKH * *P * IKH.transpose() + K * R * K.transpose();
  *P = 0.5 * (Pn + Pn.transpose());
}

}  // namespace

void GlobalLocalizer::seed(const LampImage& image, const std::vector<LampObservation>& obs)
{
  hyps_.clear();
  // The seed: the whole lamp nearest the image centre (the best measured), else a recovered one.
  int best = -1;
  double best_key = 0.0;
  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    if (!testable(image, obs, i))
      continue;
    const double key = (image.lamps[i].partial ? 1e6 : 0.0) + obs[i].z.range;
    if (best < 0 || key < best_key)
    {
      best = static_cast<int>(i);
      best_key = key;
    }
  }
  seed_obs_ = best;
  if (best < 0)
    return;
  const LampObservation& o = obs[best];
  const LampDetection& d = image.lamps[best];
  const int n_free = std::max(1, params_.free_yaw_samples);
  for (std::size_t j = 0; j < map_.lamps.size(); ++j)
  {
    const int idx = static_cast<int>(j);
    if (dark(idx) || !associator_.shapeFits(d, image.camera, o.z, idx))
      continue;
    const MapLamp& lamp = map_.lamps[j];
    const bool axis = associator_.lampUsesAxis(idx);
    const int branches = axis ? 2 : n_free;
    for (int b = 0; b < branches; ++b)
    {
      const double yaw = axis ? lamp.yaw - o.z.axis + b * M_PI : 2.0 * M_PI * b / n_free;
      const double yaw_var = axis ? 0.0 : std::pow(M_PI / n_free, 2);
      PoseHypothesis h;
      poseFromLamp(o, lamp, yaw, axis, yaw_var, &h.x, &h.P);
      h.lamps.push_back(idx);
      h.matched_now = true;
      hyps_.push_back(std::move(h));
    }
  }
}

void GlobalLocalizer::propagate(const Pose2d& odom)
{
  if (!have_odom_)
  {
    last_odom_ = odom;
    have_odom_ = true;
    return;
  }
  const Pose2d d = relativePose(last_odom_, odom);
  last_odom_ = odom;
  const double ds = std::hypot(d.x, d.y);
  for (PoseHypothesis& h : hyps_)
  {
    const double c = std::cos(h.x.yaw), s = std::sin(h.x.yaw);
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    F(0, 2) = -s * d.x - c * d.y;
    F(1, 2) = c * d.x - s * d.y;
    const double hm = h.x.yaw + 0.5 * d.yaw;
    const double ch = std::cos(hm), sh = std::sin(hm);
    // A systematic error e = k * s (k unknown, 1-sigma sigma_k) has variance sigma_k^2 s^2 after s
    // since the last match: this step adds sigma_k^2 ((s + ds)^2 - s^2).
    const double dt = std::abs(d.yaw);
    const double sys_along = noise_.scale * noise_.scale * (2.0 * h.driven * ds + ds * ds);
    const double sys_yaw = noise_.drift_per_m * noise_.drift_per_m * (2.0 * h.driven * ds + ds * ds) +
                           noise_.rot_scale * noise_.rot_scale * (2.0 * h.turned * dt + dt * dt);
    h.driven += ds;
    h.turned += dt;
    const double qa = q_along_ * ds + sys_along, qc = q_cross_ * ds;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
    Q(0, 0) = ch * ch * qa + sh * sh * qc;
    Q(1, 1) = sh * sh * qa + ch * ch * qc;
    Q(0, 1) = Q(1, 0) = ch * sh * (qa - qc);
    Q(2, 2) = q_yaw_m_ * ds + q_yaw_rad_ * dt + sys_yaw;
    h.P = F * h.P * F.transpose() + Q;
    h.x = composePose(h.x, d);
  }
}

GlobalLocalizer::Match GlobalLocalizer::bestMatch(const LampImage& image, const LampObservation& o, std::size_t i,
                                                  const PoseHypothesis& h, const std::vector<int>& taken) const
{
  Match best;
  const double c = std::cos(h.x.yaw), s = std::sin(h.x.yaw);
  const Eigen::Vector2d zp = o.z.position;
  const double wx = h.x.x + c * zp.x() - s * zp.y(), wy = h.x.y + s * zp.x() + c * zp.y();
  const double radius = 1.0 + 3.0 * std::sqrt(std::max(0.0, largestEigenvalue(h.P.topLeftCorner<2, 2>())));
  for (int j : queries_.lampsNear(wx, wy, radius))
  {
    if (dark(j) || std::find(taken.begin(), taken.end(), j) != taken.end() ||
        !associator_.shapeFits(image.lamps[i], image.camera, o.z, j))
      continue;
    const bool axis = associator_.lampUsesAxis(j);
    Eigen::Vector3d nu;
    Eigen::Matrix3d H;
    lampInnovation(o, map_.lamps[j], h.x, axis, &nu, &H);
    const Eigen::Matrix3d S = H * h.P * H.transpose() + o.z.covariance;
    const double d2 = axis ? mahalanobis<3>(nu, S) : mahalanobis<2>(nu, S);
    if (d2 > (axis ? gate3_ : gate2_) || (best.lamp >= 0 && d2 >= best.d2))
      continue;
    best.lamp = j;
    best.d2 = d2;
    best.logdet = axis ? std::log(S.determinant()) + 3.0 * std::log(2.0 * M_PI)
                       : std::log(S.topLeftCorner<2, 2>().determinant()) + 2.0 * std::log(2.0 * M_PI);
    best.nu = nu;
    best.H = H;
    best.axis = axis;
  }
  return best;
}

void GlobalLocalizer::applyMatch(const LampObservation& o, const Match& mt, PoseHypothesis* h) const
{
  if (mt.axis)
    kalmanUpdate<3>(mt.nu, mt.H, o.z.covariance, &h->x, &h->P);
  else
    kalmanUpdate<2>(mt.nu, mt.H, o.z.covariance, &h->x, &h->P);
  h->score -= 0.5 * (mt.d2 + mt.logdet);
  h->matched_now = true;
  h->driven = h->turned = 0.0;
  if (std::find(h->lamps.begin(), h->lamps.end(), mt.lamp) == h->lamps.end())
    h->lamps.push_back(mt.lamp);
}

void GlobalLocalizer::penalizeMisses(const LampImage& image, const std::vector<LampObservation>& obs,
                                     const std::vector<int>& taken, PoseHypothesis* h) const
{
  // Map lamps this hypothesis puts well inside the image that nothing was seen of.
  const double w = image.camera.intrinsics.width, ht = image.camera.intrinsics.height;
  const double mu = params_.miss_margin * w, mv = params_.miss_margin * ht;
  const double c = std::cos(h->x.yaw), s = std::sin(h->x.yaw);
  for (int j : queries_.lampsNear(h->x.x, h->x.y, 10.0))
  {
    if (dark(j) || std::find(taken.begin(), taken.end(), j) != taken.end())
      continue;
    const MapLamp& l = map_.lamps[j];
    const double dx = l.x - h->x.x, dy = l.y - h->x.y;
    const Eigen::Vector2d in_base(c * dx + s * dy, -s * dx + c * dy);
    const auto px = projectToImage(image.camera, Eigen::Vector3d(in_base.x(), in_base.y(), l.z));
    if (!px || px->x < mu || px->x > w - 1 - mu || px->y < mv || px->y > ht - 1 - mv)
      continue;
    // Seen, even if too cut or too unreliable to test: not a miss.
    bool seen = false;
    for (std::size_t i = 0; i < obs.size() && !seen; ++i)
      seen = obs[i].valid && (obs[i].z.position - in_base).norm() < 0.5 * l.length + 0.3;
    if (!seen)
      h->score -= params_.miss_penalty;
  }
}

void GlobalLocalizer::score(const LampImage& image, const std::vector<LampObservation>& obs,
                            const std::vector<char>& lamp_shaped, int skip, PoseHypothesis* h) const
{
  h->matched_now = false;
  std::vector<int> taken;
  if (skip >= 0)
    taken.push_back(h->lamps.front());
  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    if (!testable(image, obs, i) || static_cast<int>(i) == skip)
      continue;
    const Match mt = bestMatch(image, obs[i], i, *h, taken);
    if (mt.lamp < 0)
    {
      // A whole lamp of a map lamp's shape where this hypothesis has none: it says no. (One of
      // no lamp's shape is something else: a skylight, a sign; every hypothesis sees it alike.)
      if (!image.lamps[i].partial && lamp_shaped[i])
        h->score -= params_.clutter_penalty;
      continue;
    }
    applyMatch(obs[i], mt, h);
    taken.push_back(mt.lamp);
  }
  penalizeMisses(image, obs, taken, h);
}

void GlobalLocalizer::pruneAndMerge()
{
  std::sort(hyps_.begin(), hyps_.end(),
            [](const PoseHypothesis& a, const PoseHypothesis& b) { return a.score > b.score; });
  if (hyps_.empty())
    return;
  const double floor = hyps_.front().score - params_.prune_margin;
  std::vector<PoseHypothesis> kept;
  for (PoseHypothesis& h : hyps_)
  {
    if (h.score < floor || static_cast<int>(kept.size()) >= params_.max_hypotheses)
      break;
    bool duplicate = false;
    for (const PoseHypothesis& k : kept)
      if (std::hypot(h.x.x - k.x.x, h.x.y - k.x.y) < params_.merge_distance &&
          std::abs(wrapAngle(h.x.yaw - k.x.yaw)) < params_.merge_yaw)
      {
        duplicate = true;
        break;
      }
    if (!duplicate)
      kept.push_back(std::move(h));
  }
  hyps_ = std::move(kept);
}

GlobalStep GlobalLocalizer::answer(const Pose2d& fallback, const Eigen::Matrix3d& fallback_cov, bool any_usable)
{
  GlobalStep step;
  step.hypotheses = hyps_.size();
  if (hyps_.empty())
  {
    step.pose = fallback;
    step.covariance = fallback_cov;
    step.reason = any_usable ? "global localization: no map lamp fits the lamps seen"
                             : "global localization: waiting for a whole lamp to seed hypotheses";
    return step;
  }
  const PoseHypothesis& best = hyps_.front();
  const double lead = hyps_.size() > 1 ? best.score - hyps_[1].score : params_.commit_margin;
  std::ostringstream why;
  why.precision(3);
  if (static_cast<int>(best.lamps.size()) >= params_.commit_min_lamps && best.matched_now &&
      lead >= params_.commit_margin)
  {
    step.committed = true;
    step.pose = best.x;
    step.covariance = best.P;
    why << "re-localized globally: 1 of " << hyps_.size() << " hypotheses, " << best.lamps.size()
        << " lamps matched, lead " << lead;
    step.reason = why.str();
    return step;
  }
  // The pose published: the dead-reckoned one when there was a pose before (a kidnap or a long
  // dark stretch: the hypotheses say where else the robot may be), else the best hypothesis. Its
  // covariance covers every hypothesis still in the running (within commit_margin of the best:
  // not yet told apart, so weighed alike) around it: mean of (P_i + d_i d_i^T).
  step.pose = prior_known_ ? fallback : best.x;
  int n = 0;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const PoseHypothesis& h : hyps_)
  {
    if (h.score < best.score - params_.commit_margin)
      break;  // sorted by score
    const Eigen::Vector3d d(h.x.x - step.pose.x, h.x.y - step.pose.y, wrapAngle(h.x.yaw - step.pose.yaw));
    C += h.P + d * d.transpose();
    ++n;
  }
  C /= n;
  step.covariance = 0.5 * (C + C.transpose());
  why << "global localization: " << hyps_.size() << " hypotheses, best matched " << best.lamps.size()
      << " lamps, lead " << lead << " (needs " << params_.commit_margin << ")";
  step.reason = why.str();
  return step;
}

GlobalStep GlobalLocalizer::update(const LampImage& image, const std::vector<LampObservation>& obs,
                                   const Pose2d& odom, const Pose2d& fallback, const Eigen::Matrix3d& fallback_cov)
{
  bool any_usable = false;
  // Which observations have the shape of some map lamp (the others are no lamps of this map).
  std::vector<char> lamp_shaped(obs.size(), 0);
  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    if (!testable(image, obs, i))
      continue;
    any_usable = true;
    for (std::size_t j = 0; j < map_.lamps.size() && !lamp_shaped[i]; ++j)
      lamp_shaped[i] = associator_.shapeFits(image.lamps[i], image.camera, obs[i].z, static_cast<int>(j));
  }
  propagate(odom);
  if (hyps_.empty())
  {
    seed(image, obs);
    unexplained_streak_ = 0;
    // The seed lamp is every hypothesis's by construction; the other lamps of the image test them.
    for (PoseHypothesis& h : hyps_)
    {
      const std::vector<int> seed_lamps = h.lamps;
      score(image, obs, lamp_shaped, seed_obs_, &h);
      h.matched_now = true;
      for (int j : seed_lamps)
        if (std::find(h.lamps.begin(), h.lamps.end(), j) == h.lamps.end())
          h.lamps.push_back(j);
    }
  }
  else
  {
    for (PoseHypothesis& h : hyps_)
      score(image, obs, lamp_shaped, -1, &h);
    bool explained = false;
    for (const PoseHypothesis& h : hyps_)
      explained |= h.matched_now;
    unexplained_streak_ = any_usable && !explained ? unexplained_streak_ + 1 : 0;
    if (unexplained_streak_ >= params_.reseed_images)
    {
      // Carried again, or seeded from something that was no lamp: start over from this image.
      seed(image, obs);
      unexplained_streak_ = 0;
    }
  }
  pruneAndMerge();
  return answer(fallback, fallback_cov, any_usable);
}

}  // namespace ceiling_lamp_nav
