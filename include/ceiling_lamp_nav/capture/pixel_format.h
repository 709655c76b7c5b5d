#pragma once
//! @file pixel_format.h
//! @brief Webcam pixel formats and one-pass luminance extraction (ROS-free).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief Encodings accepted on camera/image_raw (ROS names in parseEncoding()).
enum class PixelFormat
{
  Mono8,  //!< "mono8"
  Uyvy,   //!< "yuv422" (U Y0 V Y1), the ROS name for UYVY
  Yuyv,   //!< "yuv422_yuy2" (Y0 U Y1 V)
  Rgb8,   //!< "rgb8"
  Bgr8,   //!< "bgr8"
};

//! @brief The format for a ROS encoding string, or nullopt when not supported.
std::optional<PixelFormat> parseEncoding(const std::string& encoding);
//! @brief The ROS encoding string of a format ("mono8", "yuv422", ...).
const char* toEncoding(PixelFormat f);
//! @brief Human-readable list of the accepted encodings (for error messages).
const char* supportedEncodings();
//! @brief Bytes per pixel of a row (2 for the 4:2:2 formats).
int bytesPerPixel(PixelFormat f);

//! @brief A non-owning view of an 8-bit luminance image with row stride.
struct GrayView
{
  const uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  size_t step = 0;  //!< bytes between rows (>= width)
  const uint8_t* row(int v) const { return data + static_cast<size_t>(v) * step; }
};

//! @brief Empty when a frame of this geometry can be read safely; otherwise what is wrong
//! (zero size, step smaller than a row, data shorter than step*height, odd width for 4:2:2).
std::string checkFrameGeometry(PixelFormat f, uint32_t width, uint32_t height, uint32_t step, size_t data_size);

//! @brief Luminance of every pixel in one pass into dst (dst_step >= width). For Mono8 this is a
//! row copy; callers read Mono8 frames with step == width in place instead.
void extractLuminance(PixelFormat f, const uint8_t* src, int width, int height, size_t src_step, uint8_t* dst,
                      size_t dst_step);

}  // namespace ceiling_lamp_nav
