#pragma once
// A rendered drive under a corridor of lamps, for comparing the tracking back ends (bench_vision
// and test_vision_visp_dot_tracker): frames from the reference wide lens, the truth of every lamp
// in every frame, and the scoring of track ids and centres against that truth.

#include "ceiling_lamp_nav/sim/ceiling_renderer.h"
#include "ceiling_lamp_nav/vision/lamp_tracker.h"
#include "ceiling_lamp_nav/vision/reference_lenses.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace ceiling_lamp_nav
{

struct TrackerSequence
{
  CameraModel camera;
  std::vector<std::vector<uint8_t>> frames;   //!< mono8, packed rows
  std::vector<std::vector<LampTruth>> truth;  //!< per frame, per lamp of the scene
};

//! @brief `n` frames of a robot driving `step` m per frame along +x from x0 while turning `yaw_rate`
//! rad per frame, under lamps 1.6 m apart along x (two rows when `two_rows`), 2.5 m above the camera.
inline TrackerSequence renderTrackerSequence(int width, int n, double step, double yaw_rate, double x0 = -1.0,
                                             bool two_rows = false, unsigned seed = 11)
{
  TrackerSequence s;
  s.camera = referenceWideLens(width, width == 640 ? 480 : width * 288 / 352);
  CeilingScene scene;
  for (int k = -2; k <= 6; ++k)
  {
    CeilingLamp l;
    l.x = 1.6 * k;
    l.y = two_rows ? (k % 2 ? 0.5 : -0.5) : 0.0;
    scene.lamps.push_back(l);
  }
  CeilingRenderer renderer(s.camera);
  std::mt19937 rng(seed);
  RenderOptions opt;
  const size_t pixels = static_cast<size_t>(s.camera.width) * s.camera.height;
  for (int i = 0; i < n; ++i)
  {
    const double yaw = yaw_rate * i;
    const double x = x0 + step * i * std::cos(0.5 * yaw), y = step * i * std::sin(0.5 * yaw);
    const Eigen::Isometry3d pose = upwardCameraPose(x, y, yaw, 0.4);
    s.frames.emplace_back(pixels);
    opt.time = i / 15.0;
    renderer.render(scene, pose, opt, rng, s.frames.back().data(), s.camera.width);
    s.truth.emplace_back();
    for (const CeilingLamp& l : scene.lamps)
      s.truth.back().push_back(projectLamp(s.camera, pose, l));
  }
  return s;
}

//! @brief How a back end did on a sequence.
struct TrackingScore
{
  double centre_err_mean = 0.0, centre_err_max = 0.0;  //!< (px) fully visible lamps
  int measured = 0;       //!< fully visible lamps found
  int missed = 0;         //!< fully visible lamps not found
  int id_switches = 0;    //!< a lamp found in two consecutive frames under different ids
  int lost_tracks = 0;    //!< tracks ended while their lamp was still fully visible
  int untracked = 0;      //!< fully visible lamps found without a track id
  std::vector<uint32_t> last_id;  //!< per truth lamp, the id in the previous frame (0 = not found)
  double sum = 0.0;
};

//! @brief Scores one frame's output (`lamps` with ids, `events` of that frame) against `truth`.
inline void scoreFrame(const std::vector<LampTruth>& truth, const std::vector<LampDetection>& lamps,
                       const std::vector<TrackEvent>& events, TrackingScore& s)
{
  s.last_id.resize(truth.size(), 0);
  for (size_t k = 0; k < truth.size(); ++k)
  {
    const LampTruth& t = truth[k];
    const LampDetection* best = nullptr;
    double bd = 0.25 * t.length_px;
    for (const LampDetection& l : lamps)
      if (const double d = std::hypot(l.u - t.u, l.v - t.v); d < bd)
      {
        bd = d;
        best = &l;
      }
    const uint32_t id = best ? best->track_id : 0;
    if (t.fully_visible)
    {
      if (!best)
        ++s.missed;
      else
      {
        ++s.measured;
        s.sum += bd;
        s.centre_err_max = std::max(s.centre_err_max, bd);
        s.untracked += id == 0 ? 1 : 0;
      }
      for (const TrackEvent& e : events)
        if (e.type == TrackEvent::kDisappeared && std::hypot(e.u - t.u, e.v - t.v) < 0.5 * t.length_px)
          ++s.lost_tracks;
    }
    if (id != 0 && s.last_id[k] != 0 && id != s.last_id[k])
      ++s.id_switches;
    s.last_id[k] = id;
  }
  s.centre_err_mean = s.measured ? s.sum / s.measured : 0.0;
}

}  // namespace ceiling_lamp_nav
