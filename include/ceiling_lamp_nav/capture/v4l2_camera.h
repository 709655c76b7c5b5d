#pragma once
//! @file v4l2_camera.h
//! @brief A V4L2 webcam: format and frame interval, mmap streaming, blocking frame wait, controls.
//! ROS-free. Every failure throws std::runtime_error naming the device, the ioctl, strerror(errno)
//! and what the user can do.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <optional>
#include <string>
#include <vector>

#include "ceiling_lamp_nav/capture/capture_device.h"
#include "ceiling_lamp_nav/capture/pixel_format.h"
#include "ceiling_lamp_nav/capture/v4l2_io.h"

struct v4l2_format;

namespace ceiling_lamp_nav
{

//! @brief The V4L2 fourcc for a pixel format (only Mono8/Yuyv/Uyvy are capture formats).
std::optional<uint32_t> fourccOf(PixelFormat f);
//! @brief "YUYV" etc. for log messages.
std::string fourccToString(uint32_t fourcc);
//! @brief CLOCK_MONOTONIC now, s.
double monotonicNow();
//! @brief Age of one frame at its dequeue time, s: the driver's stamp when it is monotonic and
//! plausible (0 <= age < max_age), otherwise fallback_latency. A single frame cannot tell an offset
//! driver clock from a slow one: streams use FrameAgeEstimator (frame_age.h), which can.
double frameAge(const CapturedFrame& f, double fallback_latency, double max_age = 1.0);

//! @brief Opens a V4l2Camera on `device` (CaptureSession's default device factory); throws
//! std::runtime_error as the constructor does.
std::unique_ptr<CaptureDevice> openV4l2Camera(const std::string& device);
//! @brief Opens a V4l2Camera on `device` through `io` (a fake device in tests).
std::unique_ptr<CaptureDevice> openV4l2CameraWithIo(const std::string& device, std::shared_ptr<V4l2Io> io);

//! @brief One V4L2 capture device. Not thread-safe: use it from one thread (the capture thread).
class V4l2Camera final : public CaptureDevice
{
public:
  //! @brief Opens the device and checks it can capture and stream; throws std::runtime_error.
  //! Every system call goes through `io` (the kernel's by default).
  explicit V4l2Camera(const std::string& device, std::shared_ptr<V4l2Io> io = systemV4l2Io());
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  const std::string& device() const { return device_; }
  //! @brief Card and driver name from VIDIOC_QUERYCAP ("UVC Camera (046d:0825) / uvcvideo").
  const std::string& description() const override { return description_; }

  //! @brief The fourccs the device offers (VIDIOC_ENUM_FMT).
  std::vector<uint32_t> offeredFourccs() const;
  //! @brief The discrete frame sizes (width, height; pixels) the device offers for a fourcc
  //! (VIDIOC_ENUM_FRAMESIZES; empty when the driver does not enumerate discrete sizes).
  std::vector<std::pair<uint32_t, uint32_t>> offeredSizes(uint32_t fourcc) const;
  //! @brief Sets the first of `preferred` that the device offers at width x height and asks for
  //! frame_rate (frames/s; 0 = leave it); stops streaming first. Returns what the driver chose: the
  //! driver may adjust the size (the nearest it has) and, when it answers with another of the
  //! preferred formats than the one asked, that format is used; when it answers with one that is not
  //! wanted, the next preferred offered format is tried.
  CaptureFormat setFormat(uint32_t width, uint32_t height, double frame_rate,
                          const std::vector<PixelFormat>& preferred) override;
  const CaptureFormat& format() const { return format_; }

  //! @brief Allocates and mmaps n buffers and starts streaming.
  void startStreaming(unsigned n_buffers) override;
  //! @brief Stops streaming and unmaps the buffers (no-op when not streaming).
  void stopStreaming();
  bool streaming() const { return streaming_; }

  //! @brief Blocks up to timeout s for a frame; false on timeout. Throws when the device fails
  //! (unplugged: ENODEV). The frame must be given back with releaseFrame().
  bool waitFrame(double timeout, CapturedFrame& frame) override;
  //! @brief Requeues the buffer of a frame from waitFrame().
  void releaseFrame(const CapturedFrame& frame) override;

  //! @brief Range of a control, nullopt when the device has none (or it is disabled).
  std::optional<ControlRange> queryControl(uint32_t id) const override;
  int32_t getControl(uint32_t id) const override;
  //! @brief Sets a control (clamped to its range by the caller); throws on failure.
  void setControl(uint32_t id, int32_t value) override;

  //! @brief Switches auto exposure off (V4L2_CID_EXPOSURE_AUTO = manual, when present) and returns
  //! the manual exposure control: V4L2_CID_EXPOSURE_ABSOLUTE, else V4L2_CID_EXPOSURE; nullopt when
  //! the device has neither.
  std::optional<ControlRange> enableManualExposure() override;

private:
  //! ioctl retried on EINTR: 0, or -1 with errno.
  int retryIoctl(unsigned long request, void* arg) const;
  void xioctl(unsigned long request, void* arg, const char* name) const;
  void checkCapabilities();
  //! S_FMT of one fourcc; the driver's answer in `fmt`.
  void trySetFormat(uint32_t fourcc, uint32_t width, uint32_t height, v4l2_format& fmt);
  double setFrameRate(double frame_rate);
  [[noreturn]] void fail(const char* ioctl_name, int err, const std::string& hint) const;

  struct Buffer
  {
    void* start = nullptr;
    size_t length = 0;
  };
  std::shared_ptr<V4l2Io> io_;
  std::string device_;
  std::string description_;
  int fd_ = -1;
  CaptureFormat format_;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
  bool has_timeperframe_ = false;
};

}  // namespace ceiling_lamp_nav
