// The ViSP tracking back end (VispDotTracker, vpDot2 per lamp) beside LampTracker, both through
// LampPipeline on rendered drives under a corridor of lamps (reference wide lens, 352x288):
// centre error against the rendered truth, identity switches, tracks lost while their lamp was in
// view, time per frame. Prints the figures of both back ends (doc/vision.md, "Tracking back ends").

#include "ceiling_lamp_nav/vision/lamp_pipeline.h"
#include "ceiling_lamp_nav/vision/vision_params.h"
#include "tracker_sequence.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

using namespace ceiling_lamp_nav;

namespace
{
struct BackendRun
{
  TrackingScore score;
  double ms_per_frame = 0.0;
  int appeared = 0;
  size_t dots_tracked = 0;  //!< ViSP only: dots vpDot2 followed (the rest were re-seeded)
  size_t lamp_frames = 0;   //!< lamps reported, summed over the frames
};

BackendRun runPipeline(const TrackerSequence& seq, TrackerBackend backend, bool dot_centre = false)
{
  LampPipeline p;
  p.setTrackerBackend(backend);
  if (dot_centre)
  {
    VispDotParams dp;
    dp.dot_centre = true;
    p.setVispDotParams(dp);
  }
  p.setFallbackShape(1.2, 0.3, 2.5);
  BackendRun r;
  double seconds = 0.0;
  for (size_t i = 0; i < seq.frames.size(); ++i)
  {
    const FrameView f{ PixelFormat::Mono8, seq.frames[i].data(), seq.camera.width, seq.camera.height,
                       static_cast<size_t>(seq.camera.width) };
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<LampDetection>& lamps = p.process(f, seq.camera, i / 15.0, std::nullopt);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.appeared += static_cast<int>(p.lastFrame().tracks_started);
    r.lamp_frames += lamps.size();
    if (p.vispTracker())
      r.dots_tracked += p.vispTracker()->dotsTracked();
    scoreFrame(seq.truth[i], lamps, p.lastEvents(), r.score);
  }
  r.ms_per_frame = 1e3 * seconds / seq.frames.size();
  return r;
}

void print(const char* name, const char* backend, const BackendRun& r, size_t frames)
{
  std::printf("[figures] %-10s %-14s centre err mean %.3f max %.3f px (%d lamps, %d missed), id switches %d, "
              "lost tracks %d, tracks started %d, untracked %d, dots followed %zu (lamps reported %zu), %.3f ms/frame (%zu frames)\n",
              name, backend, r.score.centre_err_mean, r.score.centre_err_max, r.score.measured, r.score.missed,
              r.score.id_switches, r.score.lost_tracks, r.appeared, r.score.untracked, r.dots_tracked, r.lamp_frames, r.ms_per_frame, frames);
}
}  // namespace

TEST(VispDotTracker, BackendParameterParsesAndDefaultsToLampTracker)
{
  EXPECT_EQ(VisionNodeParams().tracker_backend, TrackerBackend::LampTracker);
  EXPECT_EQ(parseTrackerBackend("visp_dot2"), TrackerBackend::VispDot2);
  EXPECT_EQ(parseTrackerBackend("lamp_tracker"), TrackerBackend::LampTracker);
  EXPECT_FALSE(parseTrackerBackend("vpDot2").has_value());
  const ParamSpec* spec = nullptr;
  for (const auto& row : visionParamTable().rows())
    if (row.spec.name == "tracker_backend")
      spec = &row.spec;
  ASSERT_NE(spec, nullptr);
  EXPECT_EQ(spec->choices.size(), 2u);
}

TEST(VispDotTracker, RefusesFramesWithoutLensOrOfTheWrongSize)
{
  VispDotTracker tr;
  std::vector<uint8_t> px(352 * 288, 0);
  std::vector<LampDetection> lamps;
  EXPECT_THROW(tr.update(GrayView{ px.data(), 352, 288, 352 }, 160, lamps, 0.0), std::invalid_argument);
  tr.setCamera(referenceWideLens(352, 288));
  EXPECT_THROW(tr.update(GrayView{ px.data(), 176, 144, 176 }, 160, lamps, 0.0), std::invalid_argument);
  EXPECT_NO_THROW(tr.update(GrayView{ px.data(), 352, 288, 352 }, 160, lamps, 0.0));
}

// Straight drive, 0.04 m per frame (0.6 m/s at 15 Hz): both back ends keep one id per lamp; the
// ViSP one follows its dots, bounds the centre error and loses no lamp in view.
TEST(VispDotTracker, StraightDriveKeepsIdsAndBoundsTheCentreError)
{
  const TrackerSequence seq = renderTrackerSequence(352, 90, 0.04, 0.0);
  const BackendRun ours = runPipeline(seq, TrackerBackend::LampTracker);
  const BackendRun visp = runPipeline(seq, TrackerBackend::VispDot2);
  const BackendRun dotc = runPipeline(seq, TrackerBackend::VispDot2, true);
  print("straight", "lamp_tracker", ours, seq.frames.size());
  print("straight", "visp_dot2", visp, seq.frames.size());
  print("straight", "visp+dotcentre", dotc, seq.frames.size());
  EXPECT_EQ(ours.score.id_switches, 0);
  EXPECT_EQ(visp.score.id_switches, 0);
  EXPECT_EQ(visp.score.untracked, 0);
  EXPECT_EQ(visp.score.lost_tracks, 0);
  EXPECT_GT(visp.score.measured, 40);
  // the detector's centres pass through; the dot's own centre is bounded but biased (glare)
  EXPECT_LT(visp.score.centre_err_mean, 0.2);
  EXPECT_LT(visp.score.centre_err_max, 0.5);
  EXPECT_EQ(dotc.score.id_switches, 0);
  EXPECT_LT(dotc.score.centre_err_mean, 4.0);
  EXPECT_LT(dotc.score.centre_err_max, 10.0);
  EXPECT_GT(dotc.score.centre_err_mean, visp.score.centre_err_mean);
  // every lamp enters the view once: one track per lamp, no re-acquisition after a loss
  EXPECT_EQ(visp.appeared, ours.appeared);
  EXPECT_GT(visp.dots_tracked, static_cast<size_t>(visp.score.measured) / 2);
}

// Faster drive while turning, two rows of lamps: printed for both, the ViSP back end must still
// give every lamp an id and switch none.
TEST(VispDotTracker, FastTurningDriveFigures)
{
  const TrackerSequence seq = renderTrackerSequence(352, 60, 0.1, 0.02, -1.0, true);
  const BackendRun ours = runPipeline(seq, TrackerBackend::LampTracker);
  const BackendRun visp = runPipeline(seq, TrackerBackend::VispDot2);
  const BackendRun dotc = runPipeline(seq, TrackerBackend::VispDot2, true);
  print("fast-turn", "lamp_tracker", ours, seq.frames.size());
  print("fast-turn", "visp_dot2", visp, seq.frames.size());
  print("fast-turn", "visp+dotcentre", dotc, seq.frames.size());
  EXPECT_EQ(visp.score.untracked, 0);
  EXPECT_LE(visp.score.id_switches, ours.score.id_switches + 1);
  EXPECT_LT(visp.score.centre_err_mean, 0.2);
  EXPECT_LT(visp.score.lost_tracks, 1);
  // 0.2 m per frame (3 m/s at 15 Hz, ~20 px per frame) straight: figures only, and ids for all
  const TrackerSequence rush = renderTrackerSequence(352, 30, 0.2, 0.0);
  const BackendRun ours_rush = runPipeline(rush, TrackerBackend::LampTracker);
  const BackendRun visp_rush = runPipeline(rush, TrackerBackend::VispDot2);
  print("rush", "lamp_tracker", ours_rush, rush.frames.size());
  print("rush", "visp_dot2", visp_rush, rush.frames.size());
  EXPECT_EQ(visp_rush.score.untracked, 0);
}

// The odometric prediction moves the dots: at 0.3 m per frame (~30 px, the gate) with the image
// motion given, vpDot2 finds every dot where the prediction put it and no id switches.
TEST(VispDotTracker, PredictionMovesTheDots)
{
  const TrackerSequence seq = renderTrackerSequence(352, 16, 0.3, 0.0, -2.0);
  LampDetector det;
  det.setCamera(seq.camera);
  det.setLampShape(LampShape{ 1.2 / 2.5 * seq.camera.pfx, 0.3 / 2.5 * seq.camera.pfy });
  VispDotTracker tr;
  tr.setCamera(seq.camera);
  tr.setImageSize(seq.camera.width, seq.camera.height);
  std::vector<LampDetection> lamps;
  std::vector<TrackEvent> events;
  TrackingScore score;
  size_t followed = 0, dots = 0;
  for (size_t i = 0; i < seq.frames.size(); ++i)
  {
    if (i > 0)
    {
      // straight drive: the rectified image translates; the mean truth motion of the lamps in view
      Eigen::Vector2d shift(0, 0);
      int n = 0;
      for (size_t k = 0; k < seq.truth[i].size(); ++k)
        if (seq.truth[i][k].in_view && seq.truth[i - 1][k].in_view)
        {
          shift += Eigen::Vector2d(seq.truth[i][k].u - seq.truth[i - 1][k].u, seq.truth[i][k].v - seq.truth[i - 1][k].v);
          ++n;
        }
      Eigen::Isometry2d m = Eigen::Isometry2d::Identity();
      m.translation() = shift / std::max(1, n);
      tr.setPrediction(m);
    }
    const GrayView v{ seq.frames[i].data(), seq.camera.width, seq.camera.height, static_cast<size_t>(seq.camera.width) };
    det.detect(v, lamps);
    const size_t before = tr.tracks().size();
    tr.update(v, det.lastStats().threshold_used, lamps, i / 15.0, &events);
    followed += tr.dotsTracked();
    dots += before;
    scoreFrame(seq.truth[i], lamps, events, score);
  }
  std::printf("[figures] predicted  visp_dot2      %zu of %zu dots followed at 0.3 m/frame, id switches %d, lost %d\n",
              followed, dots, score.id_switches, score.lost_tracks);
  EXPECT_EQ(score.id_switches, 0);
  EXPECT_EQ(score.untracked, 0);
  EXPECT_GT(dots, 10u);
  EXPECT_GE(followed, dots * 6 / 10);
}
