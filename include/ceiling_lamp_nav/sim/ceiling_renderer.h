#pragma once
//! @file ceiling_renderer.h
//! @brief Renders what an upward-looking webcam sees of a ceiling with rectangular lamps
//! (ROS-free). Used by the simulator and by the vision tests, whose truth comes from
//! projectLamp(). World frame: z up, lamps and ceiling are horizontal planes at their z.
//!
//! Camera optical frame (REP-103 `_optical`): z along the viewing direction, x toward image right
//! (+u), y toward image down (+v). For a robot looking straight up (upwardCameraPose()) the optical
//! axes are: z = world up, x = robot left, y = robot backward. The image therefore shows the robot's
//! forward direction at the top and its left on the right: a true (not mirrored) view from below,
//! as a person lying on the robot with the head forward would see the ceiling.
//!
//! Radiometry: a scene radiance L (1 = a normal lamp tube, the ceiling is its albedo) becomes, at a
//! pixel with vignetting gain V, grey = 128 + brightness + contrast * (exposure * kGreyPerRadiance
//! * V * L - 128) + noise, rounded and clipped to 0..255. With the defaults a tube (280) saturates,
//! louvre bars (0.78 of the tube, 218) do not, and the ceiling (0.25, 70) is dark grey.

#include "ceiling_lamp_nav/vision/camera_model.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <vector>

namespace ceiling_lamp_nav
{

//! @brief Grey levels produced by radiance 1 at exposure 1, contrast 1, no vignetting.
constexpr double kGreyPerRadiance = 280.0;

//! @brief A rectangular lamp (or any bright rectangle) on the ceiling, world frame.
struct CeilingLamp
{
  double x = 0.0, y = 0.0, z = 2.9;  //!< centre (m)
  double yaw = 0.0;                  //!< long axis (rad)
  double length = 1.2, width = 0.3;  //!< (m)
  double radiance = 1.0;             //!< relative brightness (1 = a normal tube, 0 = switched off)
  int louvre_bars = 6;               //!< dark bars across the tube (0 = none)
  bool halo = true;                  //!< glare around the lamp
  //! @brief Radiance of a louvre bar relative to the tube (0..1). 0.78 keeps bars above any
  //! threshold up to ~70 % of the way from background to tube, so a lamp never splits at a mid
  //! threshold, yet the bars are visible in unsaturated frames.
  double louvre_level = 0.78;
  //! @brief Width of one louvre bar as a fraction of the bar spacing length/(bars+1) (0..1).
  double louvre_bar_fraction = 0.18;
  //! @brief Depth of an irregular flicker (a failing tube): 0 = steady, 1 = may drop to dark.
  //! The radiance multiplier is 1 - flicker * h, with h in [0, 1] drawn from a hash of the lamp's
  //! position and the time slot floor(time * flicker_rate): deterministic, no state.
  double flicker = 0.0;
  double flicker_rate = 8.0;  //!< flicker changes per second (Hz)
  //! @brief 1 = one tube filling the rectangle; 2 = two parallel tubes along the long axis with a
  //! gap of `tube_gap` x width between them, lit at `gap_level` of the tube (the reflector).
  int tubes = 1;
  double tube_gap = 0.3;   //!< (fraction of the width) gap between two tubes
  double gap_level = 0.35; //!< radiance of the gap relative to the tube (0..1)
  //! @brief Diffuser edge (m): the radiance ramps from the ceiling's albedo at the outline to the
  //! tube's at this distance inside it (0 = a sharp edge).
  double soft_edge = 0.0;
};

//! @brief Radiance of `lamp` at `time` (s), flicker included (what render() uses).
double lampRadianceAt(const CeilingLamp& lamp, double time);

//! @brief An exit sign (0.36 x 0.15 m light box, no louvre): a bright non-lamp for `extras`.
CeilingLamp exitSign(double x, double y, double z, double yaw);
//! @brief A skylight (`length` x `width` m, brighter than a tube, no louvre) for `extras`.
CeilingLamp skylight(double x, double y, double z, double yaw, double length, double width);

//! @brief Ceiling appearance: tiles with seams, the plane lamps are mounted in.
struct CeilingScene
{
  std::vector<CeilingLamp> lamps;    //!< lamps of the map (radiance 0 when out of order)
  std::vector<CeilingLamp> extras;   //!< bright things that are not map lamps (skylights, exit signs)
  double ceiling_z = 2.9;            //!< (m)
  double tile_size = 0.6;            //!< (m), 0 = untextured
  double ceiling_albedo = 0.25;      //!< relative brightness of the ceiling under room light
  double seam_darkening = 0.3;       //!< relative darkening on tile seams
  double seam_width = 0.012;         //!< width of a tile seam (m)
  double texture_variation = 0.04;   //!< relative albedo variation between tiles and inside a tile (0 = flat)
};

//! @brief Camera and sensor effects.
struct RenderOptions
{
  double exposure = 1.0;       //!< relative exposure (scales radiance before the response curve)
  double brightness = 0.0;     //!< added offset in grey levels (a webcam's brightness control)
  double contrast = 1.0;       //!< gain around mid-grey (a webcam's contrast control)
  double vignetting = 0.35;    //!< relative fall-off at the image corner (cos^4-like)
  double halo_strength = 0.25; //!< relative glare brightness around lamps (times the lamp's radiance)
  double halo_radius = 0.12;   //!< glare extent on the ceiling (m)
  double noise_sigma = 2.5;    //!< sensor noise (grey levels), signal-independent part
  //! @brief Signal-dependent (shot) noise: the noise variance grows by this many grey levels^2 per
  //! grey level of signal (0 = off; ~0.05 for a small webcam sensor).
  double shot_noise = 0.0;
  double time = 0.0;           //!< capture time (s); drives lamp flicker only
  //! @brief Image-plane displacement during the exposure (px). The exposure is centred on the
  //! pose's instant: sub-exposures span -motion_blur_px/2 .. +motion_blur_px/2, so truth is unbiased.
  Eigen::Vector2d motion_blur_px{ 0.0, 0.0 };
  int supersample = 3;         //!< sub-samples per pixel side (box filter; anti-aliasing of edges), 1..8
};

//! @brief Ground truth of one lamp in one image.
struct LampTruth
{
  double u = 0.0, v = 0.0;  //!< centre of the rectangle in rectified pixels (P frame)
  double theta = 0.0;       //!< long axis in the rectified frame, (-pi/2, pi/2], from +u toward +v
  bool in_view = false;     //!< centre projects inside the raw image (and is in front of the camera)
  //! @brief The whole rectangle outline (corners and points along every edge, since barrel
  //! distortion bends edges outward) projects into the raw image with a 1.5 px margin.
  bool fully_visible = false;
  double length_px = 0.0, width_px = 0.0;  //!< side lengths in rectified pixels (through the centre)
  double raw_u = 0.0, raw_v = 0.0;         //!< centre projected into the raw (distorted) image (px)
};

//! @brief Renders mono8 frames of a ceiling for one camera model.
//!
//! The undistorted ray of every raw sub-sample is computed once (CameraModel::rawToNormalized) in
//! the constructor, along with per-pixel vignetting and each pixel's footprint (the mean of its
//! rays and how far they spread); render() only intersects those rays with the lamp and ceiling
//! planes and allocates nothing (unless `supersample` changes, which rebuilds the rays, or a frame
//! shows more lamps than any frame before).
//!
//! For an upright camera (optical axis vertical: a level robot) render() decides most pixels
//! from their footprint alone: a pixel whose sub-samples all fall on one tile off the seams, or
//! all on one spot of a lamp's tube, gets the value the sub-samples would give, computed with the
//! same float operations, and only pixels on lamp edges, halos, louvre-bar edges and seams are
//! sampled. The decisions are conservative, so frames are identical to renderReference()'s (the
//! renderer before that fast path, which also serves tilted cameras).
class CeilingRenderer
{
public:
  //! @brief Throws std::invalid_argument when the camera model is unusable (CameraModel::validate).
  //! @param supersample sub-samples per pixel side the rays are built for (RenderOptions default 3).
  explicit CeilingRenderer(const CameraModel& camera, int supersample = 3);
  //! @brief Renders into `out` (width x height bytes, rows `step` apart). `world_T_camera` is the
  //! pose of the camera optical frame (z along the viewing direction, toward the ceiling).
  //! Rays that do not reach a plane in front of the camera see black. Draws exactly two numbers
  //! from `rng` per call (the seed of that frame's noise), whatever the options, so a seed gives the
  //! same sequence of frames. Not thread-safe: one renderer per thread. Throws std::invalid_argument
  //! on a null `out`, `step` < width, or options out of range (naming the option).
  void render(const CeilingScene& scene, const Eigen::Isometry3d& world_T_camera, const RenderOptions& options,
              std::mt19937& rng, uint8_t* out, size_t step);
  //! @brief The same frame as render() (same arguments, same draws from `rng`), with every
  //! sub-sample of every pixel intersected with the lamps: the renderer as it was before the fast
  //! path, kept as the reference for tests (test_sim_renderer_reference) and bench_sim_renderer.
  void renderReference(const CeilingScene& scene, const Eigen::Isometry3d& world_T_camera,
                       const RenderOptions& options, std::mt19937& rng, uint8_t* out, size_t step);
  const CameraModel& camera() const { return camera_; }
  //! @brief Sub-samples per pixel side the rays are currently built for.
  int supersample() const { return supersample_; }

private:
  struct Ray
  {
    float x, y;  //!< undistorted normalized image point; the ray is (x, y, 1) in the optical frame
  };
  //! @brief Where a pixel (or a block of pixels) looks: the mean of its sub-sample rays and the
  //! largest distance of one of them from that mean (normalized units).
  struct Footprint
  {
    float x, y, r;
  };
  //! @brief A lamp prepared for one frame: plane offset, local frame and culling box.
  struct ActiveLamp
  {
    float cx, cy;          //!< centre (m, world)
    float c, s;            //!< cos/sin of yaw
    float hl, hw;          //!< half length / width (m)
    float dz;              //!< lamp z - camera z (m)
    float radiance;        //!< tube radiance
    float bar_level;       //!< bar radiance relative to the tube
    float bar_spacing;     //!< (m), 0 = no bars
    float bar_half_width;  //!< (m)
    int bars;
    int tubes;             //!< 1 or 2 (two tubes with a gap)
    float gap_half;        //!< two tubes: half width of the gap between them (m)
    float gap_level;       //!< two tubes: gap radiance relative to the tube
    float inv_soft_edge;   //!< 1 / diffuser edge width (1/m), 0 = sharp edge
    float halo_r2;         //!< squared halo radius (m^2), 0 = none
    float halo_r;          //!< halo radius (m), 0 = none
    float halo_gain;       //!< halo radiance at the rectangle's edge
    float xmin, xmax, ymin, ymax;  //!< world box of rectangle plus halo (m)
  };
  //! @brief One frame's pose, ceiling and lamps; its methods are the per-pixel kernels (.cpp).
  struct Frame;
  void buildRays(int supersample);
  //! @brief footprint_ and blocks_ from rays_.
  void buildFootprints();
  void prepareLamps(const std::vector<CeilingLamp>& lamps, const Eigen::Isometry3d& world_T_camera,
                    const RenderOptions& options);
  //! @brief Radiance of every pixel (mean of its sub-samples) into the first plane of buffer_.
  void integrate(const Frame& frame);
  //! @brief integrate() for an upright camera, deciding pixels from their footprints where that is
  //! certain (same values).
  void integrateFast(const Frame& frame);
  //! @brief Blurs the first plane of buffer_ into the second along `blur_px` (px); returns the
  //! plane to expose.
  const float* motionBlur(const Eigen::Vector2d& blur_px);
  //! @brief Vignetting, response curve, noise (seeded from two draws of `rng`) and quantisation of
  //! the radiance plane `src` into `out`.
  void expose(const float* src, const RenderOptions& options, std::mt19937& rng, uint8_t* out, size_t step);
  //! @brief One frame's exposure constants (grey levels), from RenderOptions.
  struct Exposure
  {
    float gain, offset;  //!< grey = offset + gain * vignetting gain * radiance
    float vig;           //!< RenderOptions::vignetting
    float sigma, var0;   //!< signal-independent noise (grey levels) and its square
    float shot;          //!< RenderOptions::shot_noise
  };
  //! @brief expose() of one row: `width` radiances `srow`, vignetting shapes `vrow` and standard
  //! normal draws `nrow` (null: no noise) into the bytes `orow` (SSE2 where available, same values).
  static void exposeRow(const Exposure& e, const float* srow, const float* vrow, const float* nrow, int width,
                        uint8_t* orow);

  CameraModel camera_;
  int supersample_ = 0;
  //! @brief Undistorted ray per raw sub-sample, pixel-major (the N*N sub-samples of a pixel are
  //! contiguous), built once. Two floats instead of a Vector3d: z is always 1, and 8 bytes per ray
  //! keep the 0.9 M rays of a 352x288x3x3 frame at 7 MB of memory traffic per frame.
  std::vector<Ray> rays_;
  std::vector<Footprint> footprint_;   //!< per pixel, built with rays_
  std::vector<Footprint> blocks_;      //!< per block of pixels (kBlock x kBlock), built with rays_
  std::vector<const ActiveLamp*> block_lamps_, near_lamps_;  //!< fast path scratch (capacity kept)
  //! fast path scratch: per block of a row, its tile (i, j) and whether it holds the whole block
  std::vector<int32_t> block_tiles_;
  std::vector<float> vignette_shape_;  //!< per pixel: 0 on axis, 1 at the widest field angle
  std::vector<float> buffer_;          //!< radiance accumulation (2 planes: render, motion blur), allocated once
  std::vector<ActiveLamp> active_;     //!< lamps possibly in view this frame (capacity kept)
  std::vector<float> gauss_table_;     //!< normal quantiles for the sensor noise (inverse-CDF sampling)
  std::vector<float> noise_row_;       //!< expose(): one row's standard normal draws, allocated once
  double max_half_angle_ = 0.0;        //!< widest ray angle from the optical axis (rad)
  float max_pixel_spread_ = 0.0f;      //!< largest distance of a sub-sample ray from its pixel's first one
};

//! @brief Projection of a lamp's centre and long axis into the rectified pixel frame.
LampTruth projectLamp(const CameraModel& camera, const Eigen::Isometry3d& world_T_camera, const CeilingLamp& lamp);

//! @brief base_link -> camera optical frame of a camera looking straight up, `height` (m) above
//! base_link, with image top = robot forward (see the file comment).
Eigen::Isometry3d upwardCameraMount(double height, double forward_offset = 0.0, double left_offset = 0.0);

//! @brief world -> camera optical frame for a robot at (x, y, yaw) (m, rad) with the camera of
//! upwardCameraMount(camera_z) (camera_z: height of the optical centre above the floor, m).
Eigen::Isometry3d upwardCameraPose(double x, double y, double yaw, double camera_z);

//! @brief Image-plane motion (raw px) during an exposure, for RenderOptions::motion_blur_px: the
//! displacement of the ceiling point (plane z = `plane_z`, m) seen at the image centre at
//! `camera_start` when it is seen from `camera_end` (optical-frame poses at the start and end of the
//! exposure, e.g. the robot's pose at stamp -/+ exposure_time / 2). Zero when that point is not in
//! front of both poses.
Eigen::Vector2d motionBlurPx(const CameraModel& camera, const Eigen::Isometry3d& camera_start,
                             const Eigen::Isometry3d& camera_end, double plane_z);

}  // namespace ceiling_lamp_nav
