//! @file fuzz_detector.cpp
//! @brief libFuzzer target: the lamp detector on arbitrary frames, the way the vision nodelet
//! feeds it: frame geometry checked (checkFrameGeometry), luminance extracted
//! (extractLuminance), then LampDetector::detect. The input chooses the encoding, the size
//! (1..352 x 1..288), the row padding, a step or data size that is wrong on purpose, the fill
//! (the input's bytes, all bright, all dark, stripes), the lens (plumb_bob coefficients), the
//! threshold mode, the morphology radius and the expected lamp size and shapes.

#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/vision/lamp_detector.h"
#include "fuzz_input.h"

#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <vector>

using namespace ceiling_lamp_nav;
using ceiling_lamp_nav::fuzz::FuzzInput;

namespace
{

struct Frame
{
  PixelFormat format = PixelFormat::Mono8;
  uint32_t width = 0, height = 0, step = 0;
  std::vector<uint8_t> data;
};

Frame makeFrame(FuzzInput& in)
{
  static const PixelFormat kFormats[] = { PixelFormat::Mono8, PixelFormat::Uyvy, PixelFormat::Yuyv,
                                          PixelFormat::Rgb8, PixelFormat::Bgr8 };
  Frame f;
  f.format = kFormats[in.byte() % 5];
  f.width = static_cast<uint32_t>(in.range(1, 352));
  f.height = static_cast<uint32_t>(in.range(1, 288));
  const uint32_t row = f.width * static_cast<uint32_t>(bytesPerPixel(f.format));
  const uint8_t step_kind = in.byte();
  f.step = row + (step_kind % 8);
  if (step_kind >= 250)
    f.step = row - 1;  // a step shorter than a row: must be refused
  size_t size = static_cast<size_t>(f.step) * f.height;
  if (in.byte() >= 250)
    size = size > 0 ? size - 1 : 0;  // data shorter than step * height: must be refused
  f.data.resize(size);
  const uint8_t fill = in.byte() % 4;
  const std::string pixels = fill == 0 ? in.rest() : std::string();
  for (size_t i = 0; i < size; ++i)
  {
    if (fill == 0)
      f.data[i] = pixels.empty() ? 0 : static_cast<uint8_t>(pixels[i % pixels.size()]);
    else if (fill == 1)
      f.data[i] = 255;
    else if (fill == 2)
      f.data[i] = 0;
    else
      f.data[i] = ((i / f.step) / 8) % 2 ? 250 : 20;
  }
  return f;
}

CameraModel makeCamera(FuzzInput& in, int width, int height)
{
  CameraModel c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.94 * width + 1.0;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  c.k1 = in.number(0.5);
  c.k2 = in.number(0.2);
  c.p1 = in.number(0.01);
  c.p2 = in.number(0.01);
  c.pfx = c.pfy = 0.85 * c.fx;
  c.pcx = c.cx;
  c.pcy = c.cy;
  return c;
}

void configure(FuzzInput& in, LampDetector& detector)
{
  LampDetectorParams p;
  const uint8_t mode = in.byte();
  p.adaptive_threshold = mode & 1;
  p.threshold = in.byte();
  p.morphology_radius = (mode >> 1) % 4;
  p.area_from_geometry = mode & 8;
  p.pair_tubes = mode & 16;
  detector.setParams(p);
  if (mode & 32)
  {
    ExpectedLampSize e;
    e.min_area = 20.0 + in.byte() * 10.0;
    e.max_area = e.min_area * (1.0 + in.byte() / 16.0);
    e.min_aspect = 1.0 + in.byte() / 32.0;
    e.max_aspect = e.min_aspect * (1.0 + in.byte() / 32.0);
    detector.setExpectedLampSize(e);
  }
  else
    detector.setExpectedLampSize(std::nullopt);
  if (mode & 64)
    detector.setLampShapes({ { 10.0 + in.byte(), 3.0 + in.byte() % 40 }, { 20.0 + in.byte(), 5.0 + in.byte() % 40 } });
  else
    detector.setLampShape(std::nullopt);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
  FuzzInput in(data, size);
  CameraModel camera;
  LampDetector detector;
  {
    FuzzInput head(data, size < 16 ? size : 16);
    camera = makeCamera(head, 1, 1);  // size set below
    configure(head, detector);
  }
  FuzzInput body(size > 16 ? data + 16 : data, size > 16 ? size - 16 : 0);
  const Frame f = makeFrame(body);
  const std::string why = checkFrameGeometry(f.format, f.width, f.height, f.step, f.data.size());
  const uint32_t row = f.width * static_cast<uint32_t>(bytesPerPixel(f.format));
  const bool packed422 = f.format == PixelFormat::Uyvy || f.format == PixelFormat::Yuyv;
  const bool broken = f.step < row || f.data.size() < static_cast<size_t>(f.step) * f.height ||
                      (packed422 && f.width % 2 == 1);
  if (broken != !why.empty())
    std::abort();  // checkFrameGeometry and the frame disagree
  if (!why.empty())
    return 0;
  std::vector<uint8_t> gray(static_cast<size_t>(f.width) * f.height);
  extractLuminance(f.format, f.data.data(), f.width, f.height, f.step, gray.data(), f.width);
  camera.width = static_cast<int>(f.width);
  camera.height = static_cast<int>(f.height);
  camera.fx = camera.fy = 0.94 * f.width + 1.0;
  camera.pfx = camera.pfy = 0.85 * camera.fx;
  camera.cx = camera.pcx = 0.5 * (f.width - 1.0);
  camera.cy = camera.pcy = 0.5 * (f.height - 1.0);
  if (!camera.validate().empty())
    return 0;
  detector.setCamera(camera);
  const GrayView view{ gray.data(), static_cast<int>(f.width), static_cast<int>(f.height), f.width };
  std::vector<LampDetection> lamps;
  detector.detect(view, lamps);
  // a frame of another size than the camera's must be refused, never read out of bounds
  if (f.height > 1)
  {
    const GrayView smaller{ gray.data(), static_cast<int>(f.width), static_cast<int>(f.height) - 1, f.width };
    try
    {
      detector.detect(smaller, lamps);
      std::abort();
    }
    catch (const std::invalid_argument&)
    {
    }
  }
  return 0;
}
