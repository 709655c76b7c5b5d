#include "ceiling_lamp_nav/calibration/grid_synth.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace ceiling_lamp_nav
{

namespace
{

// Reflectances of the scene: printed line, board paper, a grey stain hiding a node, the room.
constexpr double kLine = 0.12;
constexpr double kBoard = 0.85;
constexpr double kStain = 0.45;
constexpr double kRoom = 0.30;
constexpr double kStainRadius = 0.3;  // stain radius in spacings (covers the node and its arms)
constexpr double kLineOverhang = 0.5;  // lines run this many spacings past the outer lines

struct BoardScene
{
  GridSpec spec;
  GridImageOptions opt;
  double cos_yaw = 1.0, sin_yaw = 0.0;
  double half_w = 0.0, half_h = 0.0;  // half extent of the outer lines (m)
  std::vector<Point2d> stains;        // board coordinates of the hidden nodes (m)

  // Reflectance seen along the ray of normalized point n.
  double reflectance(const Point2d& n) const
  {
    const double dx = n.x * spec.distance - opt.board_x;
    const double dy = n.y * spec.distance - opt.board_y;
    const double bx = cos_yaw * dx + sin_yaw * dy;   // board frame: rotate by -yaw
    const double by = -sin_yaw * dx + cos_yaw * dy;
    const double margin = opt.board_margin * spec.spacing;
    if (std::abs(bx) > half_w + margin || std::abs(by) > half_h + margin)
      return kRoom;
    for (const Point2d& s : stains)
      if (std::hypot(bx - s.x, by - s.y) < kStainRadius * spec.spacing)
        return kStain;
    const double reach = kLineOverhang * spec.spacing;
    const double half_line = 0.5 * opt.line_width;
    if (std::abs(bx) <= half_w + reach && distanceToLine(by, half_h, spec.rows) < half_line)
      return kLine;
    if (std::abs(by) <= half_h + reach && distanceToLine(bx, half_w, spec.cols) < half_line)
      return kLine;
    return kBoard;
  }

  // Distance from coordinate c to the nearest of `count` lines spaced S apart, centred on 0.
  double distanceToLine(double c, double half, int count) const
  {
    const double k = std::clamp(std::round((c + half) / spec.spacing), 0.0, static_cast<double>(count - 1));
    return std::abs(c - (k * spec.spacing - half));
  }
};

std::vector<Point2d> pickStains(const GridSpec& spec, const GridImageOptions& opt)
{
  std::vector<Point2d> stains;
  const int total = spec.rows * spec.cols;
  const int count = std::clamp(opt.hidden_nodes, 0, total);
  std::vector<int> order(total);
  for (int i = 0; i < total; ++i)
    order[i] = i;
  std::mt19937 rng(opt.seed * 2654435761u + 17u);
  std::shuffle(order.begin(), order.end(), rng);
  for (int i = 0; i < count; ++i)
  {
    const int r = order[i] / spec.cols, c = order[i] % spec.cols;
    stains.push_back({ (c - 0.5 * (spec.cols - 1)) * spec.spacing, (r - 0.5 * (spec.rows - 1)) * spec.spacing });
  }
  return stains;
}

// Mean reflectance over each pixel (supersampled box), CV_64F.
cv::Mat reflectanceImage(const BoardScene& scene, int width, int height, const LensFunction& lens, int ss)
{
  cv::Mat out(height, width, CV_64F);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u)
    {
      double sum = 0.0;
      for (int b = 0; b < ss; ++b)
        for (int a = 0; a < ss; ++a)
        {
          const Point2d raw{ u - 0.5 + (a + 0.5) / ss, v - 0.5 + (b + 0.5) / ss };
          sum += scene.reflectance(lens(raw));
        }
      out.at<double>(v, u) = sum / (ss * ss);
    }
  return out;
}

// Illumination (vignetting, uneven light), sensor gain and noise; 8-bit result.
cv::Mat expose(const cv::Mat& reflectance, const GridImageOptions& opt)
{
  const int w = reflectance.cols, h = reflectance.rows;
  const double ccx = 0.5 * (w - 1), ccy = 0.5 * (h - 1);
  const double corner2 = ccx * ccx + ccy * ccy;
  const double gx = std::cos(0.5), gy = std::sin(0.5);  // direction of the light gradient
  const double span = std::abs(gx) * w + std::abs(gy) * h;
  std::mt19937 rng(opt.seed);
  std::normal_distribution<double> noise(0.0, std::max(0.0, opt.noise_sigma));
  cv::Mat grey(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
    {
      const double du = u - ccx, dv = v - ccy;
      const double vign = 1.0 - opt.vignetting * (du * du + dv * dv) / corner2;
      const double light = 1.0 + opt.light_gradient * (gx * du + gy * dv) / span;
      double value = 250.0 * reflectance.at<double>(v, u) * vign * light;
      if (opt.noise_sigma > 0.0)
        value += noise(rng);
      grey.at<uint8_t>(v, u) = cv::saturate_cast<uint8_t>(value);
    }
  return grey;
}

}  // namespace

cv::Mat renderGridImage(const GridSpec& spec, const CameraModel& lens, const GridImageOptions& options)
{
  const std::string why = lens.validate();
  if (!why.empty())
    throw std::invalid_argument("renderGridImage: lens: " + why);
  return renderGridImage(spec, lens.width, lens.height,
                         [&lens](const Point2d& raw) { return lens.rawToNormalized(raw); }, options);
}

cv::Mat renderGridImage(const GridSpec& spec, int width, int height, const LensFunction& raw_to_normalized,
                        const GridImageOptions& options)
{
  const std::string why = spec.validate();
  if (!why.empty())
    throw std::invalid_argument("renderGridImage: grid: " + why);
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("renderGridImage: image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is not positive");
  BoardScene scene;
  scene.spec = spec;
  scene.opt = options;
  scene.cos_yaw = std::cos(options.board_yaw);
  scene.sin_yaw = std::sin(options.board_yaw);
  scene.half_w = 0.5 * (spec.cols - 1) * spec.spacing;
  scene.half_h = 0.5 * (spec.rows - 1) * spec.spacing;
  scene.stains = pickStains(spec, options);
  cv::Mat refl = reflectanceImage(scene, width, height, raw_to_normalized, std::max(1, options.supersample));
  if (options.blur_sigma > 0.0)
    cv::GaussianBlur(refl, refl, cv::Size(0, 0), options.blur_sigma, options.blur_sigma, cv::BORDER_REPLICATE);
  return expose(refl, options);
}

}  // namespace ceiling_lamp_nav
