#pragma once
//! @file fake_uvc_device.h
//! @brief A fake UVC webcam behind the V4l2Io interface (test support, ROS-free): it plays the ioctl
//! sequence of the uvcvideo driver (QUERYCAP, ENUM_FMT, ENUM_FRAMESIZES, S_FMT/G_FMT adjusted to
//! the nearest size the camera has, G_PARM/S_PARM to the nearest frame interval, REQBUFS, QUERYBUF,
//! mmap, QBUF/DQBUF with sequence numbers and monotonic start-of-exposure stamps, STREAMON/OFF,
//! QUERYCTRL/G_CTRL/S_CTRL for brightness, contrast, exposure auto/absolute) and takes scripted
//! faults: unplug (the node disappears, open descriptors get ENODEV and POLLERR|POLLHUP), replug
//! (the node comes back), an errno for the next calls of an ioctl, poll or open (EINTR, EIO...),
//! stalls, frames flagged corrupt, short or dropped by the driver, a driver clock offset, and a
//! driver that answers S_FMT with another format.
//!
//! Time: in simulated mode (the default) the device has its own clock that only poll() and
//! advance() move; poll() jumps to the next frame, so tests never sleep and run exactly the same
//! every time. In real-time mode the clock is CLOCK_MONOTONIC and poll() really waits (for tests
//! of the threaded ROS layer). Thread-safe.

#include <linux/videodev2.h>

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ceiling_lamp_nav/capture/v4l2_io.h"

namespace ceiling_lamp_nav
{
namespace testing_support
{

//! @brief One pixel format of the fake camera and its discrete frame sizes.
struct FakeFormat
{
  uint32_t fourcc = V4L2_PIX_FMT_YUYV;
  std::vector<std::pair<uint32_t, uint32_t>> sizes;  //!< width, height (pixels)
};

//! @brief What the fake camera is.
struct FakeUvcConfig
{
  std::string path = "/dev/video_fake_uvc";
  std::string card = "Fake UVC Camera (cln:0001)";
  std::string driver = "uvcvideo";
  //! @brief In ENUM_FMT order; S_FMT of a fourcc not listed answers the first (as uvcvideo does).
  std::vector<FakeFormat> formats{
      {V4L2_PIX_FMT_YUYV, {{160, 120}, {176, 144}, {320, 240}, {352, 288}, {640, 480}}},
      {V4L2_PIX_FMT_MJPEG, {{640, 480}, {1280, 720}}}};
  //! @brief Frame rates the camera has (frames/s); S_PARM picks the nearest.
  std::vector<double> frame_rates{30.0, 15.0, 10.0, 6.0, 5.0, 3.0};
  double initial_frame_rate = 30.0;
  uint32_t max_buffers = 32;   //!< REQBUFS clamps the count to this
  uint32_t row_padding = 0;    //!< bytes added to each row (bytesperline > width * bpp)
  double latency = 0.03;       //!< s between a frame's start of exposure (its stamp) and its dequeue
  double clock_offset = 0.0;   //!< s added to the driver's stamps (the classic webcam clock bug)
  bool monotonic_stamps = true;  //!< false: V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN
  //! @brief When set, S_FMT answers this fourcc whatever is asked (a driver that ignores the request).
  std::optional<uint32_t> forced_fourcc;
  //! @brief Background luminance per unit of manual exposure (levels); auto exposure holds 128.
  double gain = 0.8;
  bool real_time = false;  //!< see the file comment
  double start_time = 1000.0;  //!< s, the simulated clock at construction
};

//! @brief Which call a scripted errno applies to.
enum class FakeCall
{
  Open,
  Poll,
  Ioctl,
};

//! @brief What is done to a frame the camera produces (scripted, in order).
enum class FakeFrameFault
{
  None,
  Corrupt,  //!< delivered with V4L2_BUF_FLAG_ERROR
  Short,    //!< delivered with a quarter of the bytes
  Dropped,  //!< not delivered (the sequence number skips it)
};

//! @brief The fake camera (see the file comment).
class FakeUvcDevice final : public V4l2Io
{
public:
  explicit FakeUvcDevice(FakeUvcConfig config = FakeUvcConfig());
  ~FakeUvcDevice() override;

  // --- V4l2Io ---
  int stat(const std::string& path, struct stat& st) override;
  int open(const std::string& path, int flags) override;
  int close(int fd) override;
  int ioctl(int fd, unsigned long request, void* arg) override;
  void* mmap(size_t length, int prot, int flags, int fd, off_t offset) override;
  int munmap(void* addr, size_t length) override;
  int poll(pollfd* fds, nfds_t n, int timeout_ms) override;
  double monotonicNow() override;

  // --- scripted faults ---
  //! @brief The device disappears: its node is gone (ENOENT), open descriptors poll
  //! POLLERR|POLLHUP and every ioctl on them fails with ENODEV; mappings stay valid until munmap.
  void unplug();
  //! @brief The node comes back (a new device instance: streaming, buffers and controls reset).
  void replug();
  //! @brief The next `count` calls of `call` (for Ioctl: of `request`; 0 = any ioctl) fail with `err`.
  void failNext(FakeCall call, int err, int count = 1, unsigned long request = 0);
  //! @brief The camera sends nothing for `seconds` from now (a stalled sensor or USB link).
  void stall(double seconds);
  //! @brief The next `count` frames the camera produces get `fault`.
  void faultFrames(FakeFrameFault fault, int count = 1);
  //! @brief Offset of the driver's stamps from CLOCK_MONOTONIC from now on, s.
  void setClockOffset(double seconds);
  //! @brief S_FMT answers this fourcc from now on (nullopt: the driver behaves).
  void forceFourcc(std::optional<uint32_t> fourcc);
  //! @brief Simulated mode: moves the clock on (the time a test's caller would sleep).
  void advance(double seconds);

  // --- what happened ---
  bool present() const;
  //! @brief Descriptors open, buffers mapped, buffers allocated (REQBUFS) right now.
  int openDescriptors() const;
  int mappedBuffers() const;
  int allocatedBuffers() const;
  bool streaming() const;
  //! @brief Frames produced / delivered by DQBUF / lost because no buffer was queued.
  uint64_t framesProduced() const;
  uint64_t framesDelivered() const;
  uint64_t framesOverrun() const;
  //! @brief Names of the ioctls called, in order ("VIDIOC_QUERYCAP", ...).
  std::vector<std::string> ioctlLog() const;
  void clearLog();
  //! @brief The true start of exposure (CLOCK_MONOTONIC, s) of the frame of `sequence` in the
  //! current stream; nullopt when unknown.
  std::optional<double> trueCaptureTime(uint32_t sequence) const;
  //! @brief Current value of a control (V4L2 id); nullopt when the camera has none.
  std::optional<int32_t> control(uint32_t id) const;
  //! @brief The current format (G_FMT's answer).
  v4l2_pix_format format() const;
  //! @brief The current frame rate, frames/s.
  double frameRate() const;

private:
  struct Buffer;
  struct Handle
  {
    uint64_t generation = 0;  // the device instance it was opened on
  };
  struct Control
  {
    v4l2_queryctrl query{};
    int32_t value = 0;
  };
  struct Mapping
  {
    std::shared_ptr<std::vector<uint8_t>> memory;
    size_t length = 0;
  };

  void resetInstance();
  void initControls();
  bool takeFault(FakeCall call, unsigned long request);
  double nowLocked() const;
  void produceUntil(double t);
  void produceFrame(double t);
  void fillImage(std::vector<uint8_t>& data);
  double period() const;
  int handleIoctl(unsigned long request, void* arg);
  int doFormatIoctl(unsigned long request, v4l2_format& f);
  int doStream(unsigned long request, int type);
  int doSetFormat(v4l2_format& f);
  int doParm(unsigned long request, v4l2_streamparm& p);
  int doReqbufs(v4l2_requestbuffers& r);
  int doQuerybuf(v4l2_buffer& b);
  int doQbuf(v4l2_buffer& b);
  int doDqbuf(v4l2_buffer& b);
  int doQueryctrl(v4l2_queryctrl& q);
  int doControl(unsigned long request, v4l2_control& c);
  int doEnumFramesizes(v4l2_frmsizeenum& e);
  void fillBufferInfo(size_t index, v4l2_buffer& b) const;
  const FakeFormat* findFormat(uint32_t fourcc) const;
  int pollLocked(std::unique_lock<std::mutex>& lock, pollfd& p, int timeout_ms);

  FakeUvcConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  double sim_now_;
  bool present_ = true;
  uint64_t generation_ = 1;
  int next_fd_ = 100;
  std::map<int, Handle> handles_;
  std::map<const void*, Mapping> mappings_;

  struct Fault
  {
    FakeCall call;
    unsigned long request;
    int err;
    int count;
  };
  std::deque<Fault> faults_;
  std::deque<FakeFrameFault> frame_faults_;

  // the device instance (reset by replug)
  v4l2_pix_format pix_{};
  double frame_rate_ = 30.0;
  std::map<uint32_t, Control> controls_;
  std::vector<std::unique_ptr<Buffer>> buffers_;
  std::deque<size_t> queued_, done_;
  bool streaming_ = false;
  double next_frame_ = 0.0;  // s, ready time of the next frame the sensor produces
  uint32_t sequence_ = 0;
  std::map<uint32_t, double> capture_times_;

  uint64_t produced_ = 0, delivered_ = 0, overrun_ = 0;
  std::vector<std::string> log_;
};

//! @brief The name of an ioctl request ("VIDIOC_DQBUF"), "0x..." for one the fake does not know.
std::string ioctlName(unsigned long request);

}  // namespace testing_support
}  // namespace ceiling_lamp_nav
