#include "ceiling_lamp_nav/localization/localization_front_end.h"

#include <algorithm>
#include <utility>

namespace ceiling_lamp_nav
{

LocalizationFrontEnd::LocalizationFrontEnd(const MapQueries& queries, const LocalizerParams& params,
                                           const LocalizationFrontEndParams& front_end, const Pose2d& start_pose)
  : params_(front_end), start_pose_(start_pose), localizer_(queries, params)
{
}

void LocalizationFrontEnd::ensureInitialized(double t)
{
  if (started_)
    return;
  // The robot stands at the start pose when its odometry begins.
  const double sxy = params_.initial_sigma_xy, syaw = params_.initial_sigma_yaw;
  const Eigen::Matrix3d P0 = Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal();
  if (params_.start_global)
    localizer_.startGlobalLocalization(t);
  else
    localizer_.initialize(t, start_pose_, P0);
  started_ = true;
}

void LocalizationFrontEnd::globalLocalization(double t)
{
  if (localizer_.initialized() && t < localizer_.stamp())
    t = localizer_.stamp();
  localizer_.startGlobalLocalization(t);
  started_ = true;
}

bool LocalizationFrontEnd::addOdometrySample(double t, const Pose2d& odom_pose)
{
  ensureInitialized(t);
  if (localizer_.addOdometry(t, odom_pose))
    return true;
  ++stats_.odom_refused;
  return false;
}

bool LocalizationFrontEnd::addOdometry(double t, const Pose2d& odom_pose, double now)
{
  const bool ok = addOdometrySample(t, odom_pose);
  processPending(now, false);
  return ok;
}

uint64_t LocalizationFrontEnd::addImage(LampImage image, double now)
{
  const uint64_t seq = next_sequence_++;
  pending_.push_back(Pending{ seq, now, std::move(image) });
  processPending(now, false);
  return seq;
}

void LocalizationFrontEnd::poll(double now)
{
  processPending(now, true);
}

void LocalizationFrontEnd::flush()
{
  while (!pending_.empty())
  {
    if (lookup_)
      lookup_(pending_.front().image.stamp);
    processFront(!localizer_.canProcess(pending_.front().image.stamp));
  }
}

void LocalizationFrontEnd::initialPose(double t, const Pose2d& pose, const Eigen::Matrix3d& covariance)
{
  Eigen::Matrix3d P = covariance;
  // rviz sends 0.25 m^2 and 0.07 rad^2; a zero covariance would make the filter deaf.
  for (int i = 0; i < 3; ++i)
    P(i, i) = std::max(P(i, i), i < 2 ? params_.initial_sigma_xy * params_.initial_sigma_xy
                                      : params_.initial_sigma_yaw * params_.initial_sigma_yaw);
  localizer_.initialize(std::max(t, localizer_.stamp()), pose, P);
  started_ = true;
}

void LocalizationFrontEnd::processPending(double now, bool force_old)
{
  while (!pending_.empty())
  {
    const Pending& p = pending_.front();
    if (lookup_)
      lookup_(p.image.stamp);
    const bool waited = now - p.arrival >= params_.odom_wait;
    // A later image already waiting means the stream moved on: do not hold this one back.
    const bool later_ready = pending_.size() > 1;
    const bool ready = localizer_.canProcess(p.image.stamp);
    if (!(ready && localizer_.odometryCovers(p.image.stamp)) && !waited && !later_ready)
      return;
    if (!ready && !((force_old && waited) || later_ready))
      return;
    processFront(!ready);
  }
}

void LocalizationFrontEnd::processFront(bool force)
{
  Pending p = std::move(pending_.front());
  pending_.pop_front();
  if (!localizer_.initialized())
    ensureInitialized(p.image.stamp);
  FrontEndOutput out;
  out.sequence = p.sequence;
  out.forced = force;
  LocalizationResult& r = out.result;
  if (!localizer_.processImage(p.image, &r, force))
  {
    // No odometry at all yet: still answer the image (one output per image), with the current
    // estimate and no ids.
    out.processed = false;
    r.stamp = p.image.stamp;
    r.pose = localizer_.pose();
    r.covariance = localizer_.covariance();
    r.state = localizer_.state();
    r.reason = "no odometry received yet";
    r.labels.assign(p.image.lamps.size(), LampLabel{});
    r.map_T_odom = localizer_.mapToOdom();
    ++stats_.unprocessed;
  }
  else
    ++stats_.processed;
  stats_.forced += force ? 1 : 0;
  ++stats_.images;
  if (sink_)
    sink_(p.image, out);
}

}  // namespace ceiling_lamp_nav
