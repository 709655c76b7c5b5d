#include "ceiling_lamp_nav/sim/ceiling_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
// SSE2 where the compiler targets it (every x86-64) unless CLN_FORCE_SCALAR is defined (as for
// the vision code, src/vision/simd.h); the scalar code computes the same frames.
#if defined(__SSE2__) && !defined(CLN_FORCE_SCALAR)
#define CLN_SIM_SSE2 1
#include <emmintrin.h>
#else
#define CLN_SIM_SSE2 0
#endif
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{

namespace
{

constexpr int kMaxSupersample = 8;
//! Fast path: pixels per side of the blocks lamps are culled for.
constexpr int kBlock = 8;
//! Fast path: slack (m) of every geometric decision taken from a pixel's footprint instead of its
//! sub-samples; far above the float rounding of the sub-sample path (~1e-5 m at 100 m from the
//! origin) and far below a pixel's footprint (~8 mm), so it costs few pixels the slow path.
constexpr double kFastMargin = 5e-4;
//! Fast path: slack (m) of the texture cell of a pixel's mean sub-sample, which the sub-sample
//! path sums in float (rounding ~1e-5 m at 100 m from the origin).
constexpr double kCellMargin = 1e-4;
constexpr int kGaussSegments = 65536;

//! Integer hash (a murmur3 finaliser) of a tile or texture cell: deterministic texture without
//! tables, identical on every platform.
inline uint32_t hashCell(int32_t i, int32_t j, uint32_t salt)
{
  uint32_t h = static_cast<uint32_t>(i) * 0x8da6b343u ^ static_cast<uint32_t>(j) * 0xd8163841u ^ salt;
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

//! Uniform in [-1, 1] from a hash.
inline float hashToSigned(uint32_t h)
{
  return static_cast<float>(h >> 8) * (2.0f / 16777215.0f) - 1.0f;
}

//! Precomputed ceiling parameters of one frame.
struct CeilingParams
{
  bool visible = false;  //!< ceiling plane above the camera
  float dz = 0.0f;       //!< ceiling z - camera z (m)
  bool textured = false;
  float inv_tile = 0.0f;
  float seam_half = 0.0f;  //!< seam half width in tile units
  float seam_gain = 1.0f;
  float albedo = 0.0f;
  float tile_var = 0.0f;
  float fine_var = 0.0f;
};

//! Texture cell of the fine variation inside a tile (m): acoustic-tile-like speckle.
constexpr float kFineCell = 0.05f;

//! Albedo of the ceiling at a point, without seams: tile-to-tile variation and a fine speckle.
//! Evaluated once per pixel (the variation is mild and its cells span several pixels), while the
//! seams, which are thin and high-contrast, are evaluated per sub-sample (seamGain()).
//! floor(`x`) as an integer, |x| < 2^31 (std::floor on float is a library call without SSE4.1,
//! which the build does not assume).
inline int32_t floorToInt(float x)
{
  const int32_t i = static_cast<int32_t>(x);
  return x < static_cast<float>(i) ? i - 1 : i;
}

//! Albedo of tile (`i`, `j`) at fine texture cell (`ci`, `cj`) (textured ceiling with variation).
inline float albedoOfCells(const CeilingParams& c, int32_t i, int32_t j, int32_t ci, int32_t cj)
{
  float a = c.albedo * (1.0f + c.tile_var * hashToSigned(hashCell(i, j, 0x9e3779b9u)));
  a *= 1.0f + c.fine_var * hashToSigned(hashCell(ci, cj, 0x7f4a7c15u));
  return a;
}

inline float ceilingAlbedo(const CeilingParams& c, float x, float y)
{
  if (!c.textured || c.tile_var <= 0.0f)
    return c.albedo;
  const int32_t i = floorToInt(x * c.inv_tile);
  const int32_t j = floorToInt(y * c.inv_tile);
  const int32_t ci = floorToInt(x * (1.0f / kFineCell));
  const int32_t cj = floorToInt(y * (1.0f / kFineCell));
  return albedoOfCells(c, i, j, ci, cj);
}

constexpr float kTileOffset = 4096.0f;

//! 1 on a tile, seam_gain on a seam.
inline float seamGain(const CeilingParams& c, float x, float y)
{
  if (!c.textured)
    return 1.0f;
  // A whole number of tiles added keeps the coordinate positive, so truncation is floor (std::floor
  // on float is a library call without SSE4.1, which the build does not assume); at 4096 tiles
  // the float step is 1/2048 of a tile, 0.3 mm for 0.6 m tiles.
  const float tx = x * c.inv_tile + kTileOffset, ty = y * c.inv_tile + kTileOffset;
  const float fx = tx - static_cast<float>(static_cast<int32_t>(tx));
  const float fy = ty - static_cast<float>(static_cast<int32_t>(ty));
  return (fx < c.seam_half || fx > 1.0f - c.seam_half || fy < c.seam_half || fy > 1.0f - c.seam_half) ? c.seam_gain
                                                                                                      : 1.0f;
}

//! splitmix64: a small, fast generator seeded from the caller's engine once per frame, so that the
//! per-pixel noise costs a few cycles while a seed still gives the same frame on any platform.
class SplitMix64
{
public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next()
  {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }

private:
  uint64_t state_;
};

//! Inverse of the standard normal CDF by Newton iterations on erfc, from a starting guess `x`
//! (table building only: successive quantiles warm-start each other).
double inverseNormalCdf(double p, double x)
{
  for (int it = 0; it < 100; ++it)
  {
    const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI);
    const double step = (cdf - p) / std::max(pdf, 1e-300);
    x -= std::clamp(step, -1.0, 1.0);
    if (std::abs(step) < 1e-10)
      break;
  }
  return x;
}

double normalizeHalfTurn(double a)
{
  // to (-pi/2, pi/2]: a line's direction is defined modulo pi
  a = std::fmod(a, M_PI);
  if (a <= -M_PI / 2.0)
    a += M_PI;
  else if (a > M_PI / 2.0)
    a -= M_PI;
  return a;
}

//! Projects a camera-frame point into the raw image; false when behind the camera or outside the
//! domain where the lens model is invertible (the round trip raw -> normalized fails there).
bool projectRaw(const CameraModel& cam, const Eigen::Vector3d& pc, Point2d& raw)
{
  if (!(pc.z() > 1e-9))
    return false;
  const Point2d n{ pc.x() / pc.z(), pc.y() / pc.z() };
  raw = cam.normalizedToRaw(n);
  if (cam.isDistortionFree())
    return true;
  const Point2d back = cam.rawToNormalized(raw);
  const double err = std::hypot(back.x - n.x, back.y - n.y);
  return err < 1e-6 * (1.0 + std::hypot(n.x, n.y));
}


//! Throws std::invalid_argument, naming what is wrong, unless render() can draw a frame with these
//! arguments for an image `width` pixels wide.
void checkRenderArguments(const RenderOptions& options, const Eigen::Isometry3d& world_T_camera, int width,
                          const uint8_t* out, size_t step)
{
  if (out == nullptr)
    throw std::invalid_argument("CeilingRenderer::render: output buffer is null");
  if (step < static_cast<size_t>(width))
    throw std::invalid_argument("CeilingRenderer::render: step " + std::to_string(step) +
                                " is smaller than the image width " + std::to_string(width));
  if (options.supersample < 1 || options.supersample > kMaxSupersample)
    throw std::invalid_argument("CeilingRenderer::render: options.supersample " +
                                std::to_string(options.supersample) + " not in 1.." + std::to_string(kMaxSupersample));
  const double checks[] = { options.exposure, options.brightness, options.contrast, options.vignetting,
                            options.halo_strength, options.halo_radius, options.noise_sigma,
                            options.motion_blur_px.x(), options.motion_blur_px.y() };
  for (double c : checks)
    if (!std::isfinite(c))
      throw std::invalid_argument("CeilingRenderer::render: an option is not finite");
  if (!std::isfinite(options.shot_noise) || !std::isfinite(options.time))
    throw std::invalid_argument("CeilingRenderer::render: shot_noise or time is not finite");
  if (options.exposure < 0.0 || options.noise_sigma < 0.0 || options.shot_noise < 0.0 || options.halo_radius < 0.0)
    throw std::invalid_argument(
        "CeilingRenderer::render: exposure, noise_sigma, shot_noise and halo_radius must be >= 0");
  if (!world_T_camera.matrix().allFinite())
    throw std::invalid_argument("CeilingRenderer::render: world_T_camera is not finite");
}

//! The ceiling of `scene` seen from a camera at height `camera_z` (m).
CeilingParams ceilingParams(const CeilingScene& scene, double camera_z)
{
  CeilingParams ceil;
  ceil.dz = static_cast<float>(scene.ceiling_z - camera_z);
  ceil.visible = ceil.dz > 0.0f;
  ceil.albedo = static_cast<float>(std::max(0.0, scene.ceiling_albedo));
  ceil.textured = scene.tile_size > 0.0;
  if (ceil.textured)
  {
    ceil.inv_tile = static_cast<float>(1.0 / scene.tile_size);
    ceil.seam_half = static_cast<float>(std::clamp(0.5 * scene.seam_width / scene.tile_size, 0.0, 0.5));
    ceil.seam_gain = static_cast<float>(std::clamp(1.0 - scene.seam_darkening, 0.0, 1.0));
    ceil.tile_var = static_cast<float>(std::clamp(scene.texture_variation, 0.0, 1.0));
    ceil.fine_var = 0.5f * ceil.tile_var;
  }
  return ceil;
}

//! One sub-exposure of the motion blur: `dst` += `wk` times the `width` x `height` radiance plane
//! `rad` sampled (bilinearly, edges clamped) at each pixel plus (`sx`, `sy`) px.
void addShifted(const float* rad, float* dst, int width, int height, float sx, float sy, float wk)
{
  const float fsx = std::floor(sx), fsy = std::floor(sy);
  const int ix = static_cast<int>(fsx), iy = static_cast<int>(fsy);
  const float ax = sx - fsx, ay = sy - fsy;
  const float w00 = (1 - ax) * (1 - ay) * wk, w10 = ax * (1 - ay) * wk, w01 = (1 - ax) * ay * wk, w11 = ax * ay * wk;
  for (int v = 0; v < height; ++v)
  {
    const int v0 = std::clamp(v + iy, 0, height - 1), v1 = std::clamp(v + iy + 1, 0, height - 1);
    const float* row0 = rad + static_cast<size_t>(v0) * width;
    const float* row1 = rad + static_cast<size_t>(v1) * width;
    float* drow = dst + static_cast<size_t>(v) * width;
    // columns whose both samples u + ix, u + ix + 1 are inside the row need no clamping
    const int in_begin = std::clamp(-ix, 0, width), in_end = std::clamp(width - 1 - ix, in_begin, width);
    int u = 0;
    const auto clamped = [&](int u_stop) {
      for (; u < u_stop; ++u)
      {
        const int u0 = std::clamp(u + ix, 0, width - 1), u1 = std::clamp(u + ix + 1, 0, width - 1);
        drow[u] += w00 * row0[u0] + w10 * row0[u1] + w01 * row1[u0] + w11 * row1[u1];
      }
    };
    clamped(in_begin);
#if CLN_SIM_SSE2
    // the same operations in the same order, four columns at a time
    const __m128 a00 = _mm_set1_ps(w00), a10 = _mm_set1_ps(w10), a01 = _mm_set1_ps(w01), a11 = _mm_set1_ps(w11);
    for (; u + 4 <= in_end; u += 4)
    {
      const float* s0 = row0 + u + ix;
      const float* s1 = row1 + u + ix;
      __m128 acc = _mm_add_ps(_mm_mul_ps(a00, _mm_loadu_ps(s0)), _mm_mul_ps(a10, _mm_loadu_ps(s0 + 1)));
      acc = _mm_add_ps(acc, _mm_mul_ps(a01, _mm_loadu_ps(s1)));
      acc = _mm_add_ps(acc, _mm_mul_ps(a11, _mm_loadu_ps(s1 + 1)));
      _mm_storeu_ps(drow + u, _mm_add_ps(_mm_loadu_ps(drow + u), acc));
    }
#endif
    clamped(width);
  }
}

//! Whether the outline of `lamp` (centre and unit axes in the camera frame) projects into the raw
//! image with a 1.5 px margin: corners and points along each edge (barrel distortion bows edges
//! outward, so the middle of an edge can leave the image while its corners are inside).
bool outlineInImage(const CameraModel& camera, const Eigen::Vector3d& centre, const Eigen::Vector3d& along,
                    const Eigen::Vector3d& across, const CeilingLamp& lamp)
{
  constexpr double kMargin = 1.5;
  constexpr int kPerEdge = 16;
  const double w = camera.width, h = camera.height;
  const double sa[4][2] = { { -1, -1 }, { 1, -1 }, { 1, 1 }, { -1, 1 } };
  Point2d raw;
  for (int e = 0; e < 4; ++e)
  {
    const double* c0 = sa[e];
    const double* c1 = sa[(e + 1) % 4];
    for (int i = 0; i < kPerEdge; ++i)
    {
      const double f = static_cast<double>(i) / kPerEdge;
      const double ka = 0.5 * lamp.length * (c0[0] + f * (c1[0] - c0[0]));
      const double kb = 0.5 * lamp.width * (c0[1] + f * (c1[1] - c0[1]));
      const Eigen::Vector3d pc = centre + ka * along + kb * across;
      if (!projectRaw(camera, pc, raw) || raw.x < kMargin || raw.x > w - 1.0 - kMargin || raw.y < kMargin ||
          raw.y > h - 1.0 - kMargin)
        return false;
    }
  }
  return true;
}

}  // namespace

CeilingRenderer::CeilingRenderer(const CameraModel& camera, int supersample) : camera_(camera)
{
  const std::string err = camera.validate();
  if (!err.empty())
    throw std::invalid_argument("CeilingRenderer: camera model: " + err);
  if (supersample < 1 || supersample > kMaxSupersample)
    throw std::invalid_argument("CeilingRenderer: supersample " + std::to_string(supersample) + " not in 1.." +
                                std::to_string(kMaxSupersample));
  const size_t npix = static_cast<size_t>(camera_.width) * static_cast<size_t>(camera_.height);
  buffer_.assign(2 * npix, 0.0f);
  vignette_shape_.assign(npix, 0.0f);
  noise_row_.assign(static_cast<size_t>(camera_.width), 0.0f);
  active_.reserve(64);

  // Gaussian quantiles at 2^16 + 1 equally spaced probabilities: a 32-bit uniform picks a segment
  // (high 16 bits) and a point inside it (low 16 bits), i.e. inverse-CDF sampling of a piecewise
  // linear approximation of the normal distribution (tails cut at 4.3 sigma, variance 0.9999).
  gauss_table_.resize(kGaussSegments + 1);
  double x = 0.0;
  for (int i = kGaussSegments / 2; i <= kGaussSegments; ++i)  // upper half; the lower is symmetric
  {
    const double p = std::min(static_cast<double>(i) / kGaussSegments, 1.0 - 0.5 / kGaussSegments);
    x = inverseNormalCdf(p, x);
    gauss_table_[static_cast<size_t>(i)] = static_cast<float>(x);
    gauss_table_[static_cast<size_t>(kGaussSegments - i)] = static_cast<float>(-x);
  }

  // Vignetting shape from the field angle of each pixel centre: relative cos^4 fall-off, scaled so
  // that the widest pixel of the image gets 1 (render() multiplies by options.vignetting).
  double max_falloff = 0.0;
  for (int v = 0; v < camera_.height; ++v)
    for (int u = 0; u < camera_.width; ++u)
    {
      const Point2d n = camera_.rawToNormalized({ static_cast<double>(u), static_cast<double>(v) });
      const double c2 = 1.0 / (1.0 + n.x * n.x + n.y * n.y);  // cos^2 of the field angle
      const double falloff = 1.0 - c2 * c2;
      vignette_shape_[static_cast<size_t>(v) * camera_.width + u] = static_cast<float>(falloff);
      max_falloff = std::max(max_falloff, falloff);
    }
  if (max_falloff > 0.0)
    for (float& s : vignette_shape_)
      s = static_cast<float>(s / max_falloff);

  buildRays(supersample);
}

void CeilingRenderer::buildRays(int supersample)
{
  supersample_ = supersample;
  const int n = supersample;
  const size_t npix = static_cast<size_t>(camera_.width) * static_cast<size_t>(camera_.height);
  rays_.resize(npix * static_cast<size_t>(n * n));
  double max_tan2 = 0.0;
  double max_spread2 = 0.0;
  size_t k = 0;
  for (int v = 0; v < camera_.height; ++v)
    for (int u = 0; u < camera_.width; ++u)
    {
      const size_t first = k;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
        {
          // sub-sample centres of an n x n box; pixel centres at integer coordinates
          const Point2d raw{ u + (i + 0.5) / n - 0.5, v + (j + 0.5) / n - 0.5 };
          const Point2d p = camera_.rawToNormalized(raw);
          rays_[k] = Ray{ static_cast<float>(p.x), static_cast<float>(p.y) };
          max_tan2 = std::max(max_tan2, p.x * p.x + p.y * p.y);
          const double ex = rays_[k].x - rays_[first].x, ey = rays_[k].y - rays_[first].y;
          max_spread2 = std::max(max_spread2, ex * ex + ey * ey);
          ++k;
        }
    }
  max_half_angle_ = std::atan(std::sqrt(max_tan2));

  max_pixel_spread_ = static_cast<float>(std::sqrt(max_spread2) * 1.01 + 1e-6);
  buildFootprints();
}

void CeilingRenderer::buildFootprints()
{
  const int width = camera_.width, height = camera_.height;
  const size_t nsub = static_cast<size_t>(supersample_) * static_cast<size_t>(supersample_);
  footprint_.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  // the footprint of the rays [first, first + count): mean, and the farthest ray from it
  const auto footprint = [](const Ray* first, size_t count, double mx, double my) {
    double r2 = 0.0;
    for (const Ray* ray = first; ray != first + count; ++ray)
      r2 = std::max(r2, (ray->x - mx) * (ray->x - mx) + (ray->y - my) * (ray->y - my));
    // float rounding of the stored centre and radius is covered by the fast path's margin
    return Footprint{ static_cast<float>(mx), static_cast<float>(my), static_cast<float>(std::sqrt(r2) * 1.001 + 1e-7) };
  };
  for (size_t p = 0; p < footprint_.size(); ++p)
  {
    double mx = 0.0, my = 0.0;
    for (size_t s = 0; s < nsub; ++s)
    {
      mx += rays_[p * nsub + s].x;
      my += rays_[p * nsub + s].y;
    }
    footprint_[p] = footprint(&rays_[p * nsub], nsub, mx / nsub, my / nsub);
  }
  const int blocks_u = (width + kBlock - 1) / kBlock, blocks_v = (height + kBlock - 1) / kBlock;
  blocks_.resize(static_cast<size_t>(blocks_u) * static_cast<size_t>(blocks_v));
  for (int bv = 0; bv < blocks_v; ++bv)
    for (int bu = 0; bu < blocks_u; ++bu)
    {
      const int v_end = std::min(height, (bv + 1) * kBlock), u_end = std::min(width, (bu + 1) * kBlock);
      double mx = 0.0, my = 0.0, r = 0.0;
      for (int v = bv * kBlock; v < v_end; ++v)
        for (int u = bu * kBlock; u < u_end; ++u)
        {
          mx += footprint_[static_cast<size_t>(v) * width + u].x;
          my += footprint_[static_cast<size_t>(v) * width + u].y;
        }
      const double count = static_cast<double>((v_end - bv * kBlock) * (u_end - bu * kBlock));
      mx /= count;
      my /= count;
      for (int v = bv * kBlock; v < v_end; ++v)
      {
        const size_t p = static_cast<size_t>(v) * width + bu * kBlock;
        r = std::max(r, static_cast<double>(
                            footprint(&rays_[p * nsub], nsub * static_cast<size_t>(u_end - bu * kBlock), mx, my).r));
      }
      blocks_[static_cast<size_t>(bv) * blocks_u + bu] =
          Footprint{ static_cast<float>(mx), static_cast<float>(my), static_cast<float>(r) };
    }
}

void CeilingRenderer::prepareLamps(const std::vector<CeilingLamp>& lamps, const Eigen::Isometry3d& world_T_camera,
                                   const RenderOptions& options)
{
  const Eigen::Vector3d o = world_T_camera.translation();
  const Eigen::Vector3d axis = world_T_camera.linear().col(2);
  for (const CeilingLamp& l : lamps)
  {
    const double radiance = lampRadianceAt(l, options.time);
    if (!(radiance > 0.0) || !(l.length > 0.0) || !(l.width > 0.0))
      continue;  // switched off (looks like the ceiling) or degenerate
    const double dz = l.z - o.z();
    if (!(dz > 0.0))
      continue;  // rays going up never reach a plane below the camera
    const bool halo = l.halo && options.halo_strength > 0.0 && options.halo_radius > 0.0;
    const double margin = halo ? options.halo_radius : 0.0;
    // Cull with the bounding sphere against the camera's widest ray cone.
    const double rho = 0.5 * std::hypot(l.length, l.width) + margin;
    const Eigen::Vector3d w = Eigen::Vector3d(l.x, l.y, l.z) - o;
    const double dist = w.norm();
    if (dist > rho)
    {
      const double ang = std::acos(std::clamp(axis.dot(w) / dist, -1.0, 1.0));
      if (ang - std::asin(rho / dist) > max_half_angle_ + 1e-3)
        continue;
    }
    ActiveLamp a;
    a.cx = static_cast<float>(l.x);
    a.cy = static_cast<float>(l.y);
    a.c = static_cast<float>(std::cos(l.yaw));
    a.s = static_cast<float>(std::sin(l.yaw));
    a.hl = static_cast<float>(0.5 * l.length);
    a.hw = static_cast<float>(0.5 * l.width);
    a.dz = static_cast<float>(dz);
    a.radiance = static_cast<float>(radiance);
    a.bars = std::max(0, l.louvre_bars);
    a.bar_level = static_cast<float>(std::clamp(l.louvre_level, 0.0, 1.0));
    a.bar_spacing = a.bars > 0 ? static_cast<float>(l.length / (a.bars + 1)) : 0.0f;
    a.bar_half_width = static_cast<float>(0.5 * std::clamp(l.louvre_bar_fraction, 0.0, 1.0)) * a.bar_spacing;
    a.tubes = l.tubes == 2 ? 2 : 1;
    a.gap_half = static_cast<float>(0.5 * std::clamp(l.tube_gap, 0.0, 0.9) * l.width);
    a.gap_level = static_cast<float>(std::clamp(l.gap_level, 0.0, 1.0));
    a.inv_soft_edge = l.soft_edge > 0.0 ? static_cast<float>(1.0 / l.soft_edge) : 0.0f;
    a.halo_r2 = halo ? static_cast<float>(options.halo_radius * options.halo_radius) : 0.0f;
    a.halo_r = static_cast<float>(std::sqrt(static_cast<double>(a.halo_r2)));  // the fast path's cover()
    a.halo_gain = halo ? static_cast<float>(options.halo_strength * radiance) : 0.0f;
    // world-axis box of the rotated rectangle plus halo
    const double ex = std::abs(a.c) * a.hl + std::abs(a.s) * a.hw + margin;
    const double ey = std::abs(a.s) * a.hl + std::abs(a.c) * a.hw + margin;
    a.xmin = static_cast<float>(l.x - ex);
    a.xmax = static_cast<float>(l.x + ex);
    a.ymin = static_cast<float>(l.y - ey);
    a.ymax = static_cast<float>(l.y + ey);
    active_.push_back(a);
  }
}

//! One frame as the pixel loop sees it: the camera rotation and position as floats, the ceiling
//! and the lamps possibly in view. Its methods are the per-pixel kernels; they are defined in the
//! class (hence inline) because the library is built with -fPIC, where a call to an out-of-line
//! function with external linkage is not inlined, and they run for every sub-sample.
struct CeilingRenderer::Frame
{
  Frame(const Eigen::Isometry3d& world_T_camera, const CeilingScene& scene, const std::vector<ActiveLamp>& active,
        float max_pixel_spread, double max_ray)
  {
    const Eigen::Matrix3f r = world_T_camera.linear().cast<float>();
    const Eigen::Vector3f o = world_T_camera.translation().cast<float>();
    r00 = r(0, 0); r01 = r(0, 1); r02 = r(0, 2);
    r10 = r(1, 0); r11 = r(1, 1); r12 = r(1, 2);
    r20 = r(2, 0); r21 = r(2, 1); r22 = r(2, 2);
    ox = o.x();
    oy = o.y();
    ceil = ceilingParams(scene, world_T_camera.translation().z());
    lamps_begin = active.data();
    lamps_end = lamps_begin + active.size();
    upright = r20 == 0.0f && r21 == 0.0f && r22 > 0.0f;
    upright_inv = upright ? 1.0f / r22 : 0.0f;
    spread_q = max_pixel_spread * upright_inv;
    if (upright && ceil.visible && ceil.textured)
      prepareCeilingCoordinates(max_ray);
    textured_background = upright && ceil.visible && ceil.textured && ceil.tile_var > 0.0f;
  }

  //! Fast path: tile and fine-cell coordinates of a footprint centre as affine functions of it, and
  //! the tolerances of decisions taken from them (`max_ray`: a bound on |x| and |y| of any ray).
  void prepareCeilingCoordinates(double max_ray)
  {
    const double k = static_cast<double>(ceil.dz) * upright_inv;  // plane offset per unit of ray
    const double inv_cell = static_cast<double>(1.0f / kFineCell);
    const auto affine = [&](float* c, double o, double a, double b, double c0, double scale) {
      c[0] = static_cast<float>((o + k * c0) * scale);
      c[1] = static_cast<float>(k * a * scale);
      c[2] = static_cast<float>(k * b * scale);
      // the coordinates' size bounds the float rounding of evaluating them (a few ulp)
      return (std::abs(c[0]) + max_ray * (std::abs(c[1]) + std::abs(c[2]))) * 4.8e-7;
    };
    const double inv_tile = ceil.inv_tile;
    const double ex = affine(tile_x, ox, r00, r01, r02, inv_tile), ey = affine(tile_y, oy, r10, r11, r12, inv_tile);
    const double cx = affine(cell_x, ox, r00, r01, r02, inv_cell), cy = affine(cell_y, oy, r10, r11, r12, inv_cell);
    tile_per_r = static_cast<float>(k * inv_tile);
    // seamGain() rounds its tile coordinate to a float offset by kTileOffset: ~1 ulp at 4096+
    const double tile_extent = std::max(std::abs(tile_x[0]), std::abs(tile_y[0])) +
                               max_ray * (std::abs(tile_x[1]) + std::abs(tile_x[2]) + std::abs(tile_y[1]) + std::abs(tile_y[2]));
    tile_tol = static_cast<float>(kFastMargin * inv_tile + std::max(ex, ey) + (kTileOffset + tile_extent) * 2.4e-7);
    cell_tol = static_cast<float>(kCellMargin * inv_cell + std::max(cx, cy));
  }

  //! Fast path: the albedo of the texture cells last looked up.
  struct AlbedoCache
  {
    bool valid = false;
    int32_t i = 0, j = 0, ci = 0, cj = 0;
    float albedo = 0.0f;
  };

  //! Sum over the `nsub` sub-samples from `ray` on (one pixel) of the radiance each sees.
  float pixelSum(const Ray* ray, int nsub) const
  {
    const ActiveLamp* const lamps_stop = lampsNearPixel(*ray);
    return subSampleSum<false>(ray, nsub, nullptr, [&](float qx, float qy, float& tube, float& halo) {
      lampsAlong(qx, qy, lamps_stop, tube, halo);
    });
  }

  //! pixelSum() with only the lamps `near`[0..`nn`) (in scene order): the fast path's exact
  //! kernel, for pixels where the other lamps are known to contribute nothing. `cache` holds the
  //! albedo of the texture cells last looked up.
  float pixelSumNear(const Ray* ray, int nsub, const ActiveLamp* const* near, int nn, AlbedoCache& cache) const
  {
    prefetchBelow(ray, nsub);
    if (nn == 0)
      return subSampleSum<true>(ray, nsub, &cache, [](float, float, float&, float&) {});
    if (nn == 1)
      return subSampleSum<true>(ray, nsub, &cache, [&](float qx, float qy, float& tube, float& halo) {
        lampAlong(*near[0], qx, qy, tube, halo);
      });
    return subSampleSum<true>(ray, nsub, &cache, [&](float qx, float qy, float& tube, float& halo) {
      for (int k = 0; k < nn; ++k)
        lampAlong(*near[k], qx, qy, tube, halo);
    });
  }

  //! Sum over the `nsub` sub-samples from `ray` on of the radiance each sees, with
  //! `lamps_along`(qx, qy, tube, halo) doing what lampsAlong() does for the lamps to test.
  //! `kUpright`: the caller knows the camera is upright (planeDirection() without its test).
  //! `cache`: the albedo of the texture cells last looked up (null: look every pixel's up).
  template <bool kUpright, class LampsAlong>
  float subSampleSum(const Ray* ray, int nsub, AlbedoCache* cache, const LampsAlong& lamps_along) const
  {
    float tube_sum = 0.0f;   // radiance of sub-samples on a lamp
    float seam_sum = 0.0f;   // sum of seam gains of sub-samples on the ceiling
    float halo_sum = 0.0f;   // glare on the ceiling
    float cqx = 0.0f, cqy = 0.0f;  // mean direction of the ceiling sub-samples (for the albedo)
    int nceil = 0;
    for (int s = 0; s < nsub; ++s, ++ray)
    {
      float qx = 0.0f, qy = 0.0f;
      if (kUpright)
      {
        qx = (r00 * ray->x + r01 * ray->y + r02) * upright_inv;  // planeDirection() when upright
        qy = (r10 * ray->x + r11 * ray->y + r12) * upright_inv;
      }
      else if (!planeDirection(*ray, qx, qy))
        continue;  // horizontal or pointing down: black
      float tube = -1.0f;
      float halo = 0.0f;
      lamps_along(qx, qy, tube, halo);
      if (tube >= 0.0f)
        tube_sum += tube;
      else
      {
        halo_sum += halo;
        if (ceil.visible)
        {
          seam_sum += seamGain(ceil, ox + ceil.dz * qx, oy + ceil.dz * qy);
          cqx += qx;
          cqy += qy;
          ++nceil;
        }
      }
    }
    float acc = tube_sum + halo_sum;
    if (nceil > 0)
    {
      const float k = ceil.dz / static_cast<float>(nceil);
      const float x = ox + k * cqx, y = oy + k * cqy;
      acc += seam_sum * (cache != nullptr ? cachedAlbedo(x, y, *cache) : ceilingAlbedo(ceil, x, y));
    }
    return acc;
  }

  //! Fast path: asks the cache for the rays of the pixel below the one whose rays start at `ray`
  //! (lamp edges, halos and seams run down the image, so it is likely sampled too). Only the few
  //! pixels sampled read their rays, scattered over the 7 MB of a frame's: without this each
  //! waits for memory.
  void prefetchBelow(const Ray* ray, int nsub) const
  {
    const Ray* below = ray + ray_row;
    if (below + nsub > rays_end)
      return;
    const char* first = reinterpret_cast<const char*>(below);
    const char* last = reinterpret_cast<const char*>(below + nsub) - 1;
    for (const char* c = first; c < last; c += 64)
      __builtin_prefetch(c);
    __builtin_prefetch(last);
  }

  //! ceilingAlbedo() at (`x`, `y`) (m), through `cache` (the same value).
  float cachedAlbedo(float x, float y, AlbedoCache& cache) const
  {
    if (!ceil.textured || ceil.tile_var <= 0.0f)
      return ceil.albedo;
    const int32_t i = floorToInt(x * ceil.inv_tile), j = floorToInt(y * ceil.inv_tile);
    const int32_t ci = floorToInt(x * (1.0f / kFineCell)), cj = floorToInt(y * (1.0f / kFineCell));
    if (i != cache.i || j != cache.j || ci != cache.ci || cj != cache.cj || !cache.valid)
      cache = AlbedoCache{ true, i, j, ci, cj, albedoOfCells(ceil, i, j, ci, cj) };
    return cache.albedo;
  }

  //! End of the lamps to test for the pixel whose first sub-sample is `first`. Upright: all
  //! sub-samples of a pixel lie within max_pixel_spread_ (normalized units, which a rotation about
  //! z preserves) of the first one, so lamps whose box (grown by that footprint) misses the first
  //! sub-sample are skipped for the whole pixel.
  const ActiveLamp* lampsNearPixel(const Ray& first) const
  {
    if (!upright || lamps_begin == lamps_end)
      return lamps_end;
    const float qx0 = (r00 * first.x + r01 * first.y + r02) * upright_inv;
    const float qy0 = (r10 * first.x + r11 * first.y + r12) * upright_inv;
    for (const ActiveLamp* l = lamps_begin; l != lamps_end; ++l)
    {
      const float m = l->dz * spread_q + 1e-4f;
      const float px = ox + l->dz * qx0, py = oy + l->dz * qy0;
      if (px >= l->xmin - m && px <= l->xmax + m && py >= l->ymin - m && py <= l->ymax + m)
        return lamps_end;
    }
    return lamps_begin;
  }

  //! The world direction q of a sub-sample ray scaled to a unit rise, so that it meets a plane dz
  //! above the camera at o + dz * q; false when it never rises.
  bool planeDirection(const Ray& ray, float& qx, float& qy) const
  {
    // ray (x, y, 1) in the optical frame, rotated into the world
    float inv = upright_inv;
    if (!upright)
    {
      const float dzw = r20 * ray.x + r21 * ray.y + r22;
      if (!(dzw > 1e-6f))
        return false;
      inv = 1.0f / dzw;
    }
    qx = (r00 * ray.x + r01 * ray.y + r02) * inv;
    qy = (r10 * ray.x + r11 * ray.y + r12) * inv;
    return true;
  }

  //! Along q: `tube` = radiance of the brightest lamp hit (left at -1 when none), `halo` += glare
  //! of the lamps whose halo, not whose rectangle, is hit.
  void lampsAlong(float qx, float qy, const ActiveLamp* lamps_stop, float& tube, float& halo) const
  {
    for (const ActiveLamp* l = lamps_begin; l != lamps_stop; ++l)
      lampAlong(*l, qx, qy, tube, halo);
  }

  //! lampsAlong() for the one lamp `l`.
  void lampAlong(const ActiveLamp& l, float qx, float qy, float& tube, float& halo) const
  {
    const float px = ox + l.dz * qx, py = oy + l.dz * qy;
    if (px < l.xmin || px > l.xmax || py < l.ymin || py > l.ymax)
      return;
    const float dx = px - l.cx, dy = py - l.cy;
    const float a = l.c * dx + l.s * dy;   // along the long axis
    const float b = -l.s * dx + l.c * dy;  // across
    const float aa = std::abs(a), ab = std::abs(b);
    if (aa <= l.hl && ab <= l.hw)
      tube = std::max(tube, styled(l, tubeRadiance(l, a), aa, ab));
    else if (l.halo_r2 > 0.0f)
    {
      const float ea = std::max(aa - l.hl, 0.0f), eb = std::max(ab - l.hw, 0.0f);
      const float d2 = ea * ea + eb * eb;
      if (d2 < l.halo_r2)
      {
        const float f = 1.0f - d2 / l.halo_r2;
        halo += l.halo_gain * f * f;
      }
    }
  }

  // ---- fast path (upright camera): decide per pixel from its footprint, sub-samples only where
  // the decision is not certain. The decisions are conservative by kFastMargin, so every value
  // is the one pixelSum() computes, with the same float operations.

  //! How a lamp covers the sub-samples of a pixel.
  enum class Cover
  {
    Miss,     //!< no sub-sample on its rectangle or halo
    Inside,   //!< every sub-sample on its rectangle, all with the same radiance
    Halo,     //!< no sub-sample on its rectangle, some may be on its halo
    Partial,  //!< anything else: the sub-samples decide
  };

  //! Plane direction (unit rise, as planeDirection()) of the footprint centre (`fx`, `fy`) and
  //! the footprint radius in those units.
  void footprintDirection(float fx, float fy, float fr, double& qx, double& qy, double& rq) const
  {
    qx = (static_cast<double>(r00) * fx + static_cast<double>(r01) * fy + r02) * upright_inv;
    qy = (static_cast<double>(r10) * fx + static_cast<double>(r11) * fy + r12) * upright_inv;
    rq = static_cast<double>(fr) * upright_inv;
  }

  //! Whether lamp `l`'s box (rectangle and halo) may hold a sub-sample of the disc of radius `rq`
  //! around direction (`qx`, `qy`).
  bool mayTouch(const ActiveLamp& l, double qx, double qy, double rq) const
  {
    const double px = ox + l.dz * qx, py = oy + l.dz * qy;
    const double r = l.dz * rq + kFastMargin;
    return px >= l.xmin - r && px <= l.xmax + r && py >= l.ymin - r && py <= l.ymax + r;
  }

  //! How lamp `l` covers the disc of radius `rq` around direction (`qx`, `qy`); `t` = the
  //! radiance of every sub-sample when Inside (styled() of tubeRadiance(), same float operations).
  Cover cover(const ActiveLamp& l, double qx, double qy, double rq, float& t) const
  {
    const double dx = ox + l.dz * qx - l.cx, dy = oy + l.dz * qy - l.cy;
    const double r = l.dz * rq + kFastMargin;
    const double a = l.c * dx + l.s * dy, b = -l.s * dx + l.c * dy;
    const double aa = std::abs(a), ab = std::abs(b);
    if (aa + r > l.hl || ab + r > l.hw)
    {
      const double ea = std::max(aa - l.hl, 0.0), eb = std::max(ab - l.hw, 0.0);
      const double reach = l.halo_r + r;
      if ((ea > 0.0 || eb > 0.0) && ea * ea + eb * eb > reach * reach)
        return Cover::Miss;
      // the disc lies beyond one side of the rectangle: lampAlong() takes its halo branch
      return aa - r > l.hl || ab - r > l.hw ? Cover::Halo : Cover::Partial;
    }
    float tt = l.radiance;
    if (l.bars > 0)
    {
      const int bar = barCover(l, a + l.hl, r);
      if (bar < 0)
        return Cover::Partial;
      if (bar > 0)
        tt *= l.bar_level;
    }
    if (l.tubes == 2)
    {
      if (ab + r < l.gap_half)
        tt *= l.gap_level;
      else if (!(ab - r > l.gap_half))
        return Cover::Partial;
    }
    if (l.inv_soft_edge > 0.0f)
    {
      // deeper than the diffuser edge: styled()'s ramp factor is exactly 1
      if (!((std::min(l.hl - aa, l.hw - ab) - r) * l.inv_soft_edge > 1.0 + 1e-3))
        return Cover::Partial;
      tt = ceil.albedo + (tt - ceil.albedo) * 1.0f;
    }
    t = tt;
    return Cover::Inside;
  }

  //! Louvre bars over the interval `e` +- `r` (m from the lamp's end along its axis): 1 = all on
  //! one bar, 0 = on none, -1 = undecided.
  static int barCover(const ActiveLamp& l, double e, double r)
  {
    const double sp = l.bar_spacing, bh = l.bar_half_width;
    if (!(r < 0.5 * sp))
      return -1;
    const long k0 = std::lround(e / sp);
    for (long k = std::max(1L, k0 - 1); k <= std::min(static_cast<long>(l.bars), k0 + 1); ++k)
    {
      const double lo = k * sp - bh, hi = k * sp + bh;
      if (e + r < lo || e - r > hi)
        continue;
      return e - r > lo && e + r < hi ? 1 : -1;
    }
    return 0;
  }

  //! Sum over the sub-samples of a pixel that sees only the ceiling (footprint `fp`): exact when
  //! its sub-samples are on one tile off the seams and its centre is away from texture cell
  //! edges, else from the sub-samples. `cache` holds the albedo of the last cells looked up.
  float backgroundSum(const Ray* ray, int nsub, const Footprint& fp, AlbedoCache& cache) const
  {
    if (!ceil.visible)
      return 0.0f;  // pixelSum(): no tube, no halo, no ceiling
    float albedo = 0.0f;
    if (ceilingDecided(fp, cache, albedo))
      return 0.0f + static_cast<float>(nsub) * albedo;
    return ceil.textured ? seamPixelSum(ray, nsub, cache) : pixelSumNear(ray, nsub, nullptr, 0, cache);
  }

  //! Whether every sub-sample of the pixel of footprint `fp` sees the ceiling (if it sees no
  //! lamp) off the seams, and the mean of those sub-samples lies on one texture cell: then the
  //! seam gains sum to exactly nsub and `albedo` = ceilingAlbedo() of that mean (through `cache`).
  bool ceilingDecided(const Footprint& fp, AlbedoCache& cache, float& albedo) const
  {
    if (!ceil.visible)
      return false;
    if (!ceil.textured)
    {
      albedo = ceil.albedo;
      return true;
    }
    const float rt = fp.r * tile_per_r + tile_tol;
    int32_t i = 0, j = 0;
    if (!offSeams(tile_x[0] + tile_x[1] * fp.x + tile_x[2] * fp.y, rt, i) ||
        !offSeams(tile_y[0] + tile_y[1] * fp.x + tile_y[2] * fp.y, rt, j))
      return false;
    if (ceil.tile_var <= 0.0f)
    {
      albedo = ceil.albedo;
      return true;
    }
    int32_t ci = 0, cj = 0;
    if (!insideCell(cell_x[0] + cell_x[1] * fp.x + cell_x[2] * fp.y, ci) ||
        !insideCell(cell_y[0] + cell_y[1] * fp.x + cell_y[2] * fp.y, cj))
      return false;
    if (i != cache.i || j != cache.j || ci != cache.ci || cj != cache.cj || !cache.valid)
      cache = AlbedoCache{ true, i, j, ci, cj, albedoOfCells(ceil, i, j, ci, cj) };
    albedo = cache.albedo;
    return true;
  }

  //! Sum over the `nsub` sub-samples from `ray` on of the glare of the lamps `near`[0..`nn`),
  //! none of which has a sub-sample on its rectangle: subSampleSum()'s halo_sum, same operations
  //! (the glare of four sub-samples at a time with SSE2, summed in sub-sample order).
  float haloSum(const Ray* ray, int nsub, const ActiveLamp* const* near, int nn) const
  {
    prefetchBelow(ray, nsub);
    float halo_sum = 0.0f;
    int s = 0;
#if CLN_SIM_SSE2
    for (; s + 4 <= nsub; s += 4, ray += 4)
    {
      __m128 qx, qy;
      planeDirection4(ray, qx, qy);
      __m128 halo = _mm_setzero_ps();
      for (int k = 0; k < nn; ++k)
        halo = _mm_add_ps(halo, halo4(*near[k], qx, qy));
      alignas(16) float h[4];
      _mm_store_ps(h, halo);
      for (int i = 0; i < 4; ++i)
        halo_sum += h[i];
    }
#endif
    for (; s < nsub; ++s, ++ray)
    {
      const float qx = (r00 * ray->x + r01 * ray->y + r02) * upright_inv;
      const float qy = (r10 * ray->x + r11 * ray->y + r12) * upright_inv;
      float tube = -1.0f;  // stays: no sub-sample on a rectangle
      float halo = 0.0f;
      for (int k = 0; k < nn; ++k)
        lampAlong(*near[k], qx, qy, tube, halo);
      halo_sum += halo;
    }
    return halo_sum;
  }

  //! pixelSumNear() of a pixel that sees no lamp and whose sub-samples may fall on a seam
  //! (textured, visible ceiling): the seam gains of four sub-samples at a time with SSE2, summed
  //! in sub-sample order with the other sums, as subSampleSum() does.
  float seamPixelSum(const Ray* ray, int nsub, AlbedoCache& cache) const
  {
    prefetchBelow(ray, nsub);
    float seam_sum = 0.0f, cqx = 0.0f, cqy = 0.0f;
    int s = 0;
#if CLN_SIM_SSE2
    const __m128 dz = _mm_set1_ps(ceil.dz), ox4 = _mm_set1_ps(ox), oy4 = _mm_set1_ps(oy);
    for (; s + 4 <= nsub; s += 4, ray += 4)
    {
      __m128 qx, qy;
      planeDirection4(ray, qx, qy);
      const __m128 gain = seamGain4(_mm_add_ps(ox4, _mm_mul_ps(dz, qx)), _mm_add_ps(oy4, _mm_mul_ps(dz, qy)));
      alignas(16) float g[4], x[4], y[4];
      _mm_store_ps(g, gain);
      _mm_store_ps(x, qx);
      _mm_store_ps(y, qy);
      for (int i = 0; i < 4; ++i)
      {
        seam_sum += g[i];
        cqx += x[i];
        cqy += y[i];
      }
    }
#endif
    for (; s < nsub; ++s, ++ray)
    {
      const float qx = (r00 * ray->x + r01 * ray->y + r02) * upright_inv;
      const float qy = (r10 * ray->x + r11 * ray->y + r12) * upright_inv;
      seam_sum += seamGain(ceil, ox + ceil.dz * qx, oy + ceil.dz * qy);
      cqx += qx;
      cqy += qy;
    }
    const float k = ceil.dz / static_cast<float>(nsub);
    float acc = 0.0f + 0.0f;  // subSampleSum(): no tube, no halo
    acc += seam_sum * cachedAlbedo(ox + k * cqx, oy + k * cqy, cache);
    return acc;
  }

#if CLN_SIM_SSE2
  //! The plane directions (as planeDirection() of an upright camera) of the four rays from `ray` on.
  void planeDirection4(const Ray* ray, __m128& qx, __m128& qy) const
  {
    const float* f = &ray->x;
    const __m128 r0 = _mm_loadu_ps(f), r1 = _mm_loadu_ps(f + 4);  // x0 y0 x1 y1, x2 y2 x3 y3
    const __m128 x = _mm_shuffle_ps(r0, r1, _MM_SHUFFLE(2, 0, 2, 0));
    const __m128 y = _mm_shuffle_ps(r0, r1, _MM_SHUFFLE(3, 1, 3, 1));
    const __m128 inv = _mm_set1_ps(upright_inv);
    qx = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(r00), x), _mm_mul_ps(_mm_set1_ps(r01), y)),
                               _mm_set1_ps(r02)),
                    inv);
    qy = _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_set1_ps(r10), x), _mm_mul_ps(_mm_set1_ps(r11), y)),
                               _mm_set1_ps(r12)),
                    inv);
  }

  //! The glare lampAlong() adds for lamp `l` along four directions none of which is on its
  //! rectangle (0 where it adds nothing).
  __m128 halo4(const ActiveLamp& l, __m128 qx, __m128 qy) const
  {
    if (!(l.halo_r2 > 0.0f))
      return _mm_setzero_ps();
    const __m128 dz = _mm_set1_ps(l.dz);
    const __m128 px = _mm_add_ps(_mm_set1_ps(ox), _mm_mul_ps(dz, qx));
    const __m128 py = _mm_add_ps(_mm_set1_ps(oy), _mm_mul_ps(dz, qy));
    __m128 in = _mm_and_ps(_mm_cmpge_ps(px, _mm_set1_ps(l.xmin)), _mm_cmple_ps(px, _mm_set1_ps(l.xmax)));
    in = _mm_and_ps(in, _mm_and_ps(_mm_cmpge_ps(py, _mm_set1_ps(l.ymin)), _mm_cmple_ps(py, _mm_set1_ps(l.ymax))));
    const __m128 dx = _mm_sub_ps(px, _mm_set1_ps(l.cx)), dy = _mm_sub_ps(py, _mm_set1_ps(l.cy));
    const __m128 c = _mm_set1_ps(l.c), sn = _mm_set1_ps(l.s), msn = _mm_set1_ps(-l.s);
    const __m128 a = _mm_add_ps(_mm_mul_ps(c, dx), _mm_mul_ps(sn, dy));
    const __m128 b = _mm_add_ps(_mm_mul_ps(msn, dx), _mm_mul_ps(c, dy));
    const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
    const __m128 zero = _mm_setzero_ps();
    const __m128 ea = _mm_max_ps(_mm_sub_ps(_mm_and_ps(a, abs_mask), _mm_set1_ps(l.hl)), zero);
    const __m128 eb = _mm_max_ps(_mm_sub_ps(_mm_and_ps(b, abs_mask), _mm_set1_ps(l.hw)), zero);
    const __m128 d2 = _mm_add_ps(_mm_mul_ps(ea, ea), _mm_mul_ps(eb, eb));
    const __m128 r2 = _mm_set1_ps(l.halo_r2);
    in = _mm_and_ps(in, _mm_cmplt_ps(d2, r2));
    const __m128 f = _mm_sub_ps(_mm_set1_ps(1.0f), _mm_div_ps(d2, r2));
    return _mm_and_ps(in, _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(l.halo_gain), f), f));
  }

  //! seamGain() at four points (`x`, `y`) (m).
  __m128 seamGain4(__m128 x, __m128 y) const
  {
    const __m128 inv = _mm_set1_ps(ceil.inv_tile), off = _mm_set1_ps(kTileOffset);
    const __m128 tx = _mm_add_ps(_mm_mul_ps(x, inv), off), ty = _mm_add_ps(_mm_mul_ps(y, inv), off);
    const __m128 fx = _mm_sub_ps(tx, _mm_cvtepi32_ps(_mm_cvttps_epi32(tx)));
    const __m128 fy = _mm_sub_ps(ty, _mm_cvtepi32_ps(_mm_cvttps_epi32(ty)));
    const __m128 lo = _mm_set1_ps(ceil.seam_half), hi = _mm_set1_ps(1.0f - ceil.seam_half);
    const __m128 on = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(fx, lo), _mm_cmpgt_ps(fx, hi)),
                                _mm_or_ps(_mm_cmplt_ps(fy, lo), _mm_cmpgt_ps(fy, hi)));
    return _mm_or_ps(_mm_and_ps(on, _mm_set1_ps(ceil.seam_gain)), _mm_andnot_ps(on, _mm_set1_ps(1.0f)));
  }
#endif

#if CLN_SIM_SSE2
  //! backgroundSum() of the four pixels of footprints `fp`[0..4) at once for a textured ceiling
  //! with texture variation: true and `out` = their sums when all four are decided by their
  //! footprints, false (`out` untouched) when one needs its sub-samples. `tile`: null, or the
  //! tile (i, j) whose interior off the seams is known to hold every sub-sample of the four
  //! (blockTile()), whose tests then need not be repeated per pixel.
  bool backgroundSum4(const Footprint* fp, float nf, const int32_t* tile, AlbedoCache& cache, float* out) const
  {
    const __m128 fx = _mm_setr_ps(fp[0].x, fp[1].x, fp[2].x, fp[3].x);
    const __m128 fy = _mm_setr_ps(fp[0].y, fp[1].y, fp[2].y, fp[3].y);
    __m128i ti, tj, ci, cj;
    __m128 ok = inside4(affine4(cell_x, fx, fy), _mm_set1_ps(cell_tol), 0.0f, ci);
    if (tile != nullptr)
    {
      ti = _mm_set1_epi32(tile[0]);
      tj = _mm_set1_epi32(tile[1]);
    }
    else
    {
      const __m128 fr = _mm_setr_ps(fp[0].r, fp[1].r, fp[2].r, fp[3].r);
      const __m128 rt = _mm_add_ps(_mm_mul_ps(fr, _mm_set1_ps(tile_per_r)), _mm_set1_ps(tile_tol));
      ok = _mm_and_ps(ok, inside4(affine4(tile_x, fx, fy), rt, ceil.seam_half, ti));
      ok = _mm_and_ps(ok, inside4(affine4(tile_y, fx, fy), rt, ceil.seam_half, tj));
    }
    ok = _mm_and_ps(ok, inside4(affine4(cell_y, fx, fy), _mm_set1_ps(cell_tol), 0.0f, cj));
    if (_mm_movemask_ps(ok) != 0xf)
      return false;
    alignas(16) int32_t i[4], j[4], ki[4], kj[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(i), ti);
    _mm_store_si128(reinterpret_cast<__m128i*>(j), tj);
    _mm_store_si128(reinterpret_cast<__m128i*>(ki), ci);
    _mm_store_si128(reinterpret_cast<__m128i*>(kj), cj);
    for (int k = 0; k < 4; ++k)
    {
      if (i[k] != cache.i || j[k] != cache.j || ki[k] != cache.ci || kj[k] != cache.cj || !cache.valid)
        cache = AlbedoCache{ true, i[k], j[k], ki[k], kj[k], albedoOfCells(ceil, i[k], j[k], ki[k], kj[k]) };
      out[k] = 0.0f + nf * cache.albedo;
    }
    return true;
  }

  static __m128 affine4(const float* c, __m128 x, __m128 y)
  {
    return _mm_add_ps(_mm_add_ps(_mm_set1_ps(c[0]), _mm_mul_ps(_mm_set1_ps(c[1]), x)), _mm_mul_ps(_mm_set1_ps(c[2]), y));
  }

  //! Lanes where `t` +- `r` lies inside (edge, 1 - edge) of the unit cell floor(t) (= `cell`).
  static __m128 inside4(__m128 t, __m128 r, float edge, __m128i& cell)
  {
    const __m128i ti = _mm_cvttps_epi32(t);
    const __m128 tf = _mm_cvtepi32_ps(ti);
    const __m128 below = _mm_cmplt_ps(t, tf);  // negative non-integers truncate upward
    cell = _mm_add_epi32(ti, _mm_castps_si128(below));
    const __m128 f = _mm_sub_ps(t, _mm_sub_ps(tf, _mm_and_ps(below, _mm_set1_ps(1.0f))));
    return _mm_and_ps(_mm_cmpgt_ps(_mm_sub_ps(f, r), _mm_set1_ps(edge)),
                      _mm_cmplt_ps(_mm_add_ps(f, r), _mm_set1_ps(1.0f - edge)));
  }
#endif

  //! Whether every sub-sample of the block of footprint `bf` lies on one tile (`tile` = its i, j)
  //! off the seams: backgroundSum()'s test, which then holds for each of its pixels.
  bool blockTile(const Footprint& bf, int32_t* tile) const
  {
    if (!textured_background)
      return false;
    const float rt = bf.r * tile_per_r + tile_tol;
    return offSeams(tile_x[0] + tile_x[1] * bf.x + tile_x[2] * bf.y, rt, tile[0]) &&
           offSeams(tile_y[0] + tile_y[1] * bf.x + tile_y[2] * bf.y, rt, tile[1]);
  }

  //! Whether the interval `t` +- `r` (tile units) lies off the seams of one tile; `tile` = its index.
  bool offSeams(float t, float r, int32_t& tile) const
  {
    tile = floorToInt(t);
    const float f = t - static_cast<float>(tile);
    return f - r > ceil.seam_half && f + r < 1.0f - ceil.seam_half;
  }

  //! Whether `c` (fine cell units) is farther than cell_tol from a cell edge; `cell` = its index.
  bool insideCell(float c, int32_t& cell) const
  {
    cell = floorToInt(c);
    const float f = c - static_cast<float>(cell);
    return f > cell_tol && f < 1.0f - cell_tol;
  }

  //! Fast path of pixelSum() for an upright camera: `fp` is the pixel's footprint, `lamps`[0..`nl`)
  //! the lamps that may touch its block, `near` scratch for at least `nl` lamps.
  float fastPixelSum(const Ray* ray, int nsub, const Footprint& fp, const ActiveLamp* const* lamps, int nl,
                     const ActiveLamp** near, AlbedoCache& cache) const
  {
    if (nl == 0)
      return backgroundSum(ray, nsub, fp, cache);
    double qx = 0.0, qy = 0.0, rq = 0.0;
    footprintDirection(fp.x, fp.y, fp.r, qx, qy, rq);
    int nn = 0;
    bool inside = false;
    bool halo_only = true;  // every lamp near: Cover::Halo
    float t = 0.0f;
    for (int k = 0; k < nl; ++k)
    {
      const Cover c = cover(*lamps[k], qx, qy, rq, t);
      if (c == Cover::Miss)
        continue;
      inside = nn == 0 && c == Cover::Inside;
      halo_only = halo_only && c == Cover::Halo;
      near[nn++] = lamps[k];
    }
    if (nn == 0)
      return backgroundSum(ray, nsub, fp, cache);
    if (nn == 1 && inside)
    {
      float tube_sum = 0.0f;  // as pixelSum() adds them
      for (int s = 0; s < nsub; ++s)
        tube_sum += t;
      return tube_sum + 0.0f;
    }
    float albedo = 0.0f;
    if (halo_only && ceilingDecided(fp, cache, albedo))
    {
      // subSampleSum() with every sub-sample on the ceiling off the seams: seam gains sum to nsub
      float acc = 0.0f + haloSum(ray, nsub, near, nn);
      acc += static_cast<float>(nsub) * albedo;
      return acc;
    }
    return pixelSumNear(ray, nsub, near, nn, cache);
  }

  //! Radiance of lamp `l` at `a` (m) along its long axis from its centre: the tube, or a louvre bar.
  static float tubeRadiance(const ActiveLamp& l, float a)
  {
    float t = l.radiance;
    if (l.bars > 0)
    {
      // bar k (1..bars) centred at -hl + k * spacing
      const float pos = (a + l.hl) / l.bar_spacing;
      const float k = std::nearbyint(pos);
      if (k >= 1.0f && k <= static_cast<float>(l.bars) && std::abs(pos - k) * l.bar_spacing <= l.bar_half_width)
        t *= l.bar_level;
    }
    return t;
  }

  //! The lamp styles beyond one louvred tube: the gap between two tubes (`ab` = |across|, m) and a
  //! diffuser's soft edge (`aa` = |along|); `t` is the tube's radiance at that point.
  float styled(const ActiveLamp& l, float t, float aa, float ab) const
  {
    if (l.tubes == 2 && ab < l.gap_half)
      t *= l.gap_level;
    if (l.inv_soft_edge > 0.0f)
    {
      const float f = std::min(1.0f, std::min(l.hl - aa, l.hw - ab) * l.inv_soft_edge);
      t = ceil.albedo + (t - ceil.albedo) * f;
    }
    return t;
  }

  float r00, r01, r02, r10, r11, r12, r20, r21, r22;  //!< world_T_camera rotation
  float ox, oy;                                       //!< camera position (m, world)
  CeilingParams ceil;
  const ActiveLamp* lamps_begin;
  const ActiveLamp* lamps_end;
  //! upright camera (the usual case on a flat floor): every ray has the same world z component
  bool upright;
  float upright_inv;  //!< upright: 1 / that z component
  float spread_q;     //!< upright: max_pixel_spread_ in plane-direction units
  //! fast path, textured ceiling: tile / fine-cell coordinates = c[0] + c[1] x + c[2] y of a
  //! footprint centre (x, y)
  float tile_x[3] = { 0.0f, 0.0f, 0.0f }, tile_y[3] = { 0.0f, 0.0f, 0.0f };
  float cell_x[3] = { 0.0f, 0.0f, 0.0f }, cell_y[3] = { 0.0f, 0.0f, 0.0f };
  bool textured_background = false;  //!< fast path: the ceiling seen has tiles and texture variation
  float tile_per_r = 0.0f;  //!< tile units per unit of footprint radius
  float tile_tol = 0.0f;    //!< slack of seam decisions (tile units)
  size_t ray_row = 0;                 //!< fast path: rays per image row (prefetchBelow())
  const Ray* rays_end = nullptr;      //!< fast path: end of the rays (prefetchBelow())
  float cell_tol = 0.0f;    //!< slack of texture cell decisions (cell units)
};

void CeilingRenderer::render(const CeilingScene& scene, const Eigen::Isometry3d& world_T_camera,
                             const RenderOptions& options, std::mt19937& rng, uint8_t* out, size_t step)
{
  checkRenderArguments(options, world_T_camera, camera_.width, out, step);
  if (options.supersample != supersample_)
    buildRays(options.supersample);  // allocation only when the sampling changes

  active_.clear();
  prepareLamps(scene.lamps, world_T_camera, options);
  prepareLamps(scene.extras, world_T_camera, options);

  Frame frame(world_T_camera, scene, active_, max_pixel_spread_, std::tan(max_half_angle_));
  frame.ray_row = static_cast<size_t>(camera_.width) * static_cast<size_t>(supersample_ * supersample_);
  frame.rays_end = rays_.data() + rays_.size();
  if (frame.upright)
    integrateFast(frame);
  else
    integrate(frame);
  expose(motionBlur(options.motion_blur_px), options, rng, out, step);
}

void CeilingRenderer::renderReference(const CeilingScene& scene, const Eigen::Isometry3d& world_T_camera,
                                      const RenderOptions& options, std::mt19937& rng, uint8_t* out, size_t step)
{
  checkRenderArguments(options, world_T_camera, camera_.width, out, step);
  if (options.supersample != supersample_)
    buildRays(options.supersample);
  active_.clear();
  prepareLamps(scene.lamps, world_T_camera, options);
  prepareLamps(scene.extras, world_T_camera, options);
  integrate(Frame(world_T_camera, scene, active_, max_pixel_spread_, std::tan(max_half_angle_)));
  expose(motionBlur(options.motion_blur_px), options, rng, out, step);
}

void CeilingRenderer::integrateFast(const Frame& frame)
{
  const int n = supersample_;
  const int nsub = n * n;
  const float inv_nsub = 1.0f / static_cast<float>(nsub);
  const int width = camera_.width, height = camera_.height;
  const int blocks_u = (width + kBlock - 1) / kBlock;
  const size_t nact = active_.size();
  float* const rad = buffer_.data();
  Frame::AlbedoCache cache;
  // per block of a row, a list of lamps ended by a null pointer
  const size_t list = nact + 1;
  block_lamps_.resize(static_cast<size_t>(blocks_u) * list);
  block_tiles_.resize(3 * static_cast<size_t>(blocks_u));
  near_lamps_.resize(nact);
  for (int bv = 0; bv * kBlock < height; ++bv)
  {
    // per block of this row: the lamps whose box may hold one of its sub-samples
    for (int bu = 0; bu < blocks_u; ++bu)
    {
      const Footprint& bf = blocks_[static_cast<size_t>(bv) * blocks_u + bu];
      double qx = 0.0, qy = 0.0, rq = 0.0;
      frame.footprintDirection(bf.x, bf.y, bf.r, qx, qy, rq);
      const ActiveLamp** lamps = block_lamps_.data() + bu * list;
      for (const ActiveLamp& l : active_)
        if (frame.mayTouch(l, qx, qy, rq))
          *lamps++ = &l;
      *lamps = nullptr;
      int32_t* tile = block_tiles_.data() + 3 * bu;
      tile[2] = frame.blockTile(bf, tile) ? 1 : 0;
    }
    // pixels in raster order, so that the rays and footprints stream through the cache
    const int v_end = std::min(height, (bv + 1) * kBlock);
    for (int v = bv * kBlock; v < v_end; ++v)
      for (int bu = 0; bu < blocks_u; ++bu)
      {
        const ActiveLamp* const* lamps = block_lamps_.data() + bu * list;
        int nl = 0;
        while (lamps[nl] != nullptr)
          ++nl;
        const int u_end = std::min(width, (bu + 1) * kBlock);
        for (int u = bu * kBlock; u < u_end; ++u)
        {
          const size_t p = static_cast<size_t>(v) * width + u;
#if CLN_SIM_SSE2
          if (nl == 0 && frame.textured_background && u + 4 <= u_end)
          {
            float sums[4];
            const int32_t* tile = block_tiles_.data() + 3 * bu;
            if (frame.backgroundSum4(&footprint_[p], static_cast<float>(nsub), tile[2] != 0 ? tile : nullptr, cache,
                                     sums))
            {
              for (int k = 0; k < 4; ++k)
                rad[p + k] = sums[k] * inv_nsub;
              u += 3;
              continue;
            }
          }
#endif
          rad[p] = frame.fastPixelSum(rays_.data() + p * nsub, nsub, footprint_[p], lamps, nl, near_lamps_.data(),
                                      cache) *
                   inv_nsub;
        }
      }
  }
}

void CeilingRenderer::integrate(const Frame& frame)
{
  const int n = supersample_;
  const int nsub = n * n;
  const float inv_nsub = 1.0f / static_cast<float>(nsub);
  const size_t npix = static_cast<size_t>(camera_.width) * static_cast<size_t>(camera_.height);
  float* const rad = buffer_.data();
  const Ray* ray = rays_.data();
  for (size_t p = 0; p < npix; ++p, ray += nsub)
    rad[p] = frame.pixelSum(ray, nsub) * inv_nsub;
}

const float* CeilingRenderer::motionBlur(const Eigen::Vector2d& blur_px)
{
  // Motion blur: average of sub-exposures shifted along the displacement, centred on the pose.
  const int width = camera_.width, height = camera_.height;
  const size_t npix = static_cast<size_t>(width) * static_cast<size_t>(height);
  float* const rad = buffer_.data();
  const double blur_len = blur_px.norm();
  if (!(blur_len > 1e-3))
    return rad;
  float* const dst = rad + npix;
  const int k = std::min(64, std::max(2, static_cast<int>(std::ceil(blur_len / 0.5)) + 1));
  const float bx = static_cast<float>(blur_px.x());
  const float by = static_cast<float>(blur_px.y());
  const float wk = 1.0f / static_cast<float>(k);
  std::fill(dst, dst + npix, 0.0f);
  for (int e = 0; e < k; ++e)
  {
    // the scene point seen at pixel u during sub-exposure e was at u - shift at the pose's instant
    const float t = static_cast<float>(e) / static_cast<float>(k - 1) - 0.5f;
    addShifted(rad, dst, width, height, -bx * t, -by * t, wk);
  }
  return dst;
}

void CeilingRenderer::expose(const float* src, const RenderOptions& options, std::mt19937& rng, uint8_t* out,
                             size_t step)
{
  // Vignetting, response curve, noise, quantisation.
  const int width = camera_.width, height = camera_.height;
  Exposure e;
  e.gain = static_cast<float>(options.exposure * kGreyPerRadiance * options.contrast);
  e.offset = static_cast<float>(128.0 + options.brightness - 128.0 * options.contrast);
  e.vig = static_cast<float>(options.vignetting);
  e.sigma = static_cast<float>(options.noise_sigma);
  e.var0 = e.sigma * e.sigma;
  e.shot = static_cast<float>(options.shot_noise);
  // one 64-bit seed from the caller's engine per frame (consumed even without noise, so that a
  // sequence of frames draws the same numbers whatever the noise setting)
  const uint64_t seed_hi = static_cast<uint64_t>(rng() & 0xffffffffu);  // two statements: evaluation order
  const uint64_t seed_lo = static_cast<uint64_t>(rng() & 0xffffffffu);
  SplitMix64 noise((seed_hi << 32) | seed_lo);
  const bool noisy = e.sigma > 0.0f || e.shot > 0.0f;
  const float* const gt = gauss_table_.data();
  constexpr float kFrac = 1.0f / 65536.0f;
  float* const nrow = noise_row_.data();
  for (int v = 0; v < height; ++v)
  {
    // the row's standard normal draws first (one per pixel, in raster order): the table lookups
    // stay out of the arithmetic below, which then goes four pixels at a time
    if (noisy)
      for (int u = 0; u < width; ++u)
      {
        const uint32_t r32 = static_cast<uint32_t>(noise.next() >> 32);
        const uint32_t seg = r32 >> 16;
        const float f = static_cast<float>(r32 & 0xffffu) * kFrac;
        nrow[u] = gt[seg] + f * (gt[seg + 1] - gt[seg]);
      }
    exposeRow(e, src + static_cast<size_t>(v) * width, vignette_shape_.data() + static_cast<size_t>(v) * width,
              noisy ? nrow : nullptr, width, out + static_cast<size_t>(v) * step);
  }
}

void CeilingRenderer::exposeRow(const Exposure& e, const float* srow, const float* vrow, const float* nrow, int width,
                                uint8_t* orow)
{
  int u = 0;
#if CLN_SIM_SSE2
  // the scalar loop's operations in its order, four pixels at a time
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), vig = _mm_set1_ps(e.vig);
  const __m128 gain = _mm_set1_ps(e.gain), offset = _mm_set1_ps(e.offset), sigma = _mm_set1_ps(e.sigma);
  const __m128 var0 = _mm_set1_ps(e.var0), shot = _mm_set1_ps(e.shot), top = _mm_set1_ps(255.0f);
  const __m128 half = _mm_set1_ps(0.5f);
  for (; u + 4 <= width; u += 4)
  {
    const __m128 vg = _mm_max_ps(_mm_sub_ps(one, _mm_mul_ps(vig, _mm_loadu_ps(vrow + u))), zero);
    __m128 g = _mm_add_ps(offset, _mm_mul_ps(_mm_mul_ps(gain, vg), _mm_loadu_ps(srow + u)));
    if (nrow != nullptr)
    {
      const __m128 sd = e.shot > 0.0f ? _mm_sqrt_ps(_mm_add_ps(var0, _mm_mul_ps(shot, _mm_max_ps(g, zero)))) : sigma;
      g = _mm_add_ps(g, _mm_mul_ps(sd, _mm_loadu_ps(nrow + u)));
    }
    g = _mm_min_ps(_mm_max_ps(g, zero), top);
    const __m128i q = _mm_cvttps_epi32(_mm_add_ps(g, half));  // 0..255
    const __m128i q8 = _mm_packus_epi16(_mm_packs_epi32(q, q), q);
    const int32_t four = _mm_cvtsi128_si32(q8);
    std::memcpy(orow + u, &four, 4);
  }
#endif
  for (; u < width; ++u)
  {
    const float vg = std::max(0.0f, 1.0f - e.vig * vrow[u]);
    float g = e.offset + e.gain * vg * srow[u];
    if (nrow != nullptr)
    {
      const float sd = e.shot > 0.0f ? std::sqrt(e.var0 + e.shot * std::max(g, 0.0f)) : e.sigma;
      g += sd * nrow[u];
    }
    g = std::clamp(g, 0.0f, 255.0f);
    orow[u] = static_cast<uint8_t>(g + 0.5f);
  }
}

LampTruth projectLamp(const CameraModel& camera, const Eigen::Isometry3d& world_T_camera, const CeilingLamp& lamp)
{
  LampTruth t;
  const Eigen::Isometry3d camera_T_world = world_T_camera.inverse();
  const Eigen::Vector3d centre = camera_T_world * Eigen::Vector3d(lamp.x, lamp.y, lamp.z);
  const Eigen::Vector3d along = camera_T_world.linear() * Eigen::Vector3d(std::cos(lamp.yaw), std::sin(lamp.yaw), 0.0);
  const Eigen::Vector3d across =
      camera_T_world.linear() * Eigen::Vector3d(-std::sin(lamp.yaw), std::cos(lamp.yaw), 0.0);
  if (!(centre.z() > 1e-9))
    return t;  // behind the camera: nothing is seen
  const Point2d n{ centre.x() / centre.z(), centre.y() / centre.z() };
  const Point2d r = camera.normalizedToRectified(n);
  t.u = r.x;
  t.v = r.y;
  // Direction of the projected axis at the centre: derivative of the perspective projection of
  // centre + s * along (exact; the image of a line is a line in the rectified frame).
  const double z = centre.z();
  const double du = camera.pfx * (along.x() * z - centre.x() * along.z()) / (z * z);
  const double dv = camera.pfy * (along.y() * z - centre.y() * along.z()) / (z * z);
  t.theta = normalizeHalfTurn(std::atan2(dv, du));

  auto rectified = [&](const Eigen::Vector3d& pc, Point2d& out) {
    if (!(pc.z() > 1e-9))
      return false;
    out = camera.normalizedToRectified({ pc.x() / pc.z(), pc.y() / pc.z() });
    return true;
  };
  Point2d a0, a1, b0, b1;
  if (rectified(centre - 0.5 * lamp.length * along, a0) && rectified(centre + 0.5 * lamp.length * along, a1))
    t.length_px = std::hypot(a1.x - a0.x, a1.y - a0.y);
  if (rectified(centre - 0.5 * lamp.width * across, b0) && rectified(centre + 0.5 * lamp.width * across, b1))
    t.width_px = std::hypot(b1.x - b0.x, b1.y - b0.y);

  Point2d raw;
  const double w = camera.width, h = camera.height;
  if (projectRaw(camera, centre, raw))
  {
    t.raw_u = raw.x;
    t.raw_v = raw.y;
    t.in_view = raw.x >= -0.5 && raw.x < w - 0.5 && raw.y >= -0.5 && raw.y < h - 0.5;
  }
  t.fully_visible = t.in_view && outlineInImage(camera, centre, along, across, lamp);
  return t;
}

double lampRadianceAt(const CeilingLamp& lamp, double time)
{
  const double depth = std::clamp(lamp.flicker, 0.0, 1.0);
  if (depth <= 0.0 || !(lamp.flicker_rate > 0.0) || !std::isfinite(time))
    return lamp.radiance;
  const double slot = std::floor(time * lamp.flicker_rate);
  // lamp identity from its position (mm), so that neighbouring lamps flicker independently
  const auto mm = [](double v) { return static_cast<int32_t>(std::lround(std::fmod(v * 1000.0, 2.0e9))); };
  const uint32_t h = hashCell(mm(lamp.x) ^ static_cast<int32_t>(slot), mm(lamp.y),
                              static_cast<uint32_t>(static_cast<int64_t>(slot)) * 0x27d4eb2du);
  const double r = static_cast<double>(h >> 8) / 16777215.0;  // 0..1
  return lamp.radiance * (1.0 - depth * r);
}

CeilingLamp exitSign(double x, double y, double z, double yaw)
{
  CeilingLamp l;
  l.x = x;
  l.y = y;
  l.z = z;
  l.yaw = yaw;
  l.length = 0.36;
  l.width = 0.15;
  l.radiance = 0.9;
  l.louvre_bars = 0;
  return l;
}

CeilingLamp skylight(double x, double y, double z, double yaw, double length, double width)
{
  CeilingLamp l;
  l.x = x;
  l.y = y;
  l.z = z;
  l.yaw = yaw;
  l.length = length;
  l.width = width;
  l.radiance = 1.6;
  l.louvre_bars = 0;
  return l;
}

Eigen::Vector2d motionBlurPx(const CameraModel& camera, const Eigen::Isometry3d& camera_start,
                             const Eigen::Isometry3d& camera_end, double plane_z)
{
  // the ceiling point on the start pose's ray through the principal point
  const Eigen::Vector3d o = camera_start.translation();
  const Eigen::Vector3d d = camera_start.linear() * Eigen::Vector3d(0.0, 0.0, 1.0);
  if (!(d.z() > 1e-9) || !(plane_z > o.z()))
    return Eigen::Vector2d::Zero();
  const Eigen::Vector3d w = o + ((plane_z - o.z()) / d.z()) * d;
  const Eigen::Vector3d pc = camera_end.inverse() * w;
  Point2d raw;
  if (!projectRaw(camera, pc, raw))
    return Eigen::Vector2d::Zero();
  return Eigen::Vector2d(raw.x - camera.cx, raw.y - camera.cy);
}

Eigen::Isometry3d upwardCameraMount(double height, double forward_offset, double left_offset)
{
  Eigen::Matrix3d rot;
  // columns: optical x = robot left, optical y = robot backward, optical z = up
  rot << 0.0, -1.0, 0.0,  //
      1.0, 0.0, 0.0,      //
      0.0, 0.0, 1.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rot;
  t.translation() = Eigen::Vector3d(forward_offset, left_offset, height);
  return t;
}

Eigen::Isometry3d upwardCameraPose(double x, double y, double yaw, double camera_z)
{
  Eigen::Isometry3d world_T_base = Eigen::Isometry3d::Identity();
  world_T_base.translation() = Eigen::Vector3d(x, y, 0.0);
  world_T_base.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return world_T_base * upwardCameraMount(camera_z);
}

}  // namespace ceiling_lamp_nav
