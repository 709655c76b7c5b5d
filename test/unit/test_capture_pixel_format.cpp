// Unit tests of the pixel formats: encoding names, geometry checks and one-pass luminance
// extraction for every encoding, with and without row padding.
#include "ceiling_lamp_nav/capture/pixel_format.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cstdint>
#include <random>
#include <vector>

using namespace ceiling_lamp_nav;

namespace
{

// A random frame of `f` with rows `step` bytes apart; padding bytes hold a marker (0xEE) so a
// reader that strays into them shows up in the luminance.
std::vector<uint8_t> randomFrame(PixelFormat f, int width, int height, size_t step, uint32_t seed)
{
  std::vector<uint8_t> buf(step * static_cast<size_t>(height), 0xEE);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  const size_t row = static_cast<size_t>(width) * static_cast<size_t>(bytesPerPixel(f));
  for (int v = 0; v < height; ++v)
    for (size_t i = 0; i < row; ++i)
      buf[static_cast<size_t>(v) * step + i] = static_cast<uint8_t>(byte(rng));
  return buf;
}

// Reference luminance, computed pixel by pixel from the definition of each format.
uint8_t referenceLuma(PixelFormat f, const std::vector<uint8_t>& buf, size_t step, int u, int v)
{
  const uint8_t* row = buf.data() + static_cast<size_t>(v) * step;
  switch (f)
  {
    case PixelFormat::Mono8:
      return row[u];
    case PixelFormat::Uyvy:  // U Y0 V Y1: Y0 at byte 1, Y1 at byte 3 of each pair
      return row[(u / 2) * 4 + 1 + 2 * (u % 2)];
    case PixelFormat::Yuyv:  // Y0 U Y1 V: Y0 at byte 0, Y1 at byte 2
      return row[(u / 2) * 4 + 2 * (u % 2)];
    default:
      break;
  }
  ADD_FAILURE() << "no reference for this format";
  return 0;
}

struct Case
{
  PixelFormat format;
  int width, height;
  size_t padding;  // bytes after each row
};

class LuminanceTest : public ::testing::TestWithParam<Case>
{
};

}  // namespace

TEST(PixelFormat, ParsesTheRosNames)
{
  EXPECT_EQ(parseEncoding("mono8"), PixelFormat::Mono8);
  EXPECT_EQ(parseEncoding("8UC1"), PixelFormat::Mono8);
  EXPECT_EQ(parseEncoding("yuv422"), PixelFormat::Uyvy);
  EXPECT_EQ(parseEncoding("yuv422_yuy2"), PixelFormat::Yuyv);
  EXPECT_EQ(parseEncoding("rgb8"), PixelFormat::Rgb8);
  EXPECT_EQ(parseEncoding("bgr8"), PixelFormat::Bgr8);
  EXPECT_FALSE(parseEncoding("mono16").has_value());
  EXPECT_FALSE(parseEncoding("bayer_rggb8").has_value());
  EXPECT_FALSE(parseEncoding("rgba8").has_value());
  EXPECT_FALSE(parseEncoding("").has_value());
  EXPECT_FALSE(parseEncoding("MONO8").has_value());
  for (PixelFormat f : { PixelFormat::Mono8, PixelFormat::Uyvy, PixelFormat::Yuyv, PixelFormat::Rgb8, PixelFormat::Bgr8 })
    EXPECT_EQ(parseEncoding(toEncoding(f)), f);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Mono8), 1);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Uyvy), 2);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Yuyv), 2);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Rgb8), 3);
  EXPECT_EQ(bytesPerPixel(PixelFormat::Bgr8), 3);
}

TEST(PixelFormat, AcceptsWellFormedFrames)
{
  EXPECT_EQ(checkFrameGeometry(PixelFormat::Mono8, 352, 288, 352, 352 * 288), "");
  EXPECT_EQ(checkFrameGeometry(PixelFormat::Mono8, 352, 288, 360, 360 * 288), "");
  EXPECT_EQ(checkFrameGeometry(PixelFormat::Uyvy, 352, 288, 704, 704 * 288), "");
  EXPECT_EQ(checkFrameGeometry(PixelFormat::Rgb8, 5, 3, 16, 16 * 3 + 7), "");  // extra data is fine
}

TEST(PixelFormat, RejectsZeroSize)
{
  const std::string w = checkFrameGeometry(PixelFormat::Mono8, 0, 288, 0, 0);
  EXPECT_NE(w.find("zero image size"), std::string::npos) << w;
  const std::string h = checkFrameGeometry(PixelFormat::Rgb8, 352, 0, 1056, 0);
  EXPECT_NE(h.find("zero image size"), std::string::npos) << h;
}

TEST(PixelFormat, RejectsStepSmallerThanARow)
{
  const std::string m = checkFrameGeometry(PixelFormat::Mono8, 352, 288, 351, 351 * 288);
  EXPECT_NE(m.find("step 351 is smaller than a row"), std::string::npos) << m;
  // A step right for mono8 is too small for 2 bytes per pixel.
  const std::string u = checkFrameGeometry(PixelFormat::Uyvy, 352, 288, 352, 352 * 288);
  EXPECT_NE(u.find("smaller than a row"), std::string::npos) << u;
  EXPECT_NE(u.find("704"), std::string::npos) << u;
  const std::string r = checkFrameGeometry(PixelFormat::Bgr8, 10, 10, 29, 29 * 10);
  EXPECT_NE(r.find("smaller than a row"), std::string::npos) << r;
}

TEST(PixelFormat, RejectsShortData)
{
  const std::string s = checkFrameGeometry(PixelFormat::Mono8, 352, 288, 352, 352 * 288 - 1);
  EXPECT_NE(s.find("data holds 101375 bytes"), std::string::npos) << s;
  EXPECT_NE(s.find("101376"), std::string::npos) << s;
  // The padded last row counts: step*height is what a row-by-row reader may touch.
  EXPECT_NE(checkFrameGeometry(PixelFormat::Mono8, 10, 2, 16, 26), "");
}

TEST(PixelFormat, RejectsOddWidthFor422)
{
  for (PixelFormat f : { PixelFormat::Uyvy, PixelFormat::Yuyv })
  {
    const std::string s = checkFrameGeometry(f, 351, 288, 702, 702 * 288);
    EXPECT_NE(s.find("odd width 351"), std::string::npos) << s;
  }
  EXPECT_EQ(checkFrameGeometry(PixelFormat::Mono8, 351, 288, 351, 351 * 288), "");
}

TEST(PixelFormat, HugeDimensionsDoNotOverflow)
{
  // width*bpp and step*height computed in 64 bits: no wrap-around makes these look valid.
  EXPECT_NE(checkFrameGeometry(PixelFormat::Rgb8, 0x80000000u, 2, 0xFFFFFFFFu, 1000), "");
  EXPECT_NE(checkFrameGeometry(PixelFormat::Mono8, 0xFFFFFFFFu, 0xFFFFFFFFu, 0xFFFFFFFFu, 1000), "");
}

TEST_P(LuminanceTest, MatchesTheDefinition)
{
  const Case c = GetParam();
  const size_t step = static_cast<size_t>(c.width) * static_cast<size_t>(bytesPerPixel(c.format)) + c.padding;
  const std::vector<uint8_t> src = randomFrame(c.format, c.width, c.height, step, 7u + static_cast<uint32_t>(c.width));
  ASSERT_EQ(checkFrameGeometry(c.format, static_cast<uint32_t>(c.width), static_cast<uint32_t>(c.height),
                               static_cast<uint32_t>(step), src.size()),
            "");
  // Destination with its own padding, which must stay untouched.
  const size_t dst_step = static_cast<size_t>(c.width) + 5;
  std::vector<uint8_t> dst(dst_step * static_cast<size_t>(c.height), 0x5A);
  extractLuminance(c.format, src.data(), c.width, c.height, step, dst.data(), dst_step);

  if (c.format == PixelFormat::Rgb8 || c.format == PixelFormat::Bgr8)
  {
    // OpenCV's BT.601 conversion is the reference for colour frames.
    const cv::Mat in(c.height, c.width, CV_8UC3, const_cast<uint8_t*>(src.data()), step);
    cv::Mat ref;
    cv::cvtColor(in, ref, c.format == PixelFormat::Rgb8 ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
    int worst = 0;
    for (int v = 0; v < c.height; ++v)
      for (int u = 0; u < c.width; ++u)
        worst = std::max(worst, std::abs(int(dst[v * dst_step + u]) - int(ref.at<uint8_t>(v, u))));
    EXPECT_LE(worst, 1) << "luma differs from cv::cvtColor by " << worst << " grey levels";
  }
  else
  {
    for (int v = 0; v < c.height; ++v)
      for (int u = 0; u < c.width; ++u)
        ASSERT_EQ(dst[v * dst_step + u], referenceLuma(c.format, src, step, u, v)) << "at u=" << u << " v=" << v;
  }
  for (int v = 0; v < c.height; ++v)
    for (size_t u = static_cast<size_t>(c.width); u < dst_step; ++u)
      ASSERT_EQ(dst[v * dst_step + u], 0x5A) << "destination padding written at row " << v;
}

INSTANTIATE_TEST_SUITE_P(
    AllEncodings, LuminanceTest,
    ::testing::Values(Case{ PixelFormat::Mono8, 352, 288, 0 }, Case{ PixelFormat::Mono8, 37, 11, 13 },
                      Case{ PixelFormat::Uyvy, 352, 288, 0 }, Case{ PixelFormat::Uyvy, 38, 9, 6 },
                      Case{ PixelFormat::Yuyv, 176, 144, 0 }, Case{ PixelFormat::Yuyv, 40, 7, 3 },
                      Case{ PixelFormat::Rgb8, 640, 480, 0 }, Case{ PixelFormat::Rgb8, 33, 17, 1 },
                      Case{ PixelFormat::Bgr8, 352, 288, 0 }, Case{ PixelFormat::Bgr8, 31, 5, 64 }));

TEST(Luminance, ColourOfKnownGreysAndPrimaries)
{
  // Pure greys map to themselves; primaries to their BT.601 weights (0.299, 0.587, 0.114).
  const uint8_t rgb[] = { 0, 0, 0, 255, 255, 255, 128, 128, 128, 255, 0, 0, 0, 255, 0, 0, 0, 255 };
  uint8_t y[6];
  extractLuminance(PixelFormat::Rgb8, rgb, 6, 1, sizeof(rgb), y, 6);
  EXPECT_EQ(y[0], 0);
  EXPECT_EQ(y[1], 255);
  EXPECT_EQ(y[2], 128);
  EXPECT_EQ(y[3], 76);   // 0.299 * 255 = 76.2
  EXPECT_EQ(y[4], 150);  // 0.587 * 255 = 149.7
  EXPECT_EQ(y[5], 29);   // 0.114 * 255 = 29.1
  uint8_t y_bgr[6];
  extractLuminance(PixelFormat::Bgr8, rgb, 6, 1, sizeof(rgb), y_bgr, 6);
  EXPECT_EQ(y_bgr[3], 29);  // the same bytes read as BGR: the first channel is blue
  EXPECT_EQ(y_bgr[5], 76);
}

TEST(Luminance, Uyvy422KnownBytes)
{
  const uint8_t uyvy[] = { 10, 20, 30, 40, 50, 60, 70, 80 };  // U Y0 V Y1 U Y2 V Y3
  uint8_t y[4];
  extractLuminance(PixelFormat::Uyvy, uyvy, 4, 1, 8, y, 4);
  EXPECT_EQ(y[0], 20);
  EXPECT_EQ(y[1], 40);
  EXPECT_EQ(y[2], 60);
  EXPECT_EQ(y[3], 80);
  extractLuminance(PixelFormat::Yuyv, uyvy, 4, 1, 8, y, 4);  // Y0 U Y1 V
  EXPECT_EQ(y[0], 10);
  EXPECT_EQ(y[1], 30);
  EXPECT_EQ(y[2], 50);
  EXPECT_EQ(y[3], 70);
}

TEST(Luminance, NeverReadsPastStepTimesHeight)
{
  // Exactly step*height bytes on the heap (valgrind/ASan builds would catch an over-read; here
  // the last row's padding is absent and the result must still be right).
  const int w = 6, h = 3;
  const size_t step = 3 * w + 2;
  std::vector<uint8_t> src(step * h - 2);  // last row without its padding
  for (size_t i = 0; i < src.size(); ++i)
    src[i] = static_cast<uint8_t>(i);
  std::vector<uint8_t> dst(w * h);
  extractLuminance(PixelFormat::Rgb8, src.data(), w, h, step, dst.data(), w);
  const cv::Mat in(h, w, CV_8UC3, src.data(), step);
  cv::Mat ref;
  cv::cvtColor(in, ref, cv::COLOR_RGB2GRAY);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      EXPECT_NEAR(dst[v * w + u], ref.at<uint8_t>(v, u), 1);
}
