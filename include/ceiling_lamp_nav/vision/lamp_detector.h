#pragma once
//! @file lamp_detector.h
//! @brief The paper's lamp recognition chain (section III-B) on one luminance frame, ROS-free.
//! Owner: vision core. The ROS layer (VisionRos) and detect_lamps use exactly this API; it may be
//! extended, not renamed.

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/vision/camera_model.h"
#include "ceiling_lamp_nav/vision/error_map.h"
#include "ceiling_lamp_nav/vision/lamp_detection.h"

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Tunables of the recognition chain.
//!
//! Area bounds come from the expected lamp size in pixels (setExpectedLampSize: the lamp sizes
//! and distances that are known, or the plausible ranges, times the focal length) when one is
//! set and area_from_geometry is on: a component is measured when its rectified area lies within
//! [min_area_factor x the smallest, max_area_factor x the largest] expected whole-lamp area, and
//! a whole lamp must then pass the shape tests (aspect ratio, fill). Otherwise the paper's pixel
//! counts apply: min_area, max_area and recovery_min_area are given for a reference image width
//! (paper: 352 px) and scaled by (width / reference_width)^2 for other resolutions.
struct LampDetectorParams
{
  int threshold = 160;              //!< fixed luminance threshold (grey level, 0..255)
  bool adaptive_threshold = true;   //!< threshold = background + adaptive_offset, clamped to [min,max]
  double adaptive_offset = 70.0;    //!< (grey levels) above the measured background
  int adaptive_min = 60;            //!< (grey level)
  int adaptive_max = 230;           //!< (grey level)
  double reference_width = 352.0;   //!< (px) image width the areas below are given for
  double min_area = 3500.0;         //!< (px at reference width) smaller components are reflections
  double max_area = 40000.0;        //!< (px at reference width) larger components are not lamps
  double recovery_min_area = 4000.0;  //!< (px at reference width) partial lamps above this are recovered
  int morphology_radius = 1;        //!< (px) erosion then dilation radius (0 = off)
  double border_margin = 1.0;       //!< (px) a component this close to the border/valid edge is partial
  //! Bounds from the expected lamp size when one is set; false = the paper's pixel counts above.
  bool area_from_geometry = true;
  //! Smallest component, as a fraction of the smallest expected whole-lamp area (rectified px;
  //! paper: 3500 of about 6300 px): a whole one this small is no lamp, and a partial lamp
  //! showing less cannot be completed while its visible centroid lies up to half a lamp off
  //! (its centre may be out of view): reporting it only adds ambiguity.
  double min_area_factor = 0.55;
  //! Largest component, as a multiple of the largest expected whole-lamp area (a bright halo
  //! grows the thresholded blob beyond the tube).
  double max_area_factor = 2.5;
  //! A partial lamp is recovered when its visible area (rectified px) is at least this fraction
  //! of its known area (paper: 4000 of about 6300 px, 0.63; lower, since the known-rectangle fit
  //! stays accurate down to about half a lamp).
  double recovery_area_fraction = 0.5;
  //! A whole lamp's length / width must lie within [min_aspect / tol, max_aspect * tol].
  double aspect_tolerance = 1.3;
  //! (px) Slack on a whole lamp's sides in the aspect test and the size check of its
  //! reliability: soft diffuser edges and blur move each side by a pixel or so whatever the
  //! lamp's size, which on a thin lamp a few px wide changes its aspect and width a lot.
  double edge_slack = 2.0;
  //! Two too-small components close together whose union has a lamp's area and shape are
  //! measured as one lamp (two tubes with a dim gap between them); only with the expected size.
  bool pair_tubes = true;
  //! A whole lamp's area (of the rectangle with its second moments) over the box of its outline
  //! along its own axes: 1 for a rectangle, 0.75 for an ellipse; blobs are no lamps.
  double min_fill = 0.88;
};

//! @brief Expected whole-lamp size in the rectified image (px), from the lamp sizes and the
//! camera-to-lamp distances that are known, or their plausible ranges (LampPipeline).
struct ExpectedLampSize
{
  double min_area = 0.0;    //!< (px^2) smallest lamp at the largest distance
  double max_area = 0.0;    //!< (px^2) largest lamp at the smallest distance
  double min_aspect = 1.0;  //!< length / width, smallest
  double max_aspect = 0.0;  //!< length / width, largest (0: no aspect test)
  double max_length = 0.0;  //!< (px) longest side at the smallest distance (0: no test)
  double max_width = 0.0;   //!< (px) widest short side at the smallest distance (0: no test)
};

//! @brief Known lamp rectangle in the rectified image (needed for partial-lamp recovery).
struct LampShape
{
  double length_px = 0.0;  //!< long side (px, rectified)
  double width_px = 0.0;   //!< short side (px, rectified)
};

//! @brief What happened in the last detect() call (for diagnostics).
struct DetectorStats
{
  int threshold_used = 0;     //!< grey level
  double background = 0.0;    //!< measured background brightness (grey level)
  int components = 0;         //!< connected components above threshold
  int rejected_small = 0;     //!< below min_area (reflections)
  int rejected_large = 0;     //!< above max_area
  int rejected_shape = 0;     //!< failed the shape tests (aspect ratio, fill, visible part too wide)
  int rejected_duplicate = 0; //!< a second measurement of a lamp already reported
  int lamps = 0;              //!< lamps reported
  int partial = 0;            //!< of which partial
  int recovered = 0;          //!< of which recovered
};

class LampDetectorImpl;

//! @brief The threshold detect() uses on `image`: params.threshold, or (adaptive) the median of a
//! sparse grid of ~2000 samples (the ceiling; lamps cover far less than half a frame) plus
//! params.adaptive_offset, clamped. `background` receives that median (grey level) when given.
//! Uses `histogram` (256 bins) as scratch so that it allocates nothing.
int chooseThreshold(const GrayView& image, const LampDetectorParams& params, uint32_t* histogram,
                    double* background = nullptr);

//! @brief Detects lamps in luminance frames of one camera. Tables (undistortion, valid region)
//! are built in setCamera() only when the model changes; detect() allocates nothing once warm.
class LampDetector
{
public:
  LampDetector();
  ~LampDetector();
  LampDetector(const LampDetector&) = delete;
  LampDetector& operator=(const LampDetector&) = delete;

  void setParams(const LampDetectorParams& params);
  const LampDetectorParams& params() const;

  //! @brief Sets the camera; rebuilds tables only when `camera` differs from the current one.
  //! Throws std::invalid_argument with the reason when camera.validate() fails.
  void setCamera(const CameraModel& camera);
  bool hasCamera() const;
  //! @brief The camera of the pixel frame lamps are measured in: the one given to setCamera(),
  //! or the error map's ideal camera (ErrorMap::idealCamera) after setErrorMap().
  const CameraModel& camera() const;
  //! @brief Measures through the grid error map E instead of a plumb_bob camera: the lens tables
  //! are built from E (same per-frame cost) and lamps come out in the pixel frame of the map's
  //! ideal intrinsics; camera() becomes map->idealCamera(). Tables are rebuilt only when a
  //! different map object is given (compared by address: keep one shared_ptr per map).
  //! setCamera() afterwards goes back to the plumb_bob camera. @throws std::invalid_argument
  //! with the reason when the map is null or map->validate() fails.
  void setErrorMap(const std::shared_ptr<const ErrorMap>& map);
  //! @brief The error map in use, null when the lens is setCamera()'s camera.
  const ErrorMap* errorMap() const;

  //! @brief Known lamp rectangle for partial-lamp recovery; nullopt disables recovery.
  void setLampShape(const std::optional<LampShape>& shape);
  //! @brief Several known lamp rectangles (a map with lamps of different sizes), most common
  //! first; empty disables recovery. A full lamp's reliability is judged against the nearest
  //! size; a partial lamp is recovered with the size that fits its visible sides, and left
  //! unrecovered when two sizes fit equally well with different centres.
  void setLampShapes(const std::vector<LampShape>& shapes);
  //! @brief Expected whole-lamp size for the area bounds and shape tests (see
  //! LampDetectorParams); nullopt: the paper's pixel counts.
  void setExpectedLampSize(const std::optional<ExpectedLampSize>& expected);
  const std::optional<ExpectedLampSize>& expectedLampSize() const;

  //! @brief Lamps in `image` (its size must equal the camera's). `lamps` is cleared and filled;
  //! its capacity is reused across calls. u, v are the geometric centre of the lamp rectangle
  //! (area-weighted region moments in the rectified frame with sub-pixel edge coverage), not the
  //! luminance-weighted eq. 6 CoG, which is in cog_u, cog_v. Throws std::logic_error without a
  //! camera and std::invalid_argument when the size or step does not fit the camera (callers
  //! check first; nothing is read out of bounds).
  void detect(const GrayView& image, std::vector<LampDetection>& lamps);
  const DetectorStats& lastStats() const;

  //! @brief Rectified (undistorted) image of `image` into out (camera size, rows `out_step`
  //! apart), with tables built once (debug image).
  void rectify(const GrayView& image, uint8_t* out, size_t out_step) const;

private:
  std::unique_ptr<LampDetectorImpl> impl_;
};

}  // namespace ceiling_lamp_nav
