// LampPipeline: the per-frame vision path of the nodelet, the offline pipeline and detect_lamps.
// Frames are drawn here (bright rectangles on a dark ceiling, a distortion-free camera).
#include "ceiling_lamp_nav/vision/lamp_pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{
constexpr int kW = 352, kH = 288;

CameraModel pinhole(int w = kW, int h = kH)
{
  CameraModel m;
  m.width = w;
  m.height = h;
  m.fx = m.fy = m.pfx = m.pfy = 300.0 * w / kW;
  m.cx = m.pcx = 0.5 * (w - 1);
  m.cy = m.pcy = 0.5 * (h - 1);
  return m;
}

//! A grey ceiling with lamps: (u, v, length, width, angle) in px.
struct Rect
{
  double u, v, length, width, theta;
};

std::vector<uint8_t> drawMono(const std::vector<Rect>& lamps, int w = kW, int h = kH, std::size_t step = kW)
{
  std::vector<uint8_t> px(step * h, 40);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (const Rect& r : lamps)
      {
        const double dx = x - r.u, dy = y - r.v, c = std::cos(r.theta), s = std::sin(r.theta);
        if (std::abs(c * dx + s * dy) <= 0.5 * r.length && std::abs(-s * dx + c * dy) <= 0.5 * r.width)
          px[y * step + x] = 230;
      }
  return px;
}

std::vector<uint8_t> toYuyv(const std::vector<uint8_t>& mono)
{
  std::vector<uint8_t> out(mono.size() * 2);
  for (std::size_t i = 0; i < mono.size(); ++i)
  {
    out[2 * i] = mono[i];
    out[2 * i + 1] = 128;
  }
  return out;
}

const std::vector<Rect> kTwoLamps = { { 120.0, 100.0, 140.0, 35.0, 0.3 }, { 250.0, 190.0, 140.0, 35.0, -0.2 } };
}  // namespace

TEST(LampPipeline, PackedMono8IsReadInPlaceAndOtherEncodingsGiveTheSameLamps)
{
  const std::vector<uint8_t> mono = drawMono(kTwoLamps);
  LampPipeline a;
  const std::vector<LampDetection> from_mono =
      a.process(FrameView{ PixelFormat::Mono8, mono.data(), kW, kH, kW }, pinhole(), 1.0, std::nullopt);
  ASSERT_EQ(from_mono.size(), 2u);
  EXPECT_TRUE(a.lastFrame().in_place);
  EXPECT_EQ(a.lastView().data, mono.data());

  const std::vector<uint8_t> yuyv = toYuyv(mono);
  LampPipeline b;
  const std::vector<LampDetection> from_yuyv =
      b.process(FrameView{ PixelFormat::Yuyv, yuyv.data(), kW, kH, 2 * kW }, pinhole(), 1.0, std::nullopt);
  EXPECT_FALSE(b.lastFrame().in_place);
  ASSERT_EQ(from_yuyv.size(), from_mono.size());
  for (std::size_t i = 0; i < from_mono.size(); ++i)
  {
    EXPECT_EQ(from_yuyv[i].u, from_mono[i].u);
    EXPECT_EQ(from_yuyv[i].v, from_mono[i].v);
    EXPECT_EQ(from_yuyv[i].theta, from_mono[i].theta);
  }

  // Padded rows: converted once (the detector reads packed rows), same lamps.
  const std::vector<uint8_t> padded = drawMono(kTwoLamps, kW, kH, kW + 16);
  LampPipeline c;
  const std::vector<LampDetection> from_padded =
      c.process(FrameView{ PixelFormat::Mono8, padded.data(), kW, kH, kW + 16 }, pinhole(), 1.0, std::nullopt);
  EXPECT_FALSE(c.lastFrame().in_place);
  ASSERT_EQ(from_padded.size(), from_mono.size());
  EXPECT_EQ(from_padded[0].u, from_mono[0].u);
}

TEST(LampPipeline, LampShapesFromTheFallbackOrTheMapAndTheCameraHeight)
{
  LampPipeline p;
  const CameraModel cam = pinhole();
  EXPECT_TRUE(p.shapesFor(cam, std::nullopt).empty());  // no size, no distance
  p.setFallbackShape(1.2, 0.3, 2.5);
  auto s = p.shapesFor(cam, std::nullopt);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_DOUBLE_EQ(s[0].length_px, 1.2 / 2.5 * 300.0);
  EXPECT_DOUBLE_EQ(s[0].width_px, 0.3 / 2.5 * 300.0);

  p.setMapLampSizes({ { 1.2, 0.3 }, { 0.6, 0.6 } }, 2.9);
  EXPECT_TRUE(p.shapeFromMap());
  EXPECT_TRUE(p.shapesFor(cam, std::nullopt).empty()) << "map sizes need the camera height";
  s = p.shapesFor(cam, 0.4);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(s[0].length_px, 1.2 / 2.5 * 300.0);
  EXPECT_DOUBLE_EQ(s[1].length_px, 0.6 * (s[0].length_px / 1.2));
  EXPECT_TRUE(p.shapesFor(cam, 3.0).empty()) << "camera above the lamps";

  const std::vector<uint8_t> mono = drawMono(kTwoLamps);
  p.process(FrameView{ PixelFormat::Mono8, mono.data(), kW, kH, kW }, cam, 1.0, 0.4);
  EXPECT_TRUE(p.lastFrame().recovery_on);
  EXPECT_EQ(p.currentShapes().size(), 2u);
  p.process(FrameView{ PixelFormat::Mono8, mono.data(), kW, kH, kW }, cam, 2.0, std::nullopt);
  EXPECT_FALSE(p.lastFrame().recovery_on);
}

TEST(LampPipeline, TracksLastAcrossFramesAndRestartOnANewSizeOrTimeGoingBack)
{
  const std::vector<uint8_t> mono = drawMono(kTwoLamps);
  const FrameView frame{ PixelFormat::Mono8, mono.data(), kW, kH, kW };
  LampPipeline p;
  const uint32_t first = p.process(frame, pinhole(), 1.0, std::nullopt).at(0).track_id;
  EXPECT_EQ(p.lastFrame().tracks_started, 2u);
  EXPECT_EQ(p.process(frame, pinhole(), 1.1, std::nullopt).at(0).track_id, first);
  EXPECT_EQ(p.lastFrame().tracks_started, 0u);
  const uint32_t after_jump = p.process(frame, pinhole(), 0.5, std::nullopt).at(0).track_id;
  EXPECT_NE(after_jump, first) << "time went back: the tracks restart";

  const std::vector<uint8_t> small = drawMono({ { 60.0, 50.0, 70.0, 18.0, 0.3 } }, 176, 144, 176);
  const auto lamps = p.process(FrameView{ PixelFormat::Mono8, small.data(), 176, 144, 176 }, pinhole(176, 144), 0.6,
                               std::nullopt);
  ASSERT_EQ(lamps.size(), 1u);
  EXPECT_GT(lamps[0].track_id, after_jump) << "a new resolution restarts the tracks";
}

TEST(LampPipeline, AFrameThatDoesNotMatchItsCameraIsRefused)
{
  const std::vector<uint8_t> mono = drawMono(kTwoLamps);
  LampPipeline p;
  EXPECT_THROW(p.process(FrameView{ PixelFormat::Mono8, mono.data(), kW, kH, kW }, pinhole(176, 144), 1.0, std::nullopt),
               std::invalid_argument);
}
