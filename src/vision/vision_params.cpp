#include "ceiling_lamp_nav/vision/vision_params.h"

#include <algorithm>

namespace ceiling_lamp_nav
{

namespace
{
using C = VisionNodeParams;

//! A detector tunable of cfg/Vision.cfg: live-tunable, clamped into its range.
ParamSpec live(const char* name, const char* unit, const char* meaning, ParamRange range = ParamRange::any())
{
  ParamSpec s = paramSpec(name, unit, meaning, range);
  s.clamp = true;
  s.dynamic = true;
  return s;
}

ParamSpec rosOnly(ParamSpec s)
{
  s.ros_only = true;
  return s;
}

ParamTable<C> makeTable()
{
  ParamTable<C> t;
  t.section("Input")
      .add(rosOnly([] {
             ParamSpec s = paramSpec("queue_size", "messages", "image and camera_info queue and exact-stamp matching window; raise it for bag replay at high rates", ParamRange::atLeast(1));
             s.clamp = true;
             return s;
           }()),
           [](C& c) -> int& { return c.queue_size; })
      .add(rosOnly(paramSpec("test_processing_delay", "s", "test only: extra time spent on every frame, standing in for a slow computer (0 = none); frames that arrive meanwhile are superseded, dropped and counted", ParamRange::closed(0.0, 10.0))),
           [](C& c) -> double& { return c.test_processing_delay; });
  t.section("Lamp detector (live-tunable: dynamic_reconfigure, cfg/Vision.cfg)")
      .add(live("threshold", "grey level", "fixed luminance threshold, used when adaptive_threshold is false", ParamRange::closed(1, 255)),
           [](C& c) -> int& { return c.detector.threshold; })
      .add(live("adaptive_threshold", "bool", "threshold = background + adaptive_offset"),
           [](C& c) -> bool& { return c.detector.adaptive_threshold; })
      .add(live("adaptive_offset", "grey levels", "above the measured background brightness", ParamRange::closed(0.0, 255.0)),
           [](C& c) -> double& { return c.detector.adaptive_offset; })
      .add(live("adaptive_min", "grey level", "lowest adaptive threshold", ParamRange::closed(1, 255)),
           [](C& c) -> int& { return c.detector.adaptive_min; })
      .add(live("adaptive_max", "grey level", "highest adaptive threshold", ParamRange::closed(1, 255)),
           [](C& c) -> int& { return c.detector.adaptive_max; })
      .add(live("reference_width", "px", "image width the areas below are given for; they scale with (width / reference_width)^2", ParamRange::closed(16.0, 4096.0)),
           [](C& c) -> double& { return c.detector.reference_width; })
      .add(live("min_area", "px at reference width", "smaller bright components are reflections (paper: lamps ~6300 px at 352x288)", ParamRange::closed(0.0, 1.0e6)),
           [](C& c) -> double& { return c.detector.min_area; })
      .add(live("max_area", "px at reference width", "larger ones are not lamps", ParamRange::closed(0.0, 1.0e7)),
           [](C& c) -> double& { return c.detector.max_area; })
      .add(live("recovery_min_area", "px at reference width", "a partial lamp with more visible pixels is completed from the known lamp shape", ParamRange::closed(0.0, 1.0e6)),
           [](C& c) -> double& { return c.detector.recovery_min_area; })
      .add(live("morphology_radius", "px", "erosion then dilation radius; 0 = off", ParamRange::closed(0, 5)),
           [](C& c) -> int& { return c.detector.morphology_radius; })
      .add(live("border_margin", "px", "a component this close to the image border or the edge of the valid undistorted region is partial", ParamRange::closed(0.0, 20.0)),
           [](C& c) -> double& { return c.detector.border_margin; })
      .add(live("area_from_geometry", "bool", "area bounds and shape tests from the expected lamp size (lamp sizes, distance, focal length); false = the pixel counts min_area .. recovery_min_area"),
           [](C& c) -> bool& { return c.detector.area_from_geometry; })
      .add(live("min_area_factor", "fraction", "smallest component, of the smallest expected lamp area (rectified px)", ParamRange::closed(0.0, 1.0)),
           [](C& c) -> double& { return c.detector.min_area_factor; })
      .add(live("max_area_factor", "factor", "largest component, times the largest expected lamp area (a halo grows the blob)", ParamRange::closed(1.0, 100.0)),
           [](C& c) -> double& { return c.detector.max_area_factor; })
      .add(live("recovery_area_fraction", "fraction", "a partial lamp showing at least this fraction of its known area is completed from the known shape", ParamRange::closed(0.0, 1.0)),
           [](C& c) -> double& { return c.detector.recovery_area_fraction; })
      .add(live("aspect_tolerance", "factor", "a whole lamp's length/width must be within the expected aspect range widened by this factor", ParamRange::closed(1.0, 10.0)),
           [](C& c) -> double& { return c.detector.aspect_tolerance; })
      .add(live("min_fill", "fraction", "a whole lamp's area over the box of its outline (1 = rectangle, 0.75 = ellipse)", ParamRange::closed(0.0, 1.0)),
           [](C& c) -> double& { return c.detector.min_fill; })
      .add(live("edge_slack", "px", "slack on a whole lamp's sides in the aspect test and the size check of its reliability (soft diffuser edges and blur move each side by a pixel or so, a lot on a thin lamp)", ParamRange::closed(0.0, 10.0)),
           [](C& c) -> double& { return c.detector.edge_slack; })
      .add(live("pair_tubes", "bool", "two too-small components within half a lamp width whose union has a lamp's area and shape are one lamp (two tubes with a dim gap); cut pairs only when recovered"),
           [](C& c) -> bool& { return c.detector.pair_tubes; });
  t.section("Lens: grid error map (paper's E, calibrate_grid)")
      .add(rosOnly(paramSpec("error_map_url", "URL or list of URLs", "error map file(s) written by calibrate_grid (file://, package:// or a path), one per resolution: a frame of a map's size is measured through E instead of camera_info's distortion and its LampArray carries the map's ideal intrinsics (`intrinsics`); empty = camera_info only. A map that cannot be read stops the nodelet")),
           [](C& c) -> std::string& { return c.error_map_url; });
  t.section("Plausible lamps (detector bounds for what is not known)")
      .add(paramSpec("plausible_lamp_length_min", "m", "shortest lamp when no size is known", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.plausible.length_min; })
      .add(paramSpec("plausible_lamp_length_max", "m", "longest lamp when no size is known", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.plausible.length_max; })
      .add(paramSpec("plausible_lamp_width_min", "m", "narrowest lamp when no size is known", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.plausible.width_min; })
      .add(paramSpec("plausible_lamp_width_max", "m", "widest lamp when no size is known", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.plausible.width_max; })
      .add(paramSpec("plausible_lamp_aspect_min", "ratio", "smallest length/width when no size is known (squarer blobs look like skylights)", ParamRange::atLeast(1.0)),
           [](C& c) -> double& { return c.plausible.aspect_min; })
      .add(paramSpec("plausible_distance_min", "m", "nearest lamp plane above the camera when the distance is not known", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.plausible.distance_min; })
      .add(paramSpec("plausible_distance_max", "m", "farthest lamp plane above the camera when the distance is not known", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.plausible.distance_max; });
  t.section("Known lamp shape (partial-lamp recovery)")
      .add(paramSpec("lamp_length", "m", "long side of the lamps without a map; <= 0 disables recovery"),
           [](C& c) -> double& { return c.lamp_length; })
      .add(paramSpec("lamp_width", "m", "short side of the lamps without a map"), [](C& c) -> double& { return c.lamp_width; })
      .add(paramSpec("lamp_distance", "m", "camera to lamp plane without a map (0 = unknown: partial lamps flagged but not recovered)"),
           [](C& c) -> double& { return c.lamp_distance; })
      .add(rosOnly(paramSpec("map_file", "path", "when set, lamp sizes and heights come from this map and the camera height from tf base_frame -> the image's frame_id (at the image time, else the latest: a rigid mount)")),
           [](C& c) -> std::string& { return c.map_file; })
      .add(rosOnly(paramSpec("base_frame", "frame", "robot frame (on the floor) for the camera height")),
           [](C& c) -> std::string& { return c.base_frame; })
      .add(rosOnly(paramSpec("odom_frame", "frame", "odometry frame: tf odom_frame -> base_frame at the previous and current image stamps predicts the tracker's image motion (doc/vision.md); \"\" or no tf: image-velocity extrapolation")),
           [](C& c) -> std::string& { return c.odom_frame; });
  t.section("Lamp tracker (track_id in vision/lamps)")
      .add(paramSpec("tracker_gate_px", "px", "max distance between a track's prediction and a detection for them to be the same lamp", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.tracker.gate_px; })
      .add(paramSpec("tracker_partial_gate_px", "px", "same for partial, unrecovered lamps", ParamRange::above(0.0)),
           [](C& c) -> double& { return c.tracker.partial_gate_px; })
      .add(paramSpec("tracker_max_coast_frames", "frames", "a track survives this many frames unseen", ParamRange::atLeast(0)),
           [](C& c) -> int& { return c.tracker.max_coast_frames; });
  ParamSpec backend = paramSpec("tracker_backend", "", "lamp_tracker: nearest neighbour on the detections; visp_dot2: one ViSP vpDot2 per lamp on the raw image, seeded by the detector (doc/vision.md, Tracking back ends)");
  backend.choices = { "lamp_tracker", "visp_dot2" };
  t.addChoice(backend, [](const C& c) { return std::string(toString(c.tracker_backend)); },
              [](C& c, const std::string& s) { c.tracker_backend = parseTrackerBackend(s).value_or(c.tracker_backend); });
  t.section("Diagnostics and test hooks")
      .add(rosOnly([] {
             ParamSpec s = paramSpec("diagnostic_period", "s", "period of the /diagnostics status", ParamRange::atLeast(0.1));
             s.clamp = true;
             return s;
           }()),
           [](C& c) -> double& { return c.diagnostic_period; })
      .add(rosOnly(paramSpec("expected_rate_min", "Hz", "frame rate below this is a diagnostics warning", ParamRange::atLeast(0.0))),
           [](C& c) -> double& { return c.expected_rate_min; })
      .add(rosOnly(paramSpec("expected_rate_max", "Hz", "frame rate above this is a diagnostics warning", ParamRange::atLeast(0.0))),
           [](C& c) -> double& { return c.expected_rate_max; })
      .add(rosOnly(paramSpec("debug_report_image_address", "bool", "publish vision/frame_address (stamp, message and pixel addresses, read in place) for the zero-copy rostest; leave off in production")),
           [](C& c) -> bool& { return c.debug_report_image_address; });
  return t;
}
}  // namespace

const ParamTable<VisionNodeParams>& visionParamTable()
{
  static const ParamTable<VisionNodeParams> table = makeTable();
  return table;
}

LampDetectorParams orderedDetectorParams(LampDetectorParams p)
{
  p.adaptive_max = std::max(p.adaptive_min, p.adaptive_max);
  p.max_area = std::max(p.min_area, p.max_area);
  return p;
}

VisionNodeParams loadVisionParams(const std::string& path, YamlProblems& problems)
{
  VisionNodeParams p = visionParamTable().loadFile(path, problems);
  p.detector = orderedDetectorParams(p.detector);
  return p;
}

void configurePipeline(const VisionNodeParams& p, LampPipeline& pipeline)
{
  pipeline.setDetectorParams(p.detector);
  pipeline.setTrackerParams(p.tracker);
  pipeline.setTrackerBackend(p.tracker_backend);
  pipeline.setPlausibleLamps(p.plausible);
  pipeline.setFallbackShape(p.lamp_length, p.lamp_width, p.lamp_distance);
}

}  // namespace ceiling_lamp_nav
