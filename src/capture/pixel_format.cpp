#include "ceiling_lamp_nav/capture/pixel_format.h"

#include <cstring>
#include <sstream>

namespace ceiling_lamp_nav
{

std::optional<PixelFormat> parseEncoding(const std::string& encoding)
{
  // "8UC1" is what cv_bridge and some drivers write for a plain grey frame; it is mono8 bytes.
  if (encoding == "mono8" || encoding == "8UC1")
    return PixelFormat::Mono8;
  if (encoding == "yuv422")
    return PixelFormat::Uyvy;
  if (encoding == "yuv422_yuy2")
    return PixelFormat::Yuyv;
  if (encoding == "rgb8")
    return PixelFormat::Rgb8;
  if (encoding == "bgr8")
    return PixelFormat::Bgr8;
  return std::nullopt;
}

const char* toEncoding(PixelFormat f)
{
  switch (f)
  {
    case PixelFormat::Mono8:
      return "mono8";
    case PixelFormat::Uyvy:
      return "yuv422";
    case PixelFormat::Yuyv:
      return "yuv422_yuy2";
    case PixelFormat::Rgb8:
      return "rgb8";
    case PixelFormat::Bgr8:
      return "bgr8";
  }
  return "unknown";
}

const char* supportedEncodings()
{
  return "mono8, yuv422 (UYVY), yuv422_yuy2 (YUYV), rgb8, bgr8";
}

int bytesPerPixel(PixelFormat f)
{
  switch (f)
  {
    case PixelFormat::Mono8:
      return 1;
    case PixelFormat::Uyvy:
    case PixelFormat::Yuyv:
      return 2;
    case PixelFormat::Rgb8:
    case PixelFormat::Bgr8:
      return 3;
  }
  return 1;
}

std::string checkFrameGeometry(PixelFormat f, uint32_t width, uint32_t height, uint32_t step, size_t data_size)
{
  std::ostringstream why;
  if (width == 0 || height == 0)
  {
    why << "zero image size " << width << "x" << height;
    return why.str();
  }
  if ((f == PixelFormat::Uyvy || f == PixelFormat::Yuyv) && (width % 2) != 0)
  {
    why << "odd width " << width << " for " << toEncoding(f) << " (4:2:2 pixels come in pairs)";
    return why.str();
  }
  const uint64_t row_bytes = static_cast<uint64_t>(width) * static_cast<uint64_t>(bytesPerPixel(f));
  if (static_cast<uint64_t>(step) < row_bytes)
  {
    why << "step " << step << " is smaller than a row (" << width << " px x " << bytesPerPixel(f)
        << " bytes = " << row_bytes << " bytes for " << toEncoding(f) << ")";
    return why.str();
  }
  const uint64_t needed = static_cast<uint64_t>(step) * static_cast<uint64_t>(height);
  if (static_cast<uint64_t>(data_size) < needed)
  {
    why << "data holds " << data_size << " bytes, step*height = " << step << "*" << height << " = " << needed
        << " needed";
    return why.str();
  }
  return {};
}

namespace
{

// Each row loop below is a plain indexed loop over restrict pointers with no branches, which GCC
// and Clang vectorize at -O3 (the deinterleaving loads become shuffles).

void lumaRow422(const uint8_t* __restrict src, uint8_t* __restrict dst, int width, int y_offset)
{
  const uint8_t* s = src + y_offset;
  const size_t n = static_cast<size_t>(width);
  for (size_t x = 0; x < n; ++x)
    dst[x] = s[2 * x];
}

// BT.601 luma with OpenCV's fixed-point coefficients (cvtColor RGB2GRAY: 14-bit shift, rounded),
// so the result equals cv::cvtColor's.
constexpr uint32_t kR2Y = 4899, kG2Y = 9617, kB2Y = 1868, kShift = 14, kRound = 1u << (kShift - 1);

// The 3-byte deinterleave needs SSSE3 shuffles, which the baseline x86-64 target lacks; the
// clones let the loader pick the widest vector unit of the robot's CPU at run time.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define CLN_LUMA_CLONES __attribute__((target_clones("default", "ssse3", "avx2")))
#else
#define CLN_LUMA_CLONES
#endif

template <uint32_t C0, uint32_t C2>
inline void lumaRowRgbImpl(const uint8_t* __restrict src, uint8_t* __restrict dst, int width)
{
  const size_t n = static_cast<size_t>(width);
  for (size_t x = 0; x < n; ++x)
  {
    const uint32_t a = src[3 * x], g = src[3 * x + 1], b = src[3 * x + 2];
    dst[x] = static_cast<uint8_t>((a * C0 + g * kG2Y + b * C2 + kRound) >> kShift);
  }
}

CLN_LUMA_CLONES void lumaRowRgb(const uint8_t* __restrict src, uint8_t* __restrict dst, int width)
{
  lumaRowRgbImpl<kR2Y, kB2Y>(src, dst, width);
}

CLN_LUMA_CLONES void lumaRowBgr(const uint8_t* __restrict src, uint8_t* __restrict dst, int width)
{
  lumaRowRgbImpl<kB2Y, kR2Y>(src, dst, width);
}

}  // namespace

void extractLuminance(PixelFormat f, const uint8_t* src, int width, int height, size_t src_step, uint8_t* dst,
                      size_t dst_step)
{
  if (width <= 0 || height <= 0)
    return;
  const size_t w = static_cast<size_t>(width);
  if (f == PixelFormat::Mono8 && src_step == w && dst_step == w)
  {
    std::memcpy(dst, src, w * static_cast<size_t>(height));
    return;
  }
  for (int v = 0; v < height; ++v)
  {
    const uint8_t* s = src + static_cast<size_t>(v) * src_step;
    uint8_t* d = dst + static_cast<size_t>(v) * dst_step;
    switch (f)
    {
      case PixelFormat::Mono8:
        std::memcpy(d, s, w);
        break;
      case PixelFormat::Uyvy:  // U Y0 V Y1
        lumaRow422(s, d, width, 1);
        break;
      case PixelFormat::Yuyv:  // Y0 U Y1 V
        lumaRow422(s, d, width, 0);
        break;
      case PixelFormat::Rgb8:
        lumaRowRgb(s, d, width);
        break;
      case PixelFormat::Bgr8:
        lumaRowBgr(s, d, width);
        break;
    }
  }
}

}  // namespace ceiling_lamp_nav
