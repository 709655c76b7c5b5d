// The tracking back ends, time per frame: LampTracker (nearest neighbour on the detections) vs
// VispDotTracker (one vpDot2 per lamp on the raw frame), on a rendered drive under a corridor of
// lamps (2-3 lamps in view, moving 0.04 m per frame, reference wide lens). Detection is done once
// beforehand: only the tracker's update() is timed, one frame per iteration, cycling through the
// sequence. Counters: the accuracy of each back end on the same frames (tracker_sequence.h).
// Run: cmake --build build --target bench_tracker && build/devel/lib/ceiling_lamp_nav/bench_tracker

#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_tracker.h"
#include "ceiling_lamp_nav/vision/visp_dot_tracker.h"
#include "tracker_sequence.h"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

using namespace ceiling_lamp_nav;

namespace
{

//! A drive with the detector's output (and threshold) for every frame; rendered once per width.
struct Detected
{
  TrackerSequence seq;
  std::vector<std::vector<LampDetection>> lamps;
  std::vector<int> threshold;
};

const Detected& detected(int width)
{
  static std::map<int, std::unique_ptr<Detected>> cache;
  auto& slot = cache[width];
  if (slot)
    return *slot;
  slot = std::make_unique<Detected>();
  slot->seq = renderTrackerSequence(width, 60, 0.04, 0.0);
  LampDetector det;
  det.setCamera(slot->seq.camera);
  const double f = slot->seq.camera.pfx;
  det.setLampShape(LampShape{ 1.2 / 2.5 * f, 0.3 / 2.5 * f });
  for (const auto& frame : slot->seq.frames)
  {
    slot->lamps.emplace_back();
    det.detect(GrayView{ frame.data(), slot->seq.camera.width, slot->seq.camera.height,
                         static_cast<size_t>(slot->seq.camera.width) },
               slot->lamps.back());
    slot->threshold.push_back(det.lastStats().threshold_used);
  }
  return *slot;
}

template <class Update, class Reset>
void runTracker(benchmark::State& state, const Detected& d, Update update, Reset reset)
{
  std::vector<LampDetection> lamps;
  lamps.reserve(64);
  std::vector<TrackEvent> events;
  events.reserve(64);
  TrackingScore score;
  size_t i = 0;
  bool scoring = true;
  for (auto _ : state)
  {
    lamps = d.lamps[i];  // the same copy for both back ends (the ViSP one refines centres)
    update(i, lamps, events);
    if (scoring)
      scoreFrame(d.seq.truth[i], lamps, events, score);
    if (++i == d.lamps.size())
    {
      i = 0;
      scoring = false;
      reset();
    }
  }
  state.counters["err_mean_px"] = score.centre_err_mean;
  state.counters["err_max_px"] = score.centre_err_max;
  state.counters["id_switches"] = score.id_switches;
  state.counters["lost_tracks"] = score.lost_tracks;
}

void BM_TrackerLampTracker(benchmark::State& state)
{
  const Detected& d = detected(static_cast<int>(state.range(0)));
  LampTracker tr;
  tr.setImageSize(d.seq.camera.width, d.seq.camera.height);
  tr.reserve(64);
  runTracker(
      state, d,
      [&](size_t i, std::vector<LampDetection>& lamps, std::vector<TrackEvent>& ev) { tr.update(lamps, i / 15.0, &ev); },
      [&] { tr.reset(); });
}

void BM_TrackerVispDot2(benchmark::State& state)
{
  const Detected& d = detected(static_cast<int>(state.range(0)));
  VispDotTracker tr;
  tr.setCamera(d.seq.camera);
  tr.setImageSize(d.seq.camera.width, d.seq.camera.height);
  tr.reserve(64);
  const int w = d.seq.camera.width, h = d.seq.camera.height;
  runTracker(
      state, d,
      [&](size_t i, std::vector<LampDetection>& lamps, std::vector<TrackEvent>& ev) {
        tr.update(GrayView{ d.seq.frames[i].data(), w, h, static_cast<size_t>(w) }, d.threshold[i], lamps, i / 15.0,
                  &ev);
      },
      [&] { tr.reset(); });
}

}  // namespace

BENCHMARK(BM_TrackerLampTracker)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TrackerVispDot2)->Arg(352)->Arg(640)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
