#include "ceiling_lamp_nav/localization/lamp_localizer.h"

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/localization/chi_square.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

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

const char* toString(CorrectionMode m)
{
  return m == CorrectionMode::Filter ? "filter" : "reset";
}

LampLocalizer::LampLocalizer(const MapQueries& queries, const LocalizerParams& params)
  : queries_(queries), map_(queries.map()), associator_(queries, params.association), health_(params.health),
    global_(queries, associator_)
{
  setParams(params);
}

void LampLocalizer::setParams(const LocalizerParams& p)
{
  params_ = p;
  budget_.setParams(p.budget);
  if (!p.error_budget)
    budget_.clear();
  associator_.setParams(p.association);
  health_.setParams(p.health);
  GlobalLocalizer::OdometryNoise n;
  n.along = p.odom_sigma_along_per_sqrt_m;
  n.cross = p.odom_sigma_cross_per_sqrt_m;
  n.yaw_per_m = p.odom_sigma_yaw_per_sqrt_m;
  n.yaw_per_rad = p.odom_sigma_yaw_per_sqrt_rad;
  n.drift_per_m = p.bias_yaw_per_m_sigma;
  n.scale = p.bias_scale_sigma;
  n.rot_scale = p.bias_rot_scale_sigma;
  global_.setParams(p.global, n);
  odom_.setHistory(p.history);
}

Eigen::Matrix3d LampLocalizer::mapWideCovariance() const
{
  // Uniform over the lamps' bounding box (variance w^2 / 12 per axis) and over the heading.
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;
  for (std::size_t i = 0; i < map_.lamps.size(); ++i)
  {
    const MapLamp& l = map_.lamps[i];
    x0 = i ? std::min(x0, l.x) : l.x;
    x1 = i ? std::max(x1, l.x) : l.x;
    y0 = i ? std::min(y0, l.y) : l.y;
    y1 = i ? std::max(y1, l.y) : l.y;
  }
  const double wx = std::max(1.0, x1 - x0), wy = std::max(1.0, y1 - y0);
  return Eigen::Vector3d(wx * wx / 12.0, wy * wy / 12.0, M_PI * M_PI / 3.0).asDiagonal();
}

void LampLocalizer::learnDarkLamps(const CameraGeometry& cam, const std::vector<LampLabel>& labels)
{
  const std::size_t n = map_.lamps.size();
  if (lamp_seen_.size() != n)
  {
    lamp_seen_.assign(n, 0);
    lamp_missed_.assign(n, 0);
    dark_.assign(n, 0);
  }
  const double w = cam.intrinsics.width, h = cam.intrinsics.height;
  const double mu = params_.global.miss_margin * w, mv = params_.global.miss_margin * h;
  const double c = std::cos(x_.yaw), s = std::sin(x_.yaw);
  constexpr int kDarkAfter = 8;  // images expecting a lamp, none seeing it
  for (int j : queries_.lampsNear(x_.x, x_.y, 10.0))
  {
    const MapLamp& l = map_.lamps[j];
    const double dx = l.x - x_.x, dy = l.y - x_.y;
    const auto px = projectToImage(cam, Eigen::Vector3d(c * dx + s * dy, -s * dx + c * dy, l.z));
    if (!px || px->x < mu || px->x > w - 1 - mu || px->y < mv || px->y > h - 1 - mv)
      continue;
    bool seen = false;
    for (const LampLabel& lab : labels)
      seen |= lab.map_index == j;
    uint16_t& k = seen ? lamp_seen_[j] : lamp_missed_[j];
    k = static_cast<uint16_t>(std::min<int>(k + 1, 60000));
    dark_[j] = lamp_seen_[j] == 0 && lamp_missed_[j] >= kDarkAfter;
  }
  global_.setDarkLamps(dark_);
}

void LampLocalizer::startGlobalLocalization(double t)
{
  if (!initialized_)
  {
    // No pose at all: the centre of the lamps, anywhere on the map. The odometry anchors it.
    Pose2d centre;
    for (const MapLamp& l : map_.lamps)
    {
      centre.x += l.x / map_.lamps.size();
      centre.y += l.y / map_.lamps.size();
    }
    initialize(t, centre, mapWideCovariance());
  }
  P_.topLeftCorner<3, 3>() = mapWideCovariance();
  P_.topRightCorner<3, 3>().setZero();
  P_.bottomLeftCorner<3, 3>().setZero();
  bias_states_.clear();
  resetBudget();
  global_active_ = true;
  global_.reset();
  associator_.clearTracks();
  last_used_.clear();
  global_cause_.clear();
  health_.forceLost(t, "global localization: waiting for a whole lamp to seed hypotheses");
  ++stats_.global_starts;
}

void LampLocalizer::processGlobal(const LampImage& image, const std::vector<LampObservation>& obs,
                                  const Prediction& pred, LocalizationResult* res)
{
  LampLabel withheld;
  withheld.outcome = LabelOutcome::Withheld;
  res->labels.assign(image.lamps.size(), withheld);
  ++stats_.images;
  if (pred.old)
  {
    ++stats_.out_of_order_images;
    res->out_of_order = true;
    finishResult(pred.x, pred.P, pred.odom, res);
    return;
  }
  const GlobalStep g = global_.update(image, obs, pred.odom, pred.x, pred.P.topLeftCorner<3, 3>());
  x_ = g.pose;
  P_.topLeftCorner<3, 3>() = g.covariance;
  P_.topRightCorner<3, 3>().setZero();
  P_.bottomLeftCorner<3, 3>().setZero();
  bias_states_.clear();
  resetBudget();
  t_ = image.stamp;
  odom_at_t_ = pred.odom;
  map_T_odom_ = composePose(x_, invertPose(odom_at_t_));
  const LocalizationState before = health_.state();
  if (g.committed)
  {
    global_active_ = false;
    ++stats_.global_commits;
    associator_.clearTracks();
    health_.relocalized(image.stamp, g.reason);
  }
  else
    health_.forceLost(image.stamp, global_cause_.empty() ? g.reason : global_cause_ + "; " + g.reason);
  stats_.state_changes += health_.state() != before ? 1 : 0;
  finishResult(x_, P_, pred.odom, res);
}

void LampLocalizer::initialize(double t, const Pose2d& pose, const Eigen::Matrix3d& covariance)
{
  initialized_ = true;
  global_active_ = false;  // a pose given ends any global search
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
  bias_states_.clear();
  resetBudget();
  associator_.clearTracks();
  health_.reset(t);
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
                              StateCov* P1, Pose2d* odom1, double* distance, StateCov* Ftotal,
                              StateCov* Q_unit) const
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
  if (Ftotal)
    Ftotal->setIdentity();
  if (Q_unit)
    Q_unit->setZero();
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
    const double qa = q_scale_ * (qalong_m * ds + qxy_s * dt);
    const double qc = q_scale_ * (qcross_m * ds + qxy_s * dt);
    const double qyaw = q_scale_ * (qyaw_m * ds + qyaw_r * std::abs(d.yaw));
    const double hm = x.yaw + 0.5 * dc.yaw;
    const double ch = std::cos(hm), sh = std::sin(hm);
    P = F * P * F.transpose();
    if (Ftotal)
      *Ftotal = F * *Ftotal;
    StateCov Q = StateCov::Zero();
    Q(0, 0) = ch * ch * qa + sh * sh * qc;
    Q(1, 1) = sh * sh * qa + ch * ch * qc;
    Q(0, 1) = Q(1, 0) = ch * sh * (qa - qc);
    Q(2, 2) = qyaw;
    if (bias)
    {
      Q(3, 3) = wb * ds;
      Q(4, 4) = ws * ds;
      Q(5, 5) = wr * std::abs(d.yaw);
    }
    P += Q;
    if (Q_unit)
    {
      // At the configured size: the adapted factor taken out of the odometry noise (the bias
      // random walk is not scaled by it).
      Q.topLeftCorner<3, 3>() /= q_scale_;
      *Q_unit = F * *Q_unit * F.transpose() + Q;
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
  StateCov P, F, Q;
  const bool budget = budgetPublished();
  if (!propagate(t_, x_, P_, t, false, pose, &P, &o, &d, budget ? &F : nullptr, budget ? &Q : nullptr))
    return false;
  *cov = budget ? budget_.predictedPoseCovariance(F, Q) : Eigen::Matrix3d(P.topLeftCorner<3, 3>());
  return true;
}

namespace
{

//! R⁻¹ of a lamp's top-left m x m noise (m = 2: no axis measurement), zero-padded to 3 x 3.
Eigen::Matrix3d noiseInverse(const Eigen::Matrix3d& R, int m)
{
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
  Eigen::Matrix3d W = Eigen::Matrix3d::Zero();
  W.topLeftCorner(m, m) = Block(R.topLeftCorner(m, m)).ldlt().solve(Block::Identity(m, m));
  return W;
}

//! The covariance of the state with the lamp biases: [P C; Cᵀ Pb].
Eigen::MatrixXd augmentedCovariance(const Eigen::Matrix<double, 6, 6>& P, const Eigen::MatrixXd& C,
                                    const Eigen::MatrixXd& Pb)
{
  const int nb = static_cast<int>(Pb.rows());
  Eigen::MatrixXd A(6 + nb, 6 + nb);
  A.topLeftCorner<6, 6>() = P;
  if (nb > 0)
  {
    A.topRightCorner(6, nb) = C;
    A.bottomLeftCorner(nb, 6) = C.transpose();
    A.bottomRightCorner(nb, nb) = Pb;
  }
  return A;
}

//! Adds one lamp's rows to G = Hᵀ R⁻¹ H and (when given) g = Hᵀ R⁻¹ r: H is Hi over the pose and,
//! when the lamp has a bias state at columns c (c >= 0), the identity over it.
void addLampRows(const Eigen::Matrix3d& Hi, const Eigen::Matrix3d& W, const Eigen::Vector3d& r, int c,
                 Eigen::MatrixXd* G, Eigen::VectorXd* g)
{
  const Eigen::Matrix3d HtW = Hi.transpose() * W;
  G->topLeftCorner<3, 3>() += HtW * Hi;
  if (g)
    g->head<3>() += HtW * r;
  if (c < 0)
    return;
  G->block<3, 3>(0, c) += HtW;
  G->block<3, 3>(c, 0) += HtW.transpose();
  G->block<3, 3>(c, c) += W;
  if (g)
    g->segment<3>(c) += W * r;
}

//! Innovation `nu` of one lamp whitened by its S block (m x m): info->white[i] = L⁻¹ν (S = L Lᵀ).
template <typename Info>
void whitenInnovation(const Eigen::Vector3d& nu, const Eigen::Matrix3d& S, int m, std::size_t i, Info* info)
{
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
  const Eigen::LLT<Block> llt{ Block(S.topLeftCorner(m, m)) };
  if (llt.info() != Eigen::Success)
    return;
  const Rows w = llt.matrixL().solve(Rows(nu.head(m)));
  info->white[i].setZero();
  info->white[i].head(m) = w;
  info->rows[i] = m;
}

}  // namespace

bool LampLocalizer::filterUpdate(const std::vector<LampObservation>& obs, const std::vector<LampLabel>& labels,
                                 const std::vector<AssociationCandidate>& chosen, const std::vector<int>& slot_of,
                                 Pose2d* x, Eigen::Vector3d* bias, StateCov* P, LampBiasStates* states,
                                 Eigen::MatrixXd* cross, UpdateInfo* info, ErrorBudget* budget) const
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
  info->white.assign(obs.size(), Eigen::Vector3d::Zero());
  info->rows.assign(obs.size(), 0);
  // The state: pose, odometry bias (6) and the lamp biases (3 each, LampBiasStates). The stacked
  // S = H P Hᵀ + R (n x n) is never formed: all goes through the N x N G = Hᵀ R⁻¹ H and
  // X = (I + P G)⁻¹ P (see the header), O(n) in the lamps instead of O(n³).
  const int nb = static_cast<int>(states->b.size());
  const int N = 6 + nb;
  const Eigen::MatrixXd Pp = augmentedCovariance(*P, *cross, states->cov);
  const Pose2d xp = *x;
  const Eigen::Vector3d bp = *bias;
  const Eigen::VectorXd sbp = states->b;
  std::vector<Eigen::Matrix3d> W(used.size());  // R_i⁻¹
  for (std::size_t k = 0; k < used.size(); ++k)
    W[k] = noiseInverse(obs[used[k]].z.covariance, chosen[used[k]].use_axis ? 3 : 2);
  Eigen::MatrixXd G(N, N), X(N, N);
  Eigen::VectorXd di = Eigen::VectorXd::Zero(N);  // the iterate minus the prior
  Eigen::VectorXd g(N);                           // Hᵀ R⁻¹ (r + H di), r at the iterate
  // The error budget: H' W R W H of the white noise and of the bias counted as white, at their
  // configured sizes (the budget's pieces follow this update's gain).
  Eigen::MatrixXd Mw, Mb;
  if (budget && budget->dimension() != N)
    budget->reset(Pp);  // out of step with the state (cannot happen; restart rather than mislead)
  for (int it = 0; it < params_.iterations; ++it)
  {
    // Iterated EKF: linearise at the current iterate, keep the prior as the anchor.
    const Pose2d xi{ xp.x + di(0), xp.y + di(1), wrapAngle(xp.yaw + di(2)) };
    double rWr = 0.0;  // rᵀ R⁻¹ r
    G.setZero();
    g.setZero();
    if (budget)
    {
      Mw.setZero(N, N);
      Mb.setZero(N, N);
    }
    for (std::size_t k = 0; k < used.size(); ++k)
    {
      const std::size_t i = used[k];
      const int c = slot_of[i] >= 0 ? 6 + 3 * slot_of[i] : -1;  // the lamp's bias columns
      Eigen::Vector3d nu;
      Eigen::Matrix3d Hi;  // over (x, y, yaw); over the lamp's bias it is the identity
      lampInnovation(obs[i], map_.lamps[chosen[i].index], xi, chosen[i].use_axis, &nu, &Hi);
      Eigen::Vector3d lin = nu + Hi * di.head<3>();
      if (c >= 0)
      {
        nu -= sbp.segment<3>(c - 6) + di.segment<3>(c);
        lin -= sbp.segment<3>(c - 6);
      }
      addLampRows(Hi, W[k], lin, c, &G, &g);
      if (budget)
        budgetRows(obs[i], c, Hi, W[k], slot_of[i] == kBiasCountedWhite, &Mw, &Mb, it == 0 ? budget : nullptr, nu,
                   Pp, chosen[i].use_axis ? 3 : 2);
      if (it == 0)
      {
        rWr += nu.dot(W[k] * nu);
        const Eigen::Matrix3d HPH = lampCovarianceBlock(Hi, Pp, c);
        const int m = chosen[i].use_axis ? 3 : 2;
        whitenInnovation(nu, HPH + obs[i].z.covariance, m, i, info);
        if (i < info->fresh.size() && info->fresh[i])
          freshLampStatistics(nu, HPH, obs[i].z.covariance,
                              c >= 0 ? Eigen::Matrix3d(Pp.block<3, 3>(c, c)) : Eigen::Matrix3d::Zero(), m, info);
      }
    }
    X = (Eigen::MatrixXd::Identity(N, N) + Pp * G).partialPivLu().solve(Pp);
    const Eigen::VectorXd dx = X * g;
    if (it == 0)
    {
      info->nis = rWr - g.dot(dx);
      info->dof = n;
      info->predicted = (X * G).trace();
      info->measured = n - info->predicted;
    }
    const double change = std::hypot(dx(0) - di(0), dx(1) - di(1)) + std::abs(wrapAngle(dx(2) - di(2)));
    di = dx;
    if (change < 1e-9)
      break;
  }
  if (budget)
    budget->update(X, G, Mw, Mb);
  // Joseph form keeps P symmetric positive definite with any gain.
  const Eigen::MatrixXd KH = X * G;
  const Eigen::MatrixXd IKH = Eigen::MatrixXd::Identity(N, N) - KH;
  Eigen::MatrixXd Pn = IKH * Pp * IKH.transpose() + KH * X.transpose();
  Pn = 0.5 * (Pn + Pn.transpose()).eval();
  *P = Pn.topLeftCorner<6, 6>();
  *x = Pose2d{ xp.x + di(0), xp.y + di(1), wrapAngle(xp.yaw + di(2)) };
  *bias = bp + di.segment<3>(3);
  if (nb > 0)
  {
    *cross = Pn.topRightCorner(6, nb);
    states->cov = Pn.bottomRightCorner(nb, nb);
    states->b = sbp + di.tail(nb);
  }
  return true;
}

void LampLocalizer::budgetRows(const LampObservation& o, int c, const Eigen::Matrix3d& Hi, const Eigen::Matrix3d& W,
                               bool bias_added, Eigen::MatrixXd* Mw, Eigen::MatrixXd* Mb, ErrorBudget* sample,
                               const Eigen::Vector3d& nu, const Eigen::MatrixXd& Pp, int m) const
{
  // The filter's R of this lamp is r c R_white (+ b B when its bias has no state): the white part
  // and the bias part at their configured sizes.
  const Eigen::Matrix3d B_unit = bias_added ? o.z.bias_covariance : Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d R_unit = (o.z.covariance - b_scale_ * B_unit) / (r_scale_ * c_scale_);
  addLampRows(Hi, W * R_unit * W, Eigen::Vector3d::Zero(), c, Mw, nullptr);
  if (bias_added)
    addLampRows(Hi, W * B_unit * W, Eigen::Vector3d::Zero(), c, Mb, nullptr);
  if (sample)
    sample->addInnovation(nu, lampCovarianceBlock(Hi, Pp, c) + o.z.covariance, m, Hi, c, R_unit, B_unit);
}

const std::vector<LampObservation>& LampLocalizer::prepareBiasStates(const LampImage& image,
                                                                     const std::vector<LampObservation>& obs,
                                                                     const std::vector<LampLabel>& labels,
                                                                     const std::vector<AssociationCandidate>& chosen,
                                                                     Prediction* pred, std::vector<int>* slot_of)
{
  const std::vector<LampObservation>& scaled = withCorrelationScale(obs, labels);
  slot_of->assign(obs.size(), -1);
  if (params_.bias_states <= 0 && bias_states_.empty())
    return scaled;
  std::vector<LampBiasStates::Use> uses;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (labels[i].outcome == LabelOutcome::Matched || labels[i].outcome == LabelOutcome::TrackKept)
    {
      const LampDetection& d = image.lamps[i];
      uses.push_back({ chosen[i].index, d.u, d.v, d.theta, 0.5 * d.length,
                       b_scale_ * obs[i].z.bias_covariance, obs[i].z.bias_covariance });
      index.push_back(i);
    }
  const double length = params_.bias_length * std::max(1, image.camera.intrinsics.width);
  const std::vector<int> slots =
      bias_states_.prepare(image.stamp, uses, length, params_.bias_states, params_.bias_timeout, &pred->cross,
                           budget_.active() ? &budget_ : nullptr);
  for (std::size_t k = 0; k < uses.size(); ++k)
    (*slot_of)[index[k]] = slots[k];
  if (std::find(slots.begin(), slots.end(), -1) == slots.end())
    return scaled;
  fused_obs_ = scaled;  // keeps its capacity: no allocation per image once grown
  for (std::size_t k = 0; k < uses.size(); ++k)
    if (slots[k] < 0)
    {
      fused_obs_[index[k]].z.covariance += uses[k].B;
      (*slot_of)[index[k]] = kBiasCountedWhite;
    }
  return fused_obs_;
}

bool LampLocalizer::resetUpdate(const LampImage& image, const std::vector<LampObservation>& obs,
                                const std::vector<LampLabel>& labels, const std::vector<AssociationCandidate>& chosen, Pose2d* x,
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
  const LampObservation& o = obs[best];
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
  Pose2d r;
  Eigen::Matrix3d Pn;
  poseFromLamp(o, l, yaw, use_axis, (*P)(2, 2), &r, &Pn);
  *x = r;
  // The pose is replaced, so it no longer correlates with anything; the bias block stays.
  P->topRightCorner<3, 3>().setZero();
  P->bottomLeftCorner<3, 3>().setZero();
  P->topLeftCorner<3, 3>() = 0.5 * (Pn + Pn.transpose());
  return true;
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

bool LampLocalizer::predictAt(const LampImage& image, bool force, Prediction* pred) const
{
  pred->old = image.stamp < t_;
  if (!pred->old)
  {
    // The Jacobian of the propagation only carries the lamp biases' cross covariance along.
    // The error budget follows the same propagation.
    const bool biases = !bias_states_.empty();
    const bool budget = budget_.active();
    if (!propagate(t_, x_, P_, image.stamp, force, &pred->x, &pred->P, &pred->odom, &pred->distance,
                   biases || budget ? &pred->F : nullptr, budget ? &pred->Q_unit : nullptr))
      return false;
    pred->cross = biases ? Eigen::MatrixXd(pred->F * bias_states_.cross) : Eigen::MatrixXd(6, 0);
    return true;
  }
  // Older than the state: label from the pose odometry gives at that stamp, no correction.
  const auto o = odom_.at(image.stamp);
  if (!o)
    return false;
  pred->odom = *o;
  pred->x = composePose(x_, relativePose(odom_at_t_, pred->odom));
  pred->P = P_;
  return true;
}

std::vector<LampObservation> LampLocalizer::observe(const LampImage& image, bool old, double plane_z) const
{
  std::vector<LampObservation> obs(image.lamps.size());
  for (std::size_t i = 0; i < image.lamps.size(); ++i)
  {
    const LampDetection& d = image.lamps[i];
    auto z = measureLamp(d, image.camera, plane_z, params_.noise);
    if (!z)
      continue;
    obs[i].valid = true;
    obs[i].z = *z;
    obs[i].z.covariance *= r_scale_;
    obs[i].full = !d.partial;
    obs[i].reliable = !(d.reliability > 0.0 && d.reliability < params_.min_reliability);
    obs[i].usable = !old && (!d.partial || d.recovered || params_.use_partial_unrecovered) &&
                    obs[i].reliable;
  }
  return obs;
}

void LampLocalizer::remeasureAtLampHeight(const LampImage& image, const std::vector<AssociationCandidate>& chosen,
                                          double plane_z, std::vector<LampObservation>* obs) const
{
  for (std::size_t i = 0; i < obs->size(); ++i)
    if (chosen[i].index >= 0 && std::abs(map_.lamps[chosen[i].index].z - plane_z) > 1e-4)
      if (auto z = measureLamp(image.lamps[i], image.camera, map_.lamps[chosen[i].index].z, params_.noise))
      {
        (*obs)[i].z = *z;
        (*obs)[i].z.covariance *= r_scale_;
      }
}

LampLocalizer::LabelCounts LampLocalizer::countOutcomes(const std::vector<LampLabel>& labels,
                                                        const std::vector<LampObservation>& obs, const Pose2d& x)
{
  LabelCounts n;
  for (std::size_t i = 0; i < labels.size(); ++i)
  {
    switch (labels[i].outcome)
    {
      case LabelOutcome::Matched:
      case LabelOutcome::TrackKept:
        (obs[i].full ? n.used_full : n.used_partial)++;
        ++stats_.matched;
        break;
      // Only lamps that could correct the pose say anything about its health: a partial lamp too
      // small to use is often ambiguous (its sigma spans two lamps) however good the pose is.
      case LabelOutcome::Ambiguous:
        ++stats_.ambiguous;
        n.ambiguous += obs[i].usable ? 1 : 0;
        break;
      case LabelOutcome::GateFailed:
        ++stats_.gate_failed;
        if (obs[i].usable)
        {
          // How far the lamp is from the map where the pose puts it: the health tells a pose that
          // is wrong from a covariance that is too small by this (HealthParams::gate_min_offset).
          ++n.gate_failures;
          const Pose2d w = composePose(x, { obs[i].z.position.x(), obs[i].z.position.y(), 0.0 });
          const int j = queries_.nearestLamp(w.x, w.y);
          if (j >= 0)
            n.gate_offset = std::min(n.gate_offset, std::hypot(map_.lamps[j].x - w.x, map_.lamps[j].y - w.y));
        }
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
  return n;
}

bool LampLocalizer::correct(const LampImage& image, const std::vector<LampObservation>& obs,
                            const std::vector<LampLabel>& labels, const std::vector<AssociationCandidate>& chosen,
                            double inflation, Prediction* pred, LocalizationResult* res)
{
  bool corrected = false;
  if (params_.mode == CorrectionMode::Filter)
  {
    UpdateInfo info;
    info.inflation = inflation;
    // Afresh: a tracked lamp associated by search (not kept from its track); without tracks, a
    // map lamp the previous update did not use.
    info.fresh.assign(labels.size(), 0);
    for (std::size_t i = 0; i < labels.size(); ++i)
      info.fresh[i] = image.lamps[i].track_id != 0
                          ? labels[i].outcome == LabelOutcome::Matched
                          : std::find(last_used_.begin(), last_used_.end(), chosen[i].index) == last_used_.end();
    std::vector<int> slot_of;
    const std::vector<LampObservation>& fused = prepareBiasStates(image, obs, labels, chosen, pred, &slot_of);
    corrected = filterUpdate(fused, labels, chosen, slot_of, &pred->x, &bias_, &pred->P, &bias_states_, &pred->cross,
                             &info, budget_.active() ? &budget_ : nullptr);
    learnCorrelation(corrected, labels, chosen, info);
    res->nis = info.nis;
    res->nis_dof = info.dof;
    if (corrected)
      adaptNoise(info);
  }
  else
  {
    bias_states_.clear();
    pred->cross.resize(6, 0);
    corrected = resetUpdate(image, obs, labels, chosen, &pred->x, &pred->P);
    if (corrected && budget_.active())
      budget_.reset(Eigen::MatrixXd(pred->P));
  }
  if (!corrected)
    return false;
  ++stats_.corrections;
  applyPoseFloor(&pred->P);
  last_used_.clear();
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i].outcome == LabelOutcome::Matched || labels[i].outcome == LabelOutcome::TrackKept)
      last_used_.push_back(chosen[i].index);
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i].outcome == LabelOutcome::Matched || labels[i].outcome == LabelOutcome::TrackKept)
    {
      last_lamp_ = labels[i].id.empty() ? map_.lamps[labels[i].map_index].id : labels[i].id;
      ++res->used;
    }
  return true;
}

bool LampLocalizer::processImage(const LampImage& image, LocalizationResult* out, bool force)
{
  if (!initialized_ || anchor_pending_ || odom_.empty() || !std::isfinite(image.stamp))
    return false;
  LocalizationResult res;
  res.stamp = image.stamp;
  // The plane is the ceiling, refined per chosen lamp if the map gives lamps their own z.
  const double plane_z_default = map_.ceiling_height > 0.0 ? map_.ceiling_height
                                                           : (map_.lamps.empty() ? 0.0 : map_.lamps.front().z);
  Prediction pred;
  if (!predictAt(image, force, &pred))
    return false;
  if (params_.error_budget && !budget_.active())
    resetBudget();  // switched on while running (setParams)
  if (!pred.old && !global_active_)
    budget_.predict(pred.F, pred.Q_unit);

  std::vector<LampObservation> obs = observe(image, pred.old, plane_z_default);
  if (global_active_)
  {
    processGlobal(image, obs, pred, &res);
    *out = std::move(res);
    return true;
  }
  std::vector<LampLabel> labels;
  std::vector<AssociationCandidate> chosen;
  double inflation = 1.0;
  associateWithRetry(image, obs, &pred, &labels, &chosen, &inflation);
  remeasureAtLampHeight(image, chosen, plane_z_default, &obs);
  LabelCounts counts = countOutcomes(labels, obs, pred.x);
  ++stats_.images;
  res.labels = labels;
  res.expected_in_view = expectedInView(image.camera, pred.x);
  associator_.expireTracks(image.stamp);

  if (pred.old)
  {
    ++stats_.out_of_order_images;
    res.out_of_order = true;
    finishResult(pred.x, pred.P, pred.odom, &res);
    *out = std::move(res);
    return true;
  }

  const bool corrected = correct(image, obs, labels, chosen, inflation, &pred, &res);
  if (!corrected)
    counts.used_full = counts.used_partial = 0;
  x_ = pred.x;
  P_ = pred.P;
  bias_states_.cross = pred.cross;
  const LocalizationState state_before = health_.state();
  updateHealth(image.stamp, pred.distance, res.expected_in_view, counts);
  stats_.state_changes += health_.state() != state_before ? 1 : 0;
  t_ = image.stamp;
  odom_at_t_ = pred.odom;
  map_T_odom_ = composePose(x_, invertPose(odom_at_t_));

  if (health_.state() == LocalizationState::Ok && !global_active_)
    learnDarkLamps(image.camera, labels);
  res.corrected = corrected;
  finishResult(x_, P_, pred.odom, &res);
  *out = std::move(res);
  return true;
}

void LampLocalizer::associateWithRetry(const LampImage& image, const std::vector<LampObservation>& obs,
                                       Prediction* pred, std::vector<LampLabel>* labels,
                                       std::vector<AssociationCandidate>* chosen, double* inflation)
{
  const bool lost = health_.state() == LocalizationState::Lost;
  associator_.associate(image, obs, pred->x, pred->P.topLeftCorner<3, 3>(), lost, labels, chosen);
  const double k = params_.gate_retry_inflation;
  if (pred->old || lost || k <= 1.0)
    return;
  bool any_used = false, any_failed = false;
  for (std::size_t i = 0; i < labels->size(); ++i)
  {
    const LabelOutcome o = (*labels)[i].outcome;
    any_used |= o == LabelOutcome::Matched || o == LabelOutcome::TrackKept;
    any_failed |= o == LabelOutcome::GateFailed && obs[i].usable && !image.lamps[i].partial;
  }
  if (any_used || !any_failed)
    return;
  // Every usable lamp failed the gate, a whole one among them: the odometry may have been worse
  // than modelled (a slip, a bump). A partial lamp failing alone says nothing of the odometry (a
  // completion from a piece at the border can be 15 px off at sigma 0.3 px, random_world seed 21,
  // and the inflated gate let it in). Retry once with the pose covariance inflated (D P D,
  // D = diag(sqrt k, sqrt k, sqrt k, 1, 1, 1), so P stays positive definite); two candidates
  // passing stays ambiguous.
  StateCov P = pred->P;
  const double r = std::sqrt(k);
  P.topLeftCorner<3, 3>() *= k;
  P.topRightCorner<3, 3>() *= r;
  P.bottomLeftCorner<3, 3>() *= r;
  std::vector<LampLabel> l2;
  std::vector<AssociationCandidate> c2;
  associator_.associate(image, obs, pred->x, P.topLeftCorner<3, 3>(), false, &l2, &c2);
  for (const LampLabel& l : l2)
    if (l.outcome == LabelOutcome::Matched || l.outcome == LabelOutcome::TrackKept)
    {
      pred->P = P;
      pred->cross.topRows(3) *= r;  // the lamp biases' cross covariance too: the whole is D P D
      *labels = std::move(l2);
      *chosen = std::move(c2);
      *inflation = k;
      ++stats_.gate_retries;
      return;
    }
}

void LampLocalizer::freshLampStatistics(const Eigen::Vector3d& r, const Eigen::Matrix3d& HPH,
                                        const Eigen::Matrix3d& R, const Eigen::Matrix3d& B, int m,
                                        UpdateInfo* info) const
{
  // A lamp associated afresh (not used in the previous update) tests the state's covariance: its
  // innovation carries the error the state has accumulated, including what the lamps seen before
  // left behind (their errors persist over many frames and are not averaged out as the filter
  // assumes), so these innovations are the ones that tell whether the covariance is honest.
  // Its block of the stacked S is H_i P H_iᵀ + R_i (m rows, no heap: at most 3 x 3).
  using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
  const Block HPHi = HPH.topLeftCorner(m, m);
  const Block Si = HPHi + R.topLeftCorner(m, m);
  const auto Sd = Si.ldlt();
  const Rows ri = r.head(m);
  info->fresh_nis += ri.dot(Sd.solve(ri));
  info->fresh_predicted += Sd.solve(HPHi).trace();
  info->fresh_measured += Sd.solve(Si - HPHi).trace();
  info->fresh_bias += Sd.solve(Block(B.topLeftCorner(m, m))).trace();
}

const std::vector<LampObservation>& LampLocalizer::withCorrelationScale(const std::vector<LampObservation>& obs,
                                                                        const std::vector<LampLabel>& labels)
{
  if (c_scale_ <= 1.0)
    return obs;
  scaled_obs_ = obs;  // keeps its capacity: no allocation per image once grown
  for (std::size_t i = 0; i < scaled_obs_.size(); ++i)
    if (labels[i].outcome == LabelOutcome::Matched || labels[i].outcome == LabelOutcome::TrackKept)
      scaled_obs_[i].z.covariance *= c_scale_;
  return scaled_obs_;
}

void LampLocalizer::learnCorrelation(bool corrected, const std::vector<LampLabel>& labels,
                                     const std::vector<AssociationCandidate>& chosen, const UpdateInfo& info)
{
  // With lamp bias states the persisting error is modelled (its scale learnt from the lamps
  // associated afresh, adaptNoise): the variance is not scaled.
  if (params_.correlation_window <= 0.0 || params_.bias_states > 0)
  {
    c_scale_ = 1.0;
    return;
  }
  constexpr int kMinTrackImages = 5;  // a shorter track says little about its correlation
  const std::size_t n = map_.lamps.size();
  track_run_.resize(n, 0);
  track_white_.resize(n, Eigen::Vector3d::Zero());
  track_rows_.resize(n, 0);
  tracks_now_.clear();
  for (std::size_t i = 0; corrected && i < labels.size() && i < info.rows.size(); ++i)
    if (info.rows[i] > 0)
    {
      const int j = chosen[i].index;
      tracks_now_.push_back(j);
      if (track_run_[j] > 0)
      {
        track_white_[j] += info.white[i];
        track_rows_[j] += info.rows[i];
      }
      track_run_[j] = static_cast<uint16_t>(std::min<int>(track_run_[j] + 1, 60000));
    }
  const double f = 1.0 - 1.0 / std::max(1.0, params_.correlation_window);
  // The tracks that ended: running before, not used in this update (in map order).
  std::sort(tracks_.begin(), tracks_.end());
  for (const int j : tracks_)
  {
    if (track_run_[j] == 0 || std::find(tracks_now_.begin(), tracks_now_.end(), j) != tracks_now_.end())
      continue;
    if (track_run_[j] >= kMinTrackImages && track_rows_[j] > 0)
    {
      // Whitened innovations of n images: |sum w|^2 / n ~ tau chi^2(m) (m rows per image), tau = 1
      // when white. In units of the configured noise the scale is tau * c_scale_ (the same
      // matching as adaptNoise), used once the configured noise is rejected at 97.5 %, so a world
      // whose innovations are white keeps it.
      const double images = track_run_[j] - 1.0;  // the first is left out
      c_num_ = f * c_num_ + c_scale_ * track_white_[j].squaredNorm() / images;
      c_den_ = f * c_den_ + std::round(track_rows_[j] / images);  // rows per image
      const bool correlated = c_num_ > chiSquareQuantile(0.975, c_den_);
      c_scale_ = correlated ? std::clamp(c_num_ / c_den_, 1.0, params_.correlation_max_scale) : 1.0;
    }
    track_run_[j] = 0;
    track_white_[j].setZero();
    track_rows_[j] = 0;
  }
  tracks_.swap(tracks_now_);
}

void LampLocalizer::adaptNoise(const UpdateInfo& u)
{
  if (params_.adapt_window <= 0.0 || u.dof <= 0 || !std::isfinite(u.nis))
    return;
  // Covariance matching: E[NIS] = tr(S^-1 H P Hᵀ) q*/q + tr(S^-1 R) r*/r for true scales q*, r*
  // of the noise the filter assumes scaled by q, r; both scales kept in [1, max] (never more
  // confident than configured). The process noise scale learns from the lamps associated afresh
  // (forgetting over adapt_lamp_window of them), the measurement noise scale from the updates
  // whose S the lamps dominate (forgetting over adapt_window updates).
  const double a = u.predicted, b = u.measured;
  if (params_.bias_states > 0 && u.fresh_predicted > 0.0 && std::isfinite(u.fresh_nis))
  {
    // With lamp bias states a fresh lamp's S has three parts: the pose's (the process noise,
    // scale q), its new bias state's (scale b) and its white noise (configured):
    // E[NIS - tr S^-1 R] = q* tr(S^-1 H P_pose Hᵀ) / q + b* tr(S^-1 B) / b. Least squares over the
    // fresh lamps (forgetting over adapt_lamp_window), ridged toward the configured noise by one
    // lamp's worth, gives both: lamps coming after a lamp-free stretch weigh on q, lamps coming
    // while others are tracked on b.
    const double fq = 1.0 - 1.0 / std::max(1.0, params_.adapt_lamp_window);
    const double xq = (u.fresh_predicted - u.fresh_bias) / (q_scale_ * u.inflation);
    const double xb = u.fresh_bias / b_scale_;
    const double y = u.fresh_nis - u.fresh_measured;
    fs_qq_ = fq * fs_qq_ + xq * xq;
    fs_qb_ = fq * fs_qb_ + xq * xb;
    fs_bb_ = fq * fs_bb_ + xb * xb;
    fs_qy_ = fq * fs_qy_ + xq * y;
    fs_by_ = fq * fs_by_ + xb * y;
    q_n_ = fq * q_n_ + 1.0;
    if (q_n_ >= 3.0)
    {
      const double lq = 1.0 + fs_qq_ / q_n_, lb = 1.0 + fs_bb_ / q_n_;  // one lamp's worth
      Eigen::Matrix2d M;
      M << fs_qq_ + lq, fs_qb_, fs_qb_, fs_bb_ + lb;
      const Eigen::Vector2d sol = M.ldlt().solve(Eigen::Vector2d(fs_qy_ + lq, fs_by_ + lb));
      q_scale_ = std::clamp(sol(0), 1.0, params_.adapt_max_process_scale);
      b_scale_ = std::clamp(sol(1), params_.bias_min_scale, params_.correlation_max_scale);
    }
  }
  else if (u.fresh_predicted > 0.0 && std::isfinite(u.fresh_nis))
  {
    const double fq = 1.0 - 1.0 / std::max(1.0, params_.adapt_lamp_window);
    q_num_ = fq * q_num_ + std::max(0.0, u.fresh_nis - u.fresh_measured);
    q_den_ = fq * q_den_ + u.fresh_predicted / (q_scale_ * u.inflation);
    q_n_ = fq * q_n_ + 1.0;
    // At least three lamps' worth of evidence before the scale moves.
    if (q_n_ >= 3.0 && q_den_ > 0.0)
      q_scale_ = std::clamp(q_num_ / q_den_, 1.0, params_.adapt_max_process_scale);
  }
  if (b > a)
  {
    const double fr = 1.0 - 1.0 / std::max(1.0, params_.adapt_window);
    r_num_ = fr * r_num_ + std::max(0.0, u.nis - a);
    r_den_ = fr * r_den_ + b / r_scale_;
    r_n_ = fr * r_n_ + 1.0;
    if (r_n_ >= 10.0 && r_den_ > 0.0)
      r_scale_ = std::clamp(r_num_ / r_den_, 1.0, params_.adapt_max_noise_scale);
  }
}

void LampLocalizer::updateHealth(double t, double distance, int expected, const LabelCounts& counts)
{
  HealthEvidence e;
  e.t = t;
  e.dt = std::max(0.0, t - t_);
  e.distance = distance;
  e.expected = expected;
  e.used_full = counts.used_full;
  e.used_partial = counts.used_partial;
  e.gate_failures = counts.gate_failures;
  e.ambiguous = counts.ambiguous;
  e.gate_offset = counts.gate_offset;
  e.position_sigma = maxPositionSigma(P_.topLeftCorner<3, 3>());
  if (!health_.update(e))
    return;
  ++stats_.lost_events;
  // Never a confident wrong pose: the covariance says we do not know better than this.
  const double sxy = params_.lost_inflate_sigma_xy * params_.lost_inflate_sigma_xy;
  const double syaw = params_.lost_inflate_sigma_yaw * params_.lost_inflate_sigma_yaw;
  P_(0, 0) = std::max(P_(0, 0), sxy);
  P_(1, 1) = std::max(P_(1, 1), sxy);
  P_(2, 2) = std::max(P_(2, 2), syaw);
  bias_states_.clear();
  associator_.clearTracks();
  if (params_.global.on_lost)
  {
    // The lamps contradict the prediction: carried, slipped, or a wrong start. Search the whole
    // map rather than the neighbourhood (evenly spaced lamps would lock onto the wrong one).
    global_active_ = true;
    global_.reset(true);
    last_used_.clear();
    global_cause_ = health_.reason();
    health_.forceLost(t, global_cause_ + "; global localization started");
    // Where the robot is is not known until a lamp seeds the hypotheses: anywhere on the map.
    P_.topLeftCorner<3, 3>() = mapWideCovariance();
    P_.topRightCorner<3, 3>().setZero();
    P_.bottomLeftCorner<3, 3>().setZero();
    ++stats_.global_starts;
  }
  resetBudget();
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

void LampLocalizer::resetBudget()
{
  if (params_.error_budget)
    budget_.reset(Eigen::MatrixXd(P_));
  else
    budget_.clear();
}

Eigen::Matrix3d LampLocalizer::covariance() const
{
  if (!budgetPublished())
    return P_.topLeftCorner<3, 3>();
  StateCov C = budget_.covariance().topLeftCorner<6, 6>();
  applyPoseFloor(&C);
  return C.topLeftCorner<3, 3>();
}

void LampLocalizer::finishResult(const Pose2d& pose, const StateCov& P, const Pose2d& odom_pose,
                                 LocalizationResult* res) const
{
  res->pose = pose;
  // The state's own covariance is published as the error budget has it (an image older than the
  // state gets its prediction's).
  res->covariance = &P == &P_ ? covariance() : Eigen::Matrix3d(P.topLeftCorner<3, 3>());
  res->odom_pose = odom_pose;
  res->map_T_odom = map_T_odom_;
  res->state = health_.state();
  res->reason = health_.reason();
  res->last_lamp = last_lamp_;
  res->since_last_lamp = std::max(0.0, t_ - health_.lastMatchTime());
}

}  // namespace ceiling_lamp_nav
