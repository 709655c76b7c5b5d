#pragma once
//! @file lamp_pipeline.h
//! @brief The per-frame vision path, ROS-free: a luminance view of the frame in any accepted
//! encoding (read in place when it is packed mono8, converted once otherwise), the lamp detector,
//! the lamp tracker, and the known lamp shapes in pixels that partial-lamp recovery needs. The
//! vision nodelet, the offline pipeline and detect_lamps all run frames through this class.
//!
//! Lamp shapes: with the map's lamp sizes (setMapLampSizes) the shapes follow the camera's height
//! above the floor, given per frame (tf in the nodelet, at the image time or else the latest: a
//! rigid mount; the camera mount offline): distance = lamp plane height - camera height. Without
//! a map the fallback size and distance are used (setFallbackShape). A shape in pixels is
//! length / distance * f with f the mean rectified focal length (pinhole); the map's other lamp
//! sizes are scaled likewise.
//!
//! Expected lamp size (the detector's area bounds and shape tests, ExpectedLampSize): the lamp
//! sizes that are known (the map's, or the fallback size when it is marked known) at the distance
//! that is known (map plane height - camera height, or the fallback distance), each unknown one
//! replaced by its plausible range (PlausibleLamps), all through the rectified focal length of
//! camera_info: area = length * width * fx * fy / distance^2.

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "ceiling_lamp_nav/vision/lamp_tracker.h"
#include "ceiling_lamp_nav/vision/visp_dot_tracker.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief One frame as it arrives: pixels in `format`, rows `step` bytes apart.
struct FrameView
{
  PixelFormat format = PixelFormat::Mono8;
  const uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::size_t step = 0;
};

//! @brief Lamps and distances any ceiling may have, for what is not known (m; aspect = length /
//! width). The defaults take fluorescent and LED fittings from a 0.3 m strip to a 1.5 m tube,
//! 0.1-0.6 m wide, 1.5-4 m above the camera; square fittings (aspect below 1.5) look like
//! skylights and need their size given (map or fallback size).
struct PlausibleLamps
{
  double length_min = 0.3, length_max = 1.5;
  double width_min = 0.1, width_max = 0.6;
  double aspect_min = 1.5;
  double distance_min = 1.5, distance_max = 4.0;
};

//! @brief The expected whole-lamp size in the rectified image of `camera` for lamps of `sizes`
//! (length, width; m; empty = unknown: `plausible`) at a camera-to-lamp distance in
//! [distance_min, distance_max] (m).
ExpectedLampSize expectedLampSize(const CameraModel& camera, const std::vector<std::pair<double, double>>& sizes,
                                  double distance_min, double distance_max, const PlausibleLamps& plausible);

//! @brief Which tracker gives the lamps their track ids (doc/vision.md, "Tracking back ends").
enum class TrackerBackend : uint8_t
{
  LampTracker = 0,  //!< nearest neighbour on the detections (default)
  VispDot2 = 1,     //!< one ViSP vpDot2 per lamp on the raw frame (VispDotTracker)
};
//! @brief "lamp_tracker" | "visp_dot2".
const char* toString(TrackerBackend backend);
//! @brief The backend named `name`; nullopt when it is none of toString()'s names.
std::optional<TrackerBackend> parseTrackerBackend(const std::string& name);

//! @brief What one process() call did, for diagnostics.
struct PipelineFrameStats
{
  bool in_place = false;            //!< the detector read the frame's own pixels (no conversion)
  std::size_t tracks_started = 0;   //!< lamps that appeared
  std::size_t tracks_ended = 0;     //!< lamps that disappeared
  bool recovery_on = false;         //!< a lamp shape was known (partial lamps can be completed)
  bool error_map = false;           //!< measured through a grid error map (lamps in its ideal frame)
};

class LampPipeline
{
public:
  LampPipeline();

  void setDetectorParams(const LampDetectorParams& params) { detector_.setParams(params); }
  //! @brief Prepares the detector for `camera` ahead of the first frame (process() does it per
  //! frame, rebuilding tables only when the model changes). @throws std::invalid_argument.
  void setCamera(const CameraModel& camera) { detector_.setCamera(camera); }
  void setTrackerParams(const LampTrackerParams& params);
  //! @brief The tracker process() uses from the next frame on (a change restarts the tracks).
  void setTrackerBackend(TrackerBackend backend);
  TrackerBackend trackerBackend() const { return backend_; }
  //! @brief vpDot2 settings of the ViSP back end (kept for when it is selected).
  void setVispDotParams(const VispDotParams& params);
  //! @brief Motion of the rectified image from the previous processed frame to the next one
  //! (odometry, image_motion.h), consumed by the next process() by whichever tracker back end is
  //! in use; without one the tracker extrapolates each track's image velocity.
  void setTrackerPrediction(const Eigen::Isometry2d& prev_to_current);
  //! @brief Lamp sizes (length, width; m) of the map, the most common first, and the height (m)
  //! of the most common lamp plane above the floor. Empty `sizes`: back to the fallback shape.
  void setMapLampSizes(const std::vector<std::pair<double, double>>& sizes, double plane_height);
  //! @brief Lamp size (m) and camera-to-lamp distance (m) used without map sizes; a size or
  //! distance <= 0 turns recovery off. `size_known`: the size also narrows the detector's
  //! expected lamp size (else the plausible sizes do; a distance > 0 always does).
  void setFallbackShape(double length, double width, double distance, bool size_known);
  //! @brief Same; the size counts as known when the distance is given too (a configured
  //! default size alone is no knowledge of this ceiling).
  void setFallbackShape(double length, double width, double distance)
  {
    setFallbackShape(length, width, distance, distance > 0.0);
  }
  //! @brief Grid error maps (paper's E), at most one per image size. A frame whose size matches
  //! a map is measured through it instead of its camera model (E takes precedence over
  //! camera_info): lamps are then in the pixel frame of the map's ideal intrinsics, and the lamp
  //! shapes and expected sizes use those. Tables are built once per map. Empty: camera models
  //! only. @throws std::invalid_argument naming the map (index, size) and what is wrong.
  void setErrorMaps(const std::vector<ErrorMap>& maps);
  //! @brief The map for frames of this size, null when none.
  const ErrorMap* errorMapFor(int width, int height) const;
  //! @brief The camera of the pixel frame the last frame's lamps are in: its camera model, or
  //! the error map's ideal camera (LampDetector::camera()).
  const CameraModel& pixelFrame() const { return detector_.camera(); }
  //! @brief Ranges for what is not known (detector bounds).
  void setPlausibleLamps(const PlausibleLamps& plausible) { plausible_ = plausible; }
  //! @brief The expected lamp size process() gives the detector for `camera`.
  ExpectedLampSize expectedFor(const CameraModel& camera, std::optional<double> camera_height) const;
  bool shapeFromMap() const { return !map_sizes_.empty(); }

  //! @brief Detects and tracks the lamps of one frame. `camera` describes this frame (its size
  //! must equal the frame's unless an error map of the frame's size is set, which then takes
  //! precedence; throws std::invalid_argument otherwise, or what the detector throws);
  //! `stamp` (s) orders the frames (time going back restarts the tracks, as does a new size);
  //! `camera_height` (m above the floor) is needed with map sizes: without it no lamp shape is
  //! known for this frame. The result stays valid until the next call.
  const std::vector<LampDetection>& process(const FrameView& frame, const CameraModel& camera, double stamp,
                                            std::optional<double> camera_height);

  //! @brief The lamp shapes in pixels for `camera` (empty: recovery off), as process() sets them.
  std::vector<LampShape> shapesFor(const CameraModel& camera, std::optional<double> camera_height) const;

  const std::vector<LampDetection>& lamps() const { return lamps_; }
  const PipelineFrameStats& lastFrame() const { return frame_stats_; }
  //! @brief The appear / disappear events of the last process() call.
  const std::vector<TrackEvent>& lastEvents() const { return events_; }
  //! @brief The luminance the detector read in the last process() call (the frame itself or the
  //! converted copy); valid until the next call.
  const GrayView& lastView() const { return view_; }
  const std::vector<LampShape>& currentShapes() const { return shapes_; }
  const LampDetector& detector() const { return detector_; }
  //! @brief The default back end (no tracks while visp_dot2 is in use: see tracks()).
  const LampTracker& tracker() const { return tracker_; }
  //! @brief The ViSP back end (null unless setTrackerBackend(VispDot2) was called).
  const VispDotTracker* vispTracker() const { return visp_.get(); }
  //! @brief The tracks of the back end in use.
  const std::vector<LampTrack>& tracks() const;

private:
  void computeShapes(const CameraModel& camera, std::optional<double> camera_height, std::vector<LampShape>& out) const;
  void track(const std::shared_ptr<const ErrorMap>* map, const CameraModel& frame_camera, double stamp);

  LampDetector detector_;
  std::vector<std::shared_ptr<const ErrorMap>> error_maps_;  //!< one per image size
  LampTracker tracker_;
  TrackerBackend backend_ = TrackerBackend::LampTracker;
  std::unique_ptr<VispDotTracker> visp_;  //!< made by setTrackerBackend(VispDot2)
  VispDotParams visp_params_;
  std::vector<LampDetection> lamps_;
  std::vector<TrackEvent> events_;
  std::vector<uint8_t> luma_;
  GrayView view_;
  PipelineFrameStats frame_stats_;

  std::vector<std::pair<double, double>> map_sizes_;  //!< (m), most common first
  double plane_height_ = 0.0;                         //!< (m)
  double fallback_length_ = 0.0, fallback_width_ = 0.0, fallback_distance_ = 0.0;  //!< (m)
  std::vector<std::pair<double, double>> fallback_sizes_;  //!< the fallback size when known (m)
  PlausibleLamps plausible_;
  std::vector<LampShape> shapes_, scratch_shapes_;
  bool shapes_set_ = false;
  int tracker_width_ = -1, tracker_height_ = -1;
  double last_stamp_ = -1e300;
};

}  // namespace ceiling_lamp_nav
