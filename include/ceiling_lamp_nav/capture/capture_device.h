#pragma once
//! @file capture_device.h
//! @brief What CaptureSession needs of a camera: the running format, a dequeued frame, a control's
//! range, and the device operations (V4l2Camera implements them; tests implement a fake). ROS-free.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ceiling_lamp_nav/capture/pixel_format.h"

namespace ceiling_lamp_nav
{

//! @brief Range of a V4L2 control (VIDIOC_QUERYCTRL), device units.
struct ControlRange
{
  uint32_t id = 0;
  std::string name;
  int32_t minimum = 0;
  int32_t maximum = 0;
  int32_t step = 1;
  int32_t default_value = 0;
};

//! @brief The format the device actually runs (drivers may adjust what was asked).
struct CaptureFormat
{
  uint32_t width = 0;
  uint32_t height = 0;
  uint32_t bytes_per_line = 0;  //!< row stride of a buffer, bytes
  uint32_t size_image = 0;      //!< bytes of a full frame
  PixelFormat format = PixelFormat::Yuyv;
  uint32_t fourcc = 0;
  double frame_rate = 0.0;  //!< frames/s the driver reports (0 when it does not say)
};

//! @brief A dequeued frame; valid until releaseFrame() (or the next waitFrame()).
struct CapturedFrame
{
  const uint8_t* data = nullptr;
  size_t bytes = 0;  //!< bytes used in the buffer
  uint32_t index = 0;
  uint32_t sequence = 0;  //!< driver frame counter (gaps = frames dropped by the driver)
  double timestamp = 0.0;  //!< driver stamp, s (clock given by timestamp_monotonic)
  bool timestamp_monotonic = false;  //!< stamp is CLOCK_MONOTONIC (start of exposure or end of frame)
  double dequeue_monotonic = 0.0;    //!< CLOCK_MONOTONIC when dequeued, s
  bool error_flag = false;           //!< V4L2_BUF_FLAG_ERROR: the data may be corrupt
};

//! @brief A capture device as CaptureSession drives it. Every failure throws std::runtime_error
//! naming the device, what failed and what the user can do. Not thread-safe: one thread uses it.
class CaptureDevice
{
public:
  virtual ~CaptureDevice() = default;

  //! @brief Card and driver name ("UVC Camera (046d:0825) / uvcvideo").
  virtual const std::string& description() const = 0;
  //! @brief Sets the first of `preferred` that the device offers at width x height (pixels) and asks
  //! for frame_rate (frames/s; 0 = leave it); stops streaming first. Returns what the driver chose.
  virtual CaptureFormat setFormat(uint32_t width, uint32_t height, double frame_rate,
                                  const std::vector<PixelFormat>& preferred) = 0;
  //! @brief Allocates n buffers and starts streaming.
  virtual void startStreaming(unsigned n_buffers) = 0;
  //! @brief Blocks up to timeout s for a frame; false on timeout; throws when the device fails. The
  //! frame must be given back with releaseFrame().
  virtual bool waitFrame(double timeout, CapturedFrame& frame) = 0;
  //! @brief Requeues the buffer of a frame from waitFrame().
  virtual void releaseFrame(const CapturedFrame& frame) = 0;
  //! @brief Range of a control (V4L2 control id), nullopt when the device has none.
  virtual std::optional<ControlRange> queryControl(uint32_t id) const = 0;
  //! @brief Current value of a control, device units.
  virtual int32_t getControl(uint32_t id) const = 0;
  //! @brief Sets a control (the caller clamps to its range).
  virtual void setControl(uint32_t id, int32_t value) = 0;
  //! @brief Switches auto exposure off and returns the manual exposure control, nullopt when the
  //! device has none.
  virtual std::optional<ControlRange> enableManualExposure() = 0;
};

}  // namespace ceiling_lamp_nav
