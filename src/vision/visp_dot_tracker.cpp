#include "ceiling_lamp_nav/vision/visp_dot_tracker.h"

#include "ceiling_lamp_nav/geometry/angles.h"

#include <visp3/blob/vpDot2.h>
#include <visp3/core/vpException.h>
#include <visp3/core/vpImage.h>

#include <algorithm>
#include <cmath>
#include <list>
#include <stdexcept>
#include <string>

namespace ceiling_lamp_nav
{

namespace
{
constexpr double kFallbackPenalty = 1e12;  // px^2: dot pairs are served before fallback pairs

//! The dot's centre in the rectified frame: the centroid of its border (vpDot2's Freeman chain
//! of raw border pixels) mapped point by point through the lens tables. The raw centre of
//! gravity mapped as one point would be off by px on a wide lens (the lens compresses the far
//! side of a large lamp more than the near one). Falls back to the mapped raw CoG for a
//! degenerate border.
Point2d rectifiedCentre(const vpDot2& dot, const LensTables& tables)
{
  const std::list<vpImagePoint>& edges = dot.getEdges();
  double a = 0.0, cu = 0.0, cv = 0.0;
  if (edges.size() >= 3)
  {
    Point2d prev = tables.rawToRectified(edges.back().get_u(), edges.back().get_v());
    for (const vpImagePoint& e : edges)
    {
      const Point2d p = tables.rawToRectified(e.get_u(), e.get_v());
      const double cross = prev.x * p.y - p.x * prev.y;
      a += cross;
      cu += (prev.x + p.x) * cross;
      cv += (prev.y + p.y) * cross;
      prev = p;
    }
  }
  if (std::abs(a) < 1.0)
    return tables.rawToRectified(dot.getCog().get_u(), dot.getCog().get_v());
  return Point2d{ cu / (3.0 * a), cv / (3.0 * a) };
}
}  // namespace

//! One lamp's vpDot2 and where it was last found (raw and rectified px).
struct VispDot
{
  vpDot2 dot;
  bool seeded = false;  //!< initTracking succeeded once (else the track lives on detections)
  bool found = false;   //!< tracked in this frame
  double raw_u = 0.0, raw_v = 0.0;    //!< last centre of gravity (raw px)
  double rect_u = 0.0, rect_v = 0.0;  //!< same, rectified through the lens tables
  double area = 0.0;                  //!< (raw px^2)
};

struct VispDotTracker::Impl
{
  vpImage<unsigned char> image;  //!< wraps the frame (copyData false) or `copy`
  std::vector<uint8_t> copy;     //!< only for frames whose rows are padded
  std::vector<VispDot> dots;     //!< parallel to tracks_
};

VispDotTracker::VispDotTracker(const LampTrackerParams& params) : params_(params), impl_(std::make_unique<Impl>())
{
  reserve(16);
}

VispDotTracker::~VispDotTracker() = default;

void VispDotTracker::setCamera(const CameraModel& camera)
{
  if (has_camera_ && !map_ && camera == camera_)
    return;
  if (const std::string err = camera.validate(); !err.empty())
    throw std::invalid_argument("VispDotTracker: camera: " + err);
  tables_.build(camera, 0.0);
  camera_ = camera;
  has_camera_ = true;
  map_.reset();
  reset();
}

void VispDotTracker::setErrorMap(const std::shared_ptr<const ErrorMap>& map)
{
  if (!map)
    throw std::invalid_argument("VispDotTracker: null error map");
  if (map == map_)
    return;
  if (const std::string err = map->validate(); !err.empty())
    throw std::invalid_argument("VispDotTracker: error map: " + err);
  tables_.build(*map, 0.0);
  map_ = map;
  has_camera_ = false;
  reset();
}

void VispDotTracker::setImageSize(int width, int height)
{
  width_ = std::max(0, width);
  height_ = std::max(0, height);
}

void VispDotTracker::reserve(size_t max_lamps)
{
  tracks_.reserve(max_lamps);
  impl_->dots.reserve(max_lamps);
  pairs_.reserve(max_lamps * max_lamps);
  lamp_track_.reserve(max_lamps);
  track_matched_.reserve(max_lamps);
}

void VispDotTracker::reset()
{
  tracks_.clear();
  impl_->dots.clear();
  has_prediction_ = false;
}

void VispDotTracker::setPrediction(const Eigen::Isometry2d& prev_to_current)
{
  prediction_ = prev_to_current;
  has_prediction_ = true;
}

const LampTrack* VispDotTracker::find(uint32_t id) const
{
  for (const LampTrack& t : tracks_)
    if (t.id == id)
      return &t;
  return nullptr;
}

void VispDotTracker::update(const GrayView& raw, int threshold, std::vector<LampDetection>& lamps, double stamp,
                            std::vector<TrackEvent>* events)
{
  if (!hasLens())
    throw std::invalid_argument("VispDotTracker: update() before setCamera() / setErrorMap()");
  if (raw.width != tables_.width || raw.height != tables_.height || !raw.data || raw.step < size_t(raw.width))
    throw std::invalid_argument("VispDotTracker: frame " + std::to_string(raw.width) + "x" +
                                std::to_string(raw.height) + " (step " + std::to_string(raw.step) +
                                ") does not fit the lens " + std::to_string(tables_.width) + "x" +
                                std::to_string(tables_.height));
  if (events)
    events->clear();
  const int grey_min = std::clamp(threshold, 1, 255);
  wrap(raw);
  predictTracks();
  trackDots(grey_min);
  associate(lamps);
  updateMatched(lamps, grey_min, stamp);
  endLost(stamp, events);
  startNew(lamps, grey_min, stamp, events);
}

//! Zero copy: vpImage points at the frame's own pixels (it only reads them); padded rows, which
//! vpImage cannot express, are packed into `copy` first.
void VispDotTracker::wrap(const GrayView& raw)
{
  const auto w = static_cast<unsigned>(raw.width), h = static_cast<unsigned>(raw.height);
  unsigned char* data = const_cast<unsigned char*>(raw.data);
  if (raw.step != size_t(raw.width))
  {
    impl_->copy.resize(size_t(w) * h);
    for (unsigned y = 0; y < h; ++y)
      std::copy(raw.data + y * raw.step, raw.data + y * raw.step + w, impl_->copy.data() + size_t(y) * w);
    data = impl_->copy.data();
  }
  impl_->image.init(data, h, w, false);
}

Point2d VispDotTracker::rectifiedToRaw(const Point2d& raw_guess, const Point2d& rect) const
{
  Point2d x = raw_guess;
  for (int it = 0; it < 4; ++it)
  {
    const Point2d r = tables_.rawToRectified(x.x, x.y);
    const int px = std::clamp(static_cast<int>(std::lround(x.x)), 0, tables_.width - 1);
    const int py = std::clamp(static_cast<int>(std::lround(x.y)), 0, tables_.height - 1);
    const size_t i = tables_.index(px, py);
    const double a = tables_.jac_u_x[i], b = tables_.jac_u_y[i], c = tables_.jac_v_x[i], d = tables_.jac_v_y[i];
    const double det = a * d - b * c;
    if (!(std::abs(det) > 1e-9))
      break;
    const double eu = rect.x - r.x, ev = rect.y - r.y;
    x.x += (d * eu - b * ev) / det;
    x.y += (-c * eu + a * ev) / det;
    if (eu * eu + ev * ev < 1e-4)
      break;
  }
  return x;
}

//! Moves every track into this frame: by the given prediction (consumed), else by its own image
//! velocity; each dot is moved to the raw position of its track's prediction.
void VispDotTracker::predictTracks()
{
  const double rot = has_prediction_ ? std::atan2(prediction_.linear()(1, 0), prediction_.linear()(0, 0)) : 0.0;
  for (size_t ti = 0; ti < tracks_.size(); ++ti)
  {
    LampTrack& t = tracks_[ti];
    if (has_prediction_)
    {
      const Eigen::Vector2d p = prediction_ * Eigen::Vector2d(t.u, t.v);
      t.u = p.x();
      t.v = p.y();
      t.theta = wrapAxisAngle(t.theta + rot);
    }
    else
    {
      t.u += t.vel_u;
      t.v += t.vel_v;
    }
    VispDot& d = impl_->dots[ti];
    if (!d.seeded)
      continue;
    // the dot's own centre moves as the lamp does
    Eigen::Vector2d p(d.rect_u + t.vel_u, d.rect_v + t.vel_v);
    if (has_prediction_)
      p = prediction_ * Eigen::Vector2d(d.rect_u, d.rect_v);
    const Point2d raw = rectifiedToRaw(Point2d{ d.raw_u, d.raw_v }, Point2d{ p.x(), p.y() });
    d.dot.setCog(vpImagePoint(raw.y, raw.x));
  }
  has_prediction_ = false;
}

//! vpDot2 on the raw frame around each dot's predicted position; a dot whose size jumped is lost.
void VispDotTracker::trackDots(int threshold)
{
  dots_tracked_ = 0;
  const vpImage<unsigned char>& I = impl_->image;
  for (VispDot& d : impl_->dots)
  {
    d.found = false;
    if (!d.seeded)
      continue;
    const vpImagePoint c = d.dot.getCog();
    if (c.get_u() < 0.0 || c.get_v() < 0.0 || c.get_u() > I.getWidth() - 1.0 || c.get_v() > I.getHeight() - 1.0)
      continue;  // predicted out of the raw image
    d.dot.setGrayLevelMin(static_cast<unsigned>(threshold));
    d.dot.setGrayLevelMax(255);
    try
    {
      d.dot.track(I);
    }
    catch (const vpException&)
    {
      continue;  // not found near the prediction: the detector re-seeds it
    }
    const double area = d.dot.getArea();
    const double ratio = d.area > 0.0 ? area / d.area : 1.0;
    if (!(area > 0.0) || ratio > dot_params_.max_area_change || ratio < 1.0 / dot_params_.max_area_change)
      continue;
    const vpImagePoint cog = d.dot.getCog();
    d.raw_u = cog.get_u();
    d.raw_v = cog.get_v();
    const Point2d r = rectifiedCentre(d.dot, tables_);
    d.rect_u = r.x;
    d.rect_v = r.y;
    d.area = area;
    d.found = true;
    ++dots_tracked_;
  }
}

//! Global greedy nearest neighbour, as LampTracker's: a found dot pairs with the detections
//! whose visible centre (eq. 6 CoG) is near the dot's; a lost dot's track pairs by its predicted
//! lamp centre (gate and orientation test of LampTracker), after every dot pair.
void VispDotTracker::associate(const std::vector<LampDetection>& lamps)
{
  pairs_.clear();
  if (pairs_.capacity() < tracks_.size() * lamps.size())
    pairs_.reserve(tracks_.size() * lamps.size());
  for (size_t ti = 0; ti < tracks_.size(); ++ti)
    for (size_t li = 0; li < lamps.size(); ++li)
    {
      const LampDetection& l = lamps[li];
      const LampTrack& t = tracks_[ti];
      const VispDot& d = impl_->dots[ti];
      const bool loose = (l.partial && !l.recovered) || t.partial;
      const double gate = loose ? params_.partial_gate_px : params_.gate_px;
      double du = l.u - t.u, dv = l.v - t.v, penalty = kFallbackPenalty;
      if (d.found)
      {
        du = l.cog_u - d.rect_u;
        dv = l.cog_v - d.rect_v;
        penalty = 0.0;
      }
      const double d2 = du * du + dv * dv;
      if (d2 > gate * gate)
        continue;
      if (!d.found && !loose && std::abs(wrapAxisAngle(l.theta - t.theta)) > params_.max_theta_jump)
        continue;
      pairs_.push_back(Pair{ d2 + penalty, static_cast<int>(ti), static_cast<int>(li) });
    }
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& a, const Pair& b) { return a.d2 < b.d2; });
  lamp_track_.assign(lamps.size(), -1);
  track_matched_.assign(tracks_.size(), 0);
  for (const Pair& p : pairs_)
  {
    if (track_matched_[p.track] || lamp_track_[p.lamp] >= 0)
      continue;
    track_matched_[p.track] = 1;
    lamp_track_[p.lamp] = p.track;
  }
}

namespace
{
constexpr int kSeedAttempts = 6;
constexpr double kSeedMinAreaFraction = 0.5;  // of the detector's raw component

//! vpDot2 started on `ip`; true when it took at least kSeedMinAreaFraction of the component (a
//! start next to a hole in the lamp, e.g. a noisy pixel below the threshold, follows the hole).
bool tryInit(const vpImage<unsigned char>& I, const vpImagePoint& ip, const LampDetection& l, int threshold,
             const VispDotParams& p, VispDot& d)
{
  d.dot = vpDot2();
  d.dot.setGraphics(false);
  d.dot.setComputeMoments(false);
  d.dot.setEllipsoidShapePrecision(0.0);  // lamps are rectangles, not ellipses
  d.dot.setSizePrecision(p.size_precision);
  try
  {
    d.dot.initTracking(I, ip, static_cast<unsigned>(threshold), 255);
  }
  catch (const vpException&)
  {
    return false;
  }
  return d.dot.getArea() >= kSeedMinAreaFraction * l.area;
}

//! vpDot2 on the lamp's raw component, started from its raw bounding box centre or, failing
//! that, from bright pixels along the box's middle row and column; the centre is mapped through
//! `tables`. False when vpDot2 took none of them.
bool seedDot(const vpImage<unsigned char>& I, const LensTables& tables, const LampDetection& l, int threshold,
             const VispDotParams& p, VispDot& d)
{
  d.seeded = false;
  const int w = static_cast<int>(I.getWidth()), h = static_cast<int>(I.getHeight());
  const int cx = std::clamp(l.bbox_x + l.bbox_w / 2, 0, w - 1), cy = std::clamp(l.bbox_y + l.bbox_h / 2, 0, h - 1);
  const int reach = std::max(l.bbox_w, l.bbox_h) / 2, stride = std::max(1, reach / 4);
  int attempts = 0;
  for (int r = 0; r <= reach && attempts < kSeedAttempts && !d.seeded; r += (r == 0 ? 1 : stride))
    for (const auto& [dx, dy] : { std::pair{ r, 0 }, std::pair{ -r, 0 }, std::pair{ 0, r }, std::pair{ 0, -r } })
    {
      const int x = cx + dx, y = cy + dy;
      if (x < 0 || y < 0 || x >= w || y >= h || I[y][x] < threshold || attempts >= kSeedAttempts)
        continue;
      ++attempts;
      if (tryInit(I, vpImagePoint(y, x), l, threshold, p, d))
      {
        d.seeded = true;
        break;
      }
      if (r == 0)
        break;
    }
  if (!d.seeded)
    return false;
  const vpImagePoint cog = d.dot.getCog();
  d.raw_u = cog.get_u();
  d.raw_v = cog.get_v();
  const Point2d rc = rectifiedCentre(d.dot, tables);
  d.rect_u = rc.x;
  d.rect_v = rc.y;
  d.area = d.dot.getArea();
  return true;
}
}  // namespace

//! Matched tracks take their detection (a whole lamp followed by its dot takes the dot's
//! rectified centre with VispDotParams::dot_centre); a track whose dot was lost is re-seeded on
//! its detection.
void VispDotTracker::updateMatched(std::vector<LampDetection>& lamps, int threshold, double stamp)
{
  for (size_t li = 0; li < lamps.size(); ++li)
  {
    const int ti = lamp_track_[li];
    if (ti < 0)
      continue;
    LampTrack& t = tracks_[ti];
    LampDetection& l = lamps[li];
    VispDot& d = impl_->dots[ti];
    if (!d.found)
    {
      seedDot(impl_->image, tables_, l, threshold, dot_params_, d);
    }
    else if (dot_params_.dot_centre && !l.partial)
    {
      l.u = d.rect_u;
      l.v = d.rect_v;
    }
    takeDetection(t, l, stamp, params_.velocity_gain);
  }
}

//! Unmatched tracks coast (at their dot when it was found, else at the prediction), or end:
//! missed too often, or out of the image.
void VispDotTracker::endLost(double stamp, std::vector<TrackEvent>* events)
{
  size_t keep = 0;
  for (size_t ti = 0; ti < tracks_.size(); ++ti)
  {
    LampTrack& t = tracks_[ti];
    VispDot& d = impl_->dots[ti];
    bool alive = true;
    if (!track_matched_[ti])
    {
      ++t.missed;
      if (d.found)
      {
        // the lamp is still there (the detector rejected it this frame): follow the dot
        t.u = d.rect_u;
        t.v = d.rect_v;
      }
      const double m = params_.exit_margin_px;
      const bool outside = width_ > 0 && height_ > 0 &&
                           (t.u < -m - 0.5 || t.v < -m - 0.5 || t.u > width_ - 0.5 + m || t.v > height_ - 0.5 + m);
      alive = t.missed <= params_.max_coast_frames && !outside;
      if (!alive && events)
        events->push_back(TrackEvent{ TrackEvent::kDisappeared, t.id, t.u, t.v, stamp });
    }
    if (alive)
    {
      if (keep != ti)
      {
        tracks_[keep] = t;
        impl_->dots[keep] = std::move(d);
      }
      ++keep;
    }
  }
  tracks_.resize(keep);
  impl_->dots.resize(keep);
}

//! New tracks, each with its dot, for the unmatched detections.
void VispDotTracker::startNew(std::vector<LampDetection>& lamps, int threshold, double stamp,
                              std::vector<TrackEvent>* events)
{
  for (size_t li = 0; li < lamps.size(); ++li)
  {
    if (lamp_track_[li] >= 0)
      continue;
    LampDetection& l = lamps[li];
    LampTrack t;
    t.id = next_id_++;
    t.u = t.seen_u = l.u;
    t.v = t.seen_v = l.v;
    t.theta = l.theta;
    t.partial = l.partial && !l.recovered;
    t.hits = 1;
    t.first_seen = t.last_seen = stamp;
    l.track_id = t.id;
    VispDot d;
    seedDot(impl_->image, tables_, l, threshold, dot_params_, d);
    tracks_.push_back(t);
    impl_->dots.push_back(std::move(d));
    if (events)
      events->push_back(TrackEvent{ TrackEvent::kAppeared, t.id, t.u, t.v, stamp });
  }
}

}  // namespace ceiling_lamp_nav
