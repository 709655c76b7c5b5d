#include "ceiling_lamp_nav/capture/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace ceiling_lamp_nav
{
namespace
{
const char* kListHint = "list the cameras with `ls /dev/video*` or `v4l2-ctl --list-devices` and set ~device";

std::string cstr(const uint8_t* s, size_t n)
{
  size_t len = 0;
  while (len < n && s[len] != 0)
    ++len;
  return std::string(reinterpret_cast<const char*>(s), len);
}
}  // namespace

std::optional<uint32_t> fourccOf(PixelFormat f)
{
  switch (f)
  {
    case PixelFormat::Mono8:
      return V4L2_PIX_FMT_GREY;
    case PixelFormat::Yuyv:
      return V4L2_PIX_FMT_YUYV;
    case PixelFormat::Uyvy:
      return V4L2_PIX_FMT_UYVY;
    case PixelFormat::Rgb8:
    case PixelFormat::Bgr8:
      break;
  }
  return std::nullopt;
}

std::string fourccToString(uint32_t fourcc)
{
  std::string s;
  for (int i = 0; i < 4; ++i)
  {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

double monotonicNow()
{
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double frameAge(const CapturedFrame& f, double fallback_latency, double max_age)
{
  if (f.timestamp_monotonic && f.timestamp > 0.0)
  {
    const double age = f.dequeue_monotonic - f.timestamp;
    if (age >= 0.0 && age < max_age)
      return age;
  }
  return fallback_latency;
}

std::unique_ptr<CaptureDevice> openV4l2Camera(const std::string& device)
{
  return std::make_unique<V4l2Camera>(device);
}

std::unique_ptr<CaptureDevice> openV4l2CameraWithIo(const std::string& device, std::shared_ptr<V4l2Io> io)
{
  return std::make_unique<V4l2Camera>(device, std::move(io));
}

void V4l2Camera::fail(const char* ioctl_name, int err, const std::string& hint) const
{
  std::ostringstream s;
  s << device_ << ": " << ioctl_name << " failed: " << std::strerror(err);
  if (err == ENODEV || err == ENXIO)
    s << " (the camera was unplugged or reset; is the webcam plugged in? ls /dev/video*)";
  if (!hint.empty())
    s << " (" << hint << ")";
  throw std::runtime_error(s.str());
}

int V4l2Camera::retryIoctl(unsigned long request, void* arg) const
{
  int r;
  do
    r = io_->ioctl(fd_, request, arg);
  while (r == -1 && errno == EINTR);
  return r;
}

void V4l2Camera::xioctl(unsigned long request, void* arg, const char* name) const
{
  if (retryIoctl(request, arg) == -1)
    fail(name, errno, "");
}

V4l2Camera::V4l2Camera(const std::string& device, std::shared_ptr<V4l2Io> io)
  : io_(io ? std::move(io) : systemV4l2Io()), device_(device)
{
  struct stat st{};
  if (io_->stat(device_, st) == -1)
  {
    const int err = errno;
    throw std::runtime_error(device_ + ": cannot open: " + std::strerror(err) +
                             " (is the webcam plugged in? " + kListHint + ")");
  }
  if (!S_ISCHR(st.st_mode))
    throw std::runtime_error(device_ + ": not a video device (not a character device; " + kListHint + ")");
  fd_ = io_->open(device_, O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd_ == -1)
  {
    const int err = errno;
    std::string hint = kListHint;
    if (err == EACCES || err == EPERM)
      hint = "add your user to the 'video' group: sudo usermod -aG video $USER, then log in again";
    else if (err == EBUSY)
      hint = "another program holds the camera: fuser " + device_;
    throw std::runtime_error(device_ + ": cannot open: " + std::strerror(err) + " (" + hint + ")");
  }
  try
  {
    checkCapabilities();
  }
  catch (...)
  {
    io_->close(fd_);
    fd_ = -1;
    throw;
  }
}

void V4l2Camera::checkCapabilities()
{
  v4l2_capability cap{};
  if (retryIoctl(VIDIOC_QUERYCAP, &cap) == -1)
  {
    const int err = errno;
    if (err == ENOTTY || err == EINVAL)
      throw std::runtime_error(device_ + ": VIDIOC_QUERYCAP failed: " + std::strerror(err) +
                               " (this is not a V4L2 video device; " + kListHint + ")");
    fail("VIDIOC_QUERYCAP", err, kListHint);
  }
  const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
  description_ = cstr(cap.card, sizeof(cap.card)) + " / " + cstr(cap.driver, sizeof(cap.driver));
  if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
  {
    std::string what = (caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) ? "only multi-planar capture, which is not supported"
                                                                : "no video capture";
    throw std::runtime_error(device_ + " (" + description_ + "): VIDIOC_QUERYCAP: the device offers " + what +
                             " (UVC webcams usually have a second node for metadata: try the other " +
                             "/dev/videoN; v4l2-ctl --list-devices)");
  }
  if (!(caps & V4L2_CAP_STREAMING))
    throw std::runtime_error(device_ + " (" + description_ +
                             "): VIDIOC_QUERYCAP: the device does not support streaming I/O (mmap), "
                             "which this driver needs");
}

V4l2Camera::~V4l2Camera()
{
  try
  {
    stopStreaming();
  }
  catch (const std::exception&)
  {
    // The device may be gone; the buffers are unmapped by stopStreaming() before it can throw.
  }
  if (fd_ != -1)
    io_->close(fd_);
}

std::vector<uint32_t> V4l2Camera::offeredFourccs() const
{
  std::vector<uint32_t> out;
  for (uint32_t i = 0;; ++i)
  {
    v4l2_fmtdesc d{};
    d.index = i;
    d.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (retryIoctl(VIDIOC_ENUM_FMT, &d) == -1)
    {
      if (errno != EINVAL)
        fail("VIDIOC_ENUM_FMT", errno, "");
      break;  // EINVAL: past the last format
    }
    out.push_back(d.pixelformat);
  }
  return out;
}

std::vector<std::pair<uint32_t, uint32_t>> V4l2Camera::offeredSizes(uint32_t fourcc) const
{
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t i = 0;; ++i)
  {
    v4l2_frmsizeenum e{};
    e.index = i;
    e.pixel_format = fourcc;
    if (retryIoctl(VIDIOC_ENUM_FRAMESIZES, &e) == -1)
    {
      if (errno != EINVAL)
        fail("VIDIOC_ENUM_FRAMESIZES", errno, "");
      break;
    }
    if (e.type != V4L2_FRMSIZE_TYPE_DISCRETE)
      break;  // stepwise or continuous: any size in a range, the driver adjusts S_FMT to it
    out.emplace_back(e.discrete.width, e.discrete.height);
  }
  return out;
}

CaptureFormat V4l2Camera::setFormat(uint32_t width, uint32_t height, double frame_rate,
                                    const std::vector<PixelFormat>& preferred)
{
  stopStreaming();
  const std::vector<uint32_t> offered = offeredFourccs();
  auto wantedFourcc = [&](uint32_t fcc) -> std::optional<PixelFormat> {
    for (PixelFormat p : preferred)
      if (fourccOf(p) == fcc)
        return p;
    return std::nullopt;
  };
  std::string off, want, answers;
  for (uint32_t o : offered)
    off += (off.empty() ? "" : " ") + fourccToString(o);
  for (PixelFormat p : preferred)
  {
    const auto fcc = fourccOf(p);
    if (!fcc)
      continue;
    want += (want.empty() ? "" : " ") + fourccToString(*fcc);
    if (std::find(offered.begin(), offered.end(), *fcc) == offered.end())
      continue;
    v4l2_format fmt{};
    trySetFormat(*fcc, width, height, fmt);
    // Drivers answer S_FMT with what they can do; another wanted format is as good as the one asked.
    const auto got = wantedFourcc(fmt.fmt.pix.pixelformat);
    if (!got)
    {
      answers += "; asked " + fourccToString(*fcc) + ", the driver chose " + fourccToString(fmt.fmt.pix.pixelformat);
      continue;
    }
    CaptureFormat f;
    f.width = fmt.fmt.pix.width;
    f.height = fmt.fmt.pix.height;
    f.format = *got;
    f.fourcc = fmt.fmt.pix.pixelformat;
    const uint32_t min_line = f.width * static_cast<uint32_t>(bytesPerPixel(*got));
    f.bytes_per_line = std::max(fmt.fmt.pix.bytesperline, min_line);
    f.size_image = std::max(fmt.fmt.pix.sizeimage, f.bytes_per_line * f.height);
    if (f.width == 0 || f.height == 0)
      throw std::runtime_error(device_ + ": VIDIOC_S_FMT: the driver answered a " + std::to_string(f.width) + "x" +
                               std::to_string(f.height) + " image (driver bug; reconnect the camera)");
    f.frame_rate = setFrameRate(frame_rate);
    format_ = f;
    return f;
  }
  throw std::runtime_error(device_ + " (" + description_ + "): none of the wanted pixel formats [" + want +
                           "] is offered (the device offers [" + off + "]" + answers +
                           "; compressed-only cameras (MJPG) are not supported)");
}

void V4l2Camera::trySetFormat(uint32_t fourcc, uint32_t width, uint32_t height, v4l2_format& fmt)
{
  fmt = v4l2_format{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = width;
  fmt.fmt.pix.height = height;
  fmt.fmt.pix.pixelformat = fourcc;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (retryIoctl(VIDIOC_S_FMT, &fmt) == -1)
    fail("VIDIOC_S_FMT", errno,
         "cannot set " + fourccToString(fourcc) + " " + std::to_string(width) + "x" + std::to_string(height) +
             "; is the camera in use by another program? list its sizes with v4l2-ctl -d " + device_ +
             " --list-formats-ext");
}

double V4l2Camera::setFrameRate(double frame_rate)
{
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (retryIoctl(VIDIOC_G_PARM, &parm) == -1)
  {
    if (errno == ENODEV || errno == ENXIO)
      fail("VIDIOC_G_PARM", errno, "");
    return 0.0;  // the driver does not report frame intervals
  }
  has_timeperframe_ = (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME) != 0;
  if (has_timeperframe_ && frame_rate > 0.0)
  {
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<uint32_t>(std::lround(frame_rate * 1000.0));
    xioctl(VIDIOC_S_PARM, &parm, "VIDIOC_S_PARM");
  }
  const auto& tpf = parm.parm.capture.timeperframe;
  if (tpf.numerator > 0 && tpf.denominator > 0)
    return static_cast<double>(tpf.denominator) / static_cast<double>(tpf.numerator);
  return 0.0;
}

void V4l2Camera::startStreaming(unsigned n_buffers)
{
  if (streaming_)
    return;
  if (format_.width == 0)
    throw std::runtime_error(device_ + ": startStreaming before setFormat (a programming error)");
  v4l2_requestbuffers req{};
  req.count = std::max(2u, n_buffers);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  xioctl(VIDIOC_REQBUFS, &req, "VIDIOC_REQBUFS");
  if (req.count < 2)
    throw std::runtime_error(device_ + ": VIDIOC_REQBUFS: the driver granted " + std::to_string(req.count) +
                             " buffer(s), at least 2 are needed (is the camera memory exhausted? reconnect it)");
  try
  {
    for (uint32_t i = 0; i < req.count; ++i)
    {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      xioctl(VIDIOC_QUERYBUF, &b, "VIDIOC_QUERYBUF");
      void* p = io_->mmap(b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, b.m.offset);
      if (p == MAP_FAILED)
        fail("mmap", errno, "out of memory or the driver refuses mmap");
      buffers_.push_back(Buffer{p, b.length});
      xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
    }
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    xioctl(VIDIOC_STREAMON, &type, "VIDIOC_STREAMON");
    streaming_ = true;
  }
  catch (...)
  {
    streaming_ = true;  // so that stopStreaming() releases what was allocated
    stopStreaming();
    throw;
  }
}

void V4l2Camera::stopStreaming()
{
  if (!streaming_)
    return;
  streaming_ = false;
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  const bool off_ok = retryIoctl(VIDIOC_STREAMOFF, &type) == 0;
  const int off_err = errno;
  for (Buffer& b : buffers_)
    io_->munmap(b.start, b.length);
  buffers_.clear();
  v4l2_requestbuffers req{};
  req.count = 0;
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  (void)retryIoctl(VIDIOC_REQBUFS, &req);  // frees the driver's buffers; harmless when it fails
  if (!off_ok && off_err != ENODEV)
    fail("VIDIOC_STREAMOFF", off_err, "");
}

bool V4l2Camera::waitFrame(double timeout, CapturedFrame& frame)
{
  if (!streaming_)
    throw std::runtime_error(device_ + ": waitFrame while not streaming (a programming error)");
  pollfd p{};
  p.fd = fd_;
  p.events = POLLIN;
  const int ms = static_cast<int>(std::ceil(std::max(0.0, timeout) * 1000.0));
  const int r = io_->poll(&p, 1, ms);
  if (r == 0)
    return false;
  if (r < 0)
  {
    if (errno == EINTR)
      return false;
    fail("poll", errno, "");
  }
  if (p.revents & POLLNVAL)
    throw std::runtime_error(device_ + ": poll: the file descriptor is no longer valid (device closed)");
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (retryIoctl(VIDIOC_DQBUF, &b) == -1)
  {
    if (errno == EAGAIN && !(p.revents & (POLLERR | POLLHUP)))
      return false;
    fail("VIDIOC_DQBUF", errno, "");
  }
  if (b.index >= buffers_.size())
    throw std::runtime_error(device_ + ": VIDIOC_DQBUF returned buffer " + std::to_string(b.index) + " of " +
                             std::to_string(buffers_.size()) + " (driver bug)");
  frame.data = static_cast<const uint8_t*>(buffers_[b.index].start);
  frame.bytes = std::min<size_t>(b.bytesused > 0 ? b.bytesused : buffers_[b.index].length, buffers_[b.index].length);
  frame.index = b.index;
  frame.sequence = b.sequence;
  frame.timestamp = static_cast<double>(b.timestamp.tv_sec) + 1e-6 * static_cast<double>(b.timestamp.tv_usec);
  frame.timestamp_monotonic = (b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  frame.dequeue_monotonic = io_->monotonicNow();
  frame.error_flag = (b.flags & V4L2_BUF_FLAG_ERROR) != 0;
  return true;
}

void V4l2Camera::releaseFrame(const CapturedFrame& frame)
{
  if (!streaming_)
    return;  // buffers were released by stopStreaming()
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = frame.index;
  xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
}

std::optional<ControlRange> V4l2Camera::queryControl(uint32_t id) const
{
  v4l2_queryctrl q{};
  q.id = id;
  if (retryIoctl(VIDIOC_QUERYCTRL, &q) == -1)
  {
    if (errno == EINVAL)
      return std::nullopt;  // the device has no such control
    fail("VIDIOC_QUERYCTRL", errno, "");
  }
  if (q.flags & V4L2_CTRL_FLAG_DISABLED)
    return std::nullopt;
  ControlRange c;
  c.id = id;
  c.name = cstr(q.name, sizeof(q.name));
  c.minimum = q.minimum;
  c.maximum = q.maximum;
  c.step = q.step > 0 ? q.step : 1;
  c.default_value = q.default_value;
  return c;
}

int32_t V4l2Camera::getControl(uint32_t id) const
{
  v4l2_control c{};
  c.id = id;
  xioctl(VIDIOC_G_CTRL, &c, "VIDIOC_G_CTRL");
  return c.value;
}

void V4l2Camera::setControl(uint32_t id, int32_t value)
{
  v4l2_control c{};
  c.id = id;
  c.value = value;
  if (retryIoctl(VIDIOC_S_CTRL, &c) == -1)
  {
    const int err = errno;
    const auto range = (err == ENODEV) ? std::nullopt : queryControl(id);
    fail("VIDIOC_S_CTRL", err,
         "control " + (range ? "'" + range->name + "'" : "0x" + std::to_string(id)) + " = " + std::to_string(value) +
             (range ? " (range " + std::to_string(range->minimum) + ".." + std::to_string(range->maximum) + ")" : "") +
             "; see v4l2-ctl -d " + device_ + " --list-ctrls");
  }
}

std::optional<ControlRange> V4l2Camera::enableManualExposure()
{
  if (queryControl(V4L2_CID_EXPOSURE_AUTO))
    setControl(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL);
  if (auto c = queryControl(V4L2_CID_EXPOSURE_ABSOLUTE))
    return c;
  return queryControl(V4L2_CID_EXPOSURE);
}

}  // namespace ceiling_lamp_nav
