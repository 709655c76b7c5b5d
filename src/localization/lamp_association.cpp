#include "ceiling_lamp_nav/localization/lamp_association.h"

#include "ceiling_lamp_nav/geometry/angles.h"
#include "ceiling_lamp_nav/localization/chi_square.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ceiling_lamp_nav
{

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
    case LabelOutcome::Withheld:
      return "withheld";
  }
  return "?";
}

void lampInnovation(const LampObservation& obs, const MapLamp& l, const Pose2d& x, bool use_axis, Eigen::Vector3d* nu,
                    Eigen::Matrix3d* H)
{
  const double c = std::cos(x.yaw), s = std::sin(x.yaw);
  const double dx = l.x - x.x, dy = l.y - x.y;
  const double h1 = c * dx + s * dy;
  const double h2 = -s * dx + c * dy;
  (*nu)(0) = obs.z.position.x() - h1;
  (*nu)(1) = obs.z.position.y() - h2;
  (*nu)(2) = use_axis ? wrapAxisAngle(obs.z.axis - (l.yaw - x.yaw)) : 0.0;
  *H << -c, -s, h2, s, -c, -h1, 0.0, 0.0, use_axis ? -1.0 : 0.0;
}

LampAssociator::LampAssociator(const MapQueries& queries, const AssociationParams& params)
  : queries_(queries), map_(queries.map())
{
  setParams(params);
}

void LampAssociator::setParams(const AssociationParams& p)
{
  params_ = p;
  // The gate as the filter has always computed it: Wilson-Hilferty (about 1 % of the exact
  // quantile at these degrees of freedom).
  gate_chi2_3_ = chiSquareQuantileWilsonHilferty(p.gate_probability, 3);
  gate_chi2_2_ = chiSquareQuantileWilsonHilferty(p.gate_probability, 2);
  reacq_chi2_3_ = chiSquareQuantileWilsonHilferty(p.reacquire_gate_probability, 3);
  reacq_chi2_2_ = chiSquareQuantileWilsonHilferty(p.reacquire_gate_probability, 2);
}

bool LampAssociator::lampUsesAxis(int index) const
{
  const MapLamp& l = map_.lamps[index];
  return l.width > 0.0 && l.length / l.width >= params_.min_axis_ratio;
}

bool LampAssociator::shapeFits(const LampDetection& d, const CameraGeometry& cam, const LampInBase& z, int index) const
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

bool LampAssociator::evaluate(const LampObservation& o, int index, const Pose2d& x, const Eigen::Matrix3d& P,
                              double g3, double g2, AssociationCandidate* cand) const
{
  cand->index = index;
  cand->use_axis = lampUsesAxis(index);
  Eigen::Matrix3d H;
  lampInnovation(o, map_.lamps[index], x, cand->use_axis, &cand->innovation, &H);
  Eigen::Matrix3d S = H * P * H.transpose() + o.z.covariance;
  if (cand->use_axis)
    cand->d2 = cand->innovation.dot(S.ldlt().solve(cand->innovation));
  else
  {
    const Eigen::Vector2d n = cand->innovation.head<2>();
    cand->d2 = n.dot(S.topLeftCorner<2, 2>().ldlt().solve(n));
  }
  return cand->d2 <= (cand->use_axis ? g3 : g2);
}

bool LampAssociator::keepTrackLabel(const LampImage& image, std::size_t i, const LampObservation& o, const Pose2d& x,
                                    const Eigen::Matrix3d& P, double g3, double g2, LampLabel* lab,
                                    AssociationCandidate* chosen)
{
  const LampDetection& det = image.lamps[i];
  auto it = tracks_.find(det.track_id);
  if (it == tracks_.end())
    return false;
  AssociationCandidate cand;
  if (evaluate(o, it->second.index, x, P, g3, g2, &cand) && shapeFits(det, image.camera, o.z, cand.index))
  {
    lab->outcome = o.usable ? LabelOutcome::TrackKept : LabelOutcome::LabelOnly;
    lab->map_index = cand.index;
    lab->mahalanobis2 = cand.d2;
    *chosen = cand;
    return true;
  }
  tracks_.erase(it);  // inconsistent: associate afresh
  return false;
}

void LampAssociator::searchMap(const LampImage& image, std::size_t i, const LampObservation& o, const Pose2d& x,
                               const Eigen::Matrix3d& P, double radius, double g3, double g2, LampLabel* lab,
                               AssociationCandidate* chosen) const
{
  const LampDetection& det = image.lamps[i];
  const double c = std::cos(x.yaw), s = std::sin(x.yaw);
  const double wx = x.x + c * o.z.position.x() - s * o.z.position.y();
  const double wy = x.y + s * o.z.position.x() + c * o.z.position.y();
  int near = 0, shape_ok = 0, passing = 0;
  AssociationCandidate best, nearest;
  best.d2 = nearest.d2 = std::numeric_limits<double>::infinity();
  for (int j : queries_.lampsNear(wx, wy, radius))
  {
    ++near;
    if (!shapeFits(det, image.camera, o.z, j))
      continue;
    ++shape_ok;
    AssociationCandidate cand;
    const bool pass = evaluate(o, j, x, P, g3, g2, &cand);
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
    lab->outcome = LabelOutcome::NoCandidate;
  else if (shape_ok == 0)
    lab->outcome = LabelOutcome::ShapeMismatch;
  else if (passing == 0)
  {
    lab->outcome = LabelOutcome::GateFailed;
    lab->mahalanobis2 = nearest.d2;
  }
  else if (passing > 1)
  {
    lab->outcome = LabelOutcome::Ambiguous;
    lab->mahalanobis2 = best.d2;
  }
  else
  {
    lab->outcome = o.usable ? LabelOutcome::Matched : LabelOutcome::LabelOnly;
    lab->map_index = best.index;
    lab->mahalanobis2 = best.d2;
    *chosen = best;
  }
}

void LampAssociator::associate(const LampImage& image, const std::vector<LampObservation>& obs, const Pose2d& x,
                               const Eigen::Matrix3d& P, bool lost, std::vector<LampLabel>* labels,
                               std::vector<AssociationCandidate>* chosen)
{
  const double g3 = lost ? reacq_chi2_3_ : gate_chi2_3_;
  const double g2 = lost ? reacq_chi2_2_ : gate_chi2_2_;
  const double radius = params_.candidate_radius + 3.0 * maxPositionSigma(P);
  labels->assign(obs.size(), LampLabel{});
  chosen->assign(obs.size(), AssociationCandidate{});
  for (std::size_t i = 0; i < obs.size(); ++i)
  {
    LampLabel& lab = (*labels)[i];
    if (!obs[i].valid)
    {
      lab.outcome = LabelOutcome::Invalid;
      continue;
    }
    // A track once labelled keeps its label while it stays consistent (inside the gate).
    if (!lost && image.lamps[i].track_id != 0 &&
        keepTrackLabel(image, i, obs[i], x, P, g3, g2, &lab, &(*chosen)[i]))
      continue;
    searchMap(image, i, obs[i], x, P, radius, g3, g2, &lab, &(*chosen)[i]);
  }
  resolveConflicts(image, obs, x, labels, chosen);
}

bool LampAssociator::namesLamp(const LampImage& image, const LampObservation& o, std::size_t i, const Pose2d& x,
                               int index) const
{
  // An id says "this detection's centre is lamp X's centre". An unreliable detection overlapping
  // another detection of the image (a lamp split in two, or merged with a glare) names nothing:
  // which of the two is the lamp's centre is unknown. A partial detection names its lamp only when
  // it was completed from the lamp's known rectangle (its u, v is then the lamp's centre: an uncompleted
  // piece's centre is the piece's, up to half a lamp away) and both that centre and the predicted
  // one lie well inside the image: a completion near the border is extrapolated from a small
  // piece, and the prediction cannot tell on which side of the border the centre falls. A partial
  // of a lamp whose centre lies off the image (a big lamp leaving it) is used as measured but
  // names no lamp.
  const LampDetection& d = image.lamps[i];
  if (!o.reliable)
    for (std::size_t k = 0; k < image.lamps.size(); ++k)
    {
      const LampDetection& e = image.lamps[k];
      if (k != i && std::hypot(e.u - d.u, e.v - d.v) < std::max({ d.length, e.length, 1.0 }))
        return false;
    }
  if (!d.partial)
    return true;
  const double m = params_.id_border_margin * image.camera.intrinsics.width;
  const double w = image.camera.intrinsics.width, h = image.camera.intrinsics.height;
  const bool inside = d.u >= m - 0.5 && d.u <= w - 0.5 - m && d.v >= m - 0.5 && d.v <= h - 0.5 - m;
  return d.recovered && inside && centreInImage(image.camera, x, index, m);
}

void LampAssociator::resolveConflicts(const LampImage& image, const std::vector<LampObservation>& obs,
                                      const Pose2d& x, std::vector<LampLabel>* labels,
                                      std::vector<AssociationCandidate>* chosen)
{
  const std::size_t n = labels->size();
  // Two lamps of one image cannot be the same map lamp: the closer one keeps it.
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = i + 1; k < n; ++k)
    {
      LampLabel& a = (*labels)[i];
      LampLabel& b = (*labels)[k];
      if (a.map_index < 0 || a.map_index != b.map_index)
        continue;
      LampLabel& loser = a.mahalanobis2 <= b.mahalanobis2 ? b : a;
      loser.outcome = LabelOutcome::Conflict;
      loser.map_index = -1;
    }
  for (std::size_t i = 0; i < n; ++i)
  {
    LampLabel& lab = (*labels)[i];
    if (lab.map_index >= 0)
    {
      if (namesLamp(image, obs[i], i, x, lab.map_index))
        lab.id = map_.lamps[lab.map_index].id;
      if (image.lamps[i].track_id != 0)
        tracks_[image.lamps[i].track_id] = TrackLabel{ lab.map_index, image.stamp };
    }
    else
      (*chosen)[i].index = -1;
  }
}

void LampAssociator::expireTracks(double stamp)
{
  // The tracker reuses no ids, but keep the map small.
  for (auto it = tracks_.begin(); it != tracks_.end();)
    it = stamp - it->second.last_seen > params_.track_timeout ? tracks_.erase(it) : std::next(it);
}

bool LampAssociator::centreInImage(const CameraGeometry& cam, const Pose2d& x, int index, double margin) const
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
  return raw.x >= margin - 0.5 && raw.x < w - 0.5 - margin && raw.y >= margin - 0.5 && raw.y < h - 0.5 - margin;
}

}  // namespace ceiling_lamp_nav
