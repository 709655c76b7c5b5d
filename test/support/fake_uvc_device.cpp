#include "fake_uvc_device.h"

#include <sys/mman.h>
#include <sys/sysmacros.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

namespace ceiling_lamp_nav
{
namespace testing_support
{
namespace
{
constexpr size_t kPage = 4096;
constexpr double kNever = std::numeric_limits<double>::infinity();

double realMonotonic()
{
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

uint32_t bytesPerPixelOf(uint32_t fourcc)
{
  switch (fourcc)
  {
    case V4L2_PIX_FMT_YUYV:
    case V4L2_PIX_FMT_UYVY:
      return 2;
    case V4L2_PIX_FMT_GREY:
      return 1;
    default:
      return 0;  // compressed
  }
}

void copyName(uint8_t* dst, size_t n, const std::string& s)
{
  std::memset(dst, 0, n);
  std::memcpy(dst, s.data(), std::min(n - 1, s.size()));
}

timeval toTimeval(double t)
{
  timeval tv{};
  const double s = std::floor(t);
  tv.tv_sec = static_cast<time_t>(s);
  tv.tv_usec = static_cast<suseconds_t>(std::lround((t - s) * 1e6));
  if (tv.tv_usec >= 1000000)
  {
    ++tv.tv_sec;
    tv.tv_usec -= 1000000;
  }
  return tv;
}
}  // namespace

struct FakeUvcDevice::Buffer
{
  std::shared_ptr<std::vector<uint8_t>> memory;
  uint32_t offset = 0;
  bool queued = false;
  bool done = false;
  uint32_t bytesused = 0;
  uint32_t flags = 0;
  uint32_t sequence = 0;
  timeval timestamp{};
};

std::string ioctlName(unsigned long request)
{
  switch (request)
  {
#define CLN_NAME(r) \
  case r:           \
    return #r;
    CLN_NAME(VIDIOC_QUERYCAP)
    CLN_NAME(VIDIOC_ENUM_FMT)
    CLN_NAME(VIDIOC_ENUM_FRAMESIZES)
    CLN_NAME(VIDIOC_ENUM_FRAMEINTERVALS)
    CLN_NAME(VIDIOC_G_FMT)
    CLN_NAME(VIDIOC_S_FMT)
    CLN_NAME(VIDIOC_TRY_FMT)
    CLN_NAME(VIDIOC_G_PARM)
    CLN_NAME(VIDIOC_S_PARM)
    CLN_NAME(VIDIOC_REQBUFS)
    CLN_NAME(VIDIOC_QUERYBUF)
    CLN_NAME(VIDIOC_QBUF)
    CLN_NAME(VIDIOC_DQBUF)
    CLN_NAME(VIDIOC_STREAMON)
    CLN_NAME(VIDIOC_STREAMOFF)
    CLN_NAME(VIDIOC_QUERYCTRL)
    CLN_NAME(VIDIOC_G_CTRL)
    CLN_NAME(VIDIOC_S_CTRL)
#undef CLN_NAME
    default:
      break;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%lx", request);
  return buf;
}

FakeUvcDevice::FakeUvcDevice(FakeUvcConfig config) : config_(std::move(config)), sim_now_(config_.start_time)
{
  resetInstance();
}

FakeUvcDevice::~FakeUvcDevice() = default;

void FakeUvcDevice::resetInstance()
{
  buffers_.clear();
  queued_.clear();
  done_.clear();
  streaming_ = false;
  sequence_ = 0;
  capture_times_.clear();
  const FakeFormat& f = config_.formats.front();
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.pixelformat = f.fourcc;
  fmt.fmt.pix.width = f.sizes.front().first;
  fmt.fmt.pix.height = f.sizes.front().second;
  pix_ = {};
  const std::optional<uint32_t> forced = config_.forced_fourcc;
  config_.forced_fourcc.reset();
  doSetFormat(fmt);  // the driver's default format
  config_.forced_fourcc = forced;
  frame_rate_ = config_.initial_frame_rate;
  initControls();
}

void FakeUvcDevice::initControls()
{
  controls_.clear();
  auto add = [this](uint32_t id, const char* name, uint32_t type, int32_t min, int32_t max, int32_t def) {
    Control c;
    c.query.id = id;
    c.query.type = type;
    copyName(c.query.name, sizeof c.query.name, name);
    c.query.minimum = min;
    c.query.maximum = max;
    c.query.step = 1;
    c.query.default_value = def;
    c.value = def;
    controls_[id] = c;
  };
  add(V4L2_CID_BRIGHTNESS, "Brightness", V4L2_CTRL_TYPE_INTEGER, -64, 64, 0);
  add(V4L2_CID_CONTRAST, "Contrast", V4L2_CTRL_TYPE_INTEGER, 0, 95, 32);
  add(V4L2_CID_EXPOSURE_AUTO, "Auto Exposure", V4L2_CTRL_TYPE_MENU, 0, 3, V4L2_EXPOSURE_APERTURE_PRIORITY);
  add(V4L2_CID_EXPOSURE_ABSOLUTE, "Exposure Time, Absolute", V4L2_CTRL_TYPE_INTEGER, 3, 2047, 156);
}

// --- clock and frames ----------------------------------------------------------------------------

double FakeUvcDevice::nowLocked() const
{
  return config_.real_time ? realMonotonic() : sim_now_;
}

double FakeUvcDevice::monotonicNow()
{
  std::lock_guard<std::mutex> lock(mutex_);
  return nowLocked();
}

double FakeUvcDevice::period() const
{
  return 1.0 / std::max(frame_rate_, 1e-3);
}

void FakeUvcDevice::produceUntil(double t)
{
  while (streaming_ && next_frame_ <= t)
  {
    produceFrame(next_frame_);
    next_frame_ += period();
  }
}

void FakeUvcDevice::produceFrame(double t)
{
  FakeFrameFault fault = FakeFrameFault::None;
  if (!frame_faults_.empty())
  {
    fault = frame_faults_.front();
    frame_faults_.pop_front();
  }
  const uint32_t seq = sequence_++;
  ++produced_;
  const double exposure_start = t - config_.latency;
  capture_times_[seq] = exposure_start;
  while (capture_times_.size() > 1000)
    capture_times_.erase(capture_times_.begin());
  if (fault == FakeFrameFault::Dropped)
    return;
  if (queued_.empty())
  {
    ++overrun_;  // uvcvideo drops the frame when the application holds every buffer
    return;
  }
  Buffer& b = *buffers_[queued_.front()];
  done_.push_back(queued_.front());
  queued_.pop_front();
  fillImage(*b.memory);
  b.queued = false;
  b.done = true;
  b.bytesused = fault == FakeFrameFault::Short ? pix_.sizeimage / 4 : pix_.sizeimage;
  b.flags = (config_.monotonic_stamps ? V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC : V4L2_BUF_FLAG_TIMESTAMP_UNKNOWN) |
            V4L2_BUF_FLAG_TSTAMP_SRC_SOE;
  if (fault == FakeFrameFault::Corrupt)
    b.flags |= V4L2_BUF_FLAG_ERROR;
  b.sequence = seq;
  b.timestamp = toTimeval(exposure_start + config_.clock_offset);
}

void FakeUvcDevice::fillImage(std::vector<uint8_t>& data)
{
  const bool manual = controls_[V4L2_CID_EXPOSURE_AUTO].value == V4L2_EXPOSURE_MANUAL;
  const double level = manual ? config_.gain * controls_[V4L2_CID_EXPOSURE_ABSOLUTE].value : 128.0;
  const uint8_t background = static_cast<uint8_t>(std::clamp(std::lround(level), 0L, 255L));
  const uint32_t bpp = bytesPerPixelOf(pix_.pixelformat);
  if (bpp == 0)
  {
    std::fill(data.begin(), data.end(), 0);
    return;
  }
  const uint32_t w = pix_.width, h = pix_.height;
  const size_t y_offset = pix_.pixelformat == V4L2_PIX_FMT_UYVY ? 1 : 0;
  for (uint32_t v = 0; v < h; ++v)
  {
    uint8_t* row = data.data() + static_cast<size_t>(v) * pix_.bytesperline;
    if (bpp == 2)
      for (uint32_t i = 0; i < 2 * w; ++i)
        row[i] = 128;  // chroma (and luma, overwritten below)
    for (uint32_t u = 0; u < w; ++u)
    {
      // One lamp in the middle quarter of the view, always saturated.
      const bool lamp = u >= 3 * w / 8 && u < 5 * w / 8 && v >= 3 * h / 8 && v < 5 * h / 8;
      row[bpp * u + y_offset] = lamp ? 250 : background;
    }
  }
}

// --- node, descriptors, mappings -------------------------------------------------------------------

bool FakeUvcDevice::takeFault(FakeCall call, unsigned long request)
{
  for (auto it = faults_.begin(); it != faults_.end(); ++it)
  {
    if (it->call != call || (call == FakeCall::Ioctl && it->request != 0 && it->request != request))
      continue;
    errno = it->err;
    if (--it->count <= 0)
      faults_.erase(it);
    return true;
  }
  return false;
}

int FakeUvcDevice::stat(const std::string& path, struct stat& st)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (path != config_.path || !present_)
  {
    errno = ENOENT;
    return -1;
  }
  st = {};
  st.st_mode = S_IFCHR | 0660;
  st.st_rdev = makedev(81, 0);
  return 0;
}

int FakeUvcDevice::open(const std::string& path, int /*flags*/)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (takeFault(FakeCall::Open, 0))
    return -1;
  if (path != config_.path || !present_)
  {
    errno = ENOENT;
    return -1;
  }
  const int fd = next_fd_++;
  handles_[fd] = Handle{generation_};
  return fd;
}

int FakeUvcDevice::close(int fd)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (handles_.erase(fd) == 0)
  {
    errno = EBADF;
    return -1;
  }
  return 0;
}

void* FakeUvcDevice::mmap(size_t length, int /*prot*/, int flags, int fd, off_t offset)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto h = handles_.find(fd);
  if (h == handles_.end())
  {
    errno = EBADF;
    return MAP_FAILED;
  }
  if (h->second.generation != generation_ || !present_)
  {
    errno = ENODEV;
    return MAP_FAILED;
  }
  for (const auto& b : buffers_)
    if (b->offset == static_cast<uint32_t>(offset))
    {
      if (length == 0 || length > b->memory->size() || !(flags & MAP_SHARED))
        break;
      mappings_[b->memory->data()] = Mapping{b->memory, length};
      return b->memory->data();
    }
  errno = EINVAL;
  return MAP_FAILED;
}

int FakeUvcDevice::munmap(void* addr, size_t length)
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto m = mappings_.find(addr);
  if (m == mappings_.end() || m->second.length != length)
  {
    errno = EINVAL;
    return -1;
  }
  mappings_.erase(m);
  return 0;
}

// --- poll -------------------------------------------------------------------------------------------

int FakeUvcDevice::poll(pollfd* fds, nfds_t n, int timeout_ms)
{
  std::unique_lock<std::mutex> lock(mutex_);
  if (takeFault(FakeCall::Poll, 0))
    return -1;
  if (n != 1)
  {
    errno = EINVAL;  // V4l2Camera polls one descriptor; the fake supports exactly that
    return -1;
  }
  return pollLocked(lock, fds[0], timeout_ms);
}

int FakeUvcDevice::pollLocked(std::unique_lock<std::mutex>& lock, pollfd& p, int timeout_ms)
{
  const double deadline = nowLocked() + std::max(0, timeout_ms) * 1e-3;
  for (;;)
  {
    p.revents = 0;
    const auto h = handles_.find(p.fd);
    if (h == handles_.end())
    {
      p.revents = POLLNVAL;
      return 1;
    }
    if (h->second.generation != generation_ || !present_)
    {
      // v4l2_poll() of an unregistered device
      p.revents = static_cast<short>(POLLIN | POLLOUT | POLLERR | POLLHUP | POLLPRI);
      return 1;
    }
    if (!streaming_)
    {
      p.revents = POLLERR;  // vb2_poll() on a queue that is not streaming
      return 1;
    }
    const double now = nowLocked();
    produceUntil(now);
    if (!done_.empty())
    {
      p.revents = static_cast<short>(POLLIN | POLLRDNORM);
      return 1;
    }
    if (now >= deadline)
      return 0;
    const double wake = std::min(next_frame_, deadline);
    if (!config_.real_time)
      sim_now_ = std::max(sim_now_, wake);
    else
      cv_.wait_for(lock, std::chrono::duration<double>(std::max(0.0, wake - now) + 1e-4));
  }
}

// --- ioctl ------------------------------------------------------------------------------------------

int FakeUvcDevice::ioctl(int fd, unsigned long request, void* arg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (log_.size() < 100000)
    log_.push_back(ioctlName(request));
  if (takeFault(FakeCall::Ioctl, request))
    return -1;
  const auto h = handles_.find(fd);
  if (h == handles_.end())
  {
    errno = EBADF;
    return -1;
  }
  if (h->second.generation != generation_ || !present_)
  {
    errno = ENODEV;  // v4l2_ioctl() of an unregistered device
    return -1;
  }
  produceUntil(nowLocked());  // the sensor ran until now with the queue as it was
  return handleIoctl(request, arg);
}

int FakeUvcDevice::handleIoctl(unsigned long request, void* arg)
{
  switch (request)
  {
    case VIDIOC_QUERYCAP:
    {
      auto& c = *static_cast<v4l2_capability*>(arg);
      c = {};
      copyName(c.driver, sizeof c.driver, config_.driver);
      copyName(c.card, sizeof c.card, config_.card);
      copyName(c.bus_info, sizeof c.bus_info, "usb-fake-1");
      c.device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      c.capabilities = c.device_caps | V4L2_CAP_META_CAPTURE | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT:
    case VIDIOC_TRY_FMT:
      return doFormatIoctl(request, *static_cast<v4l2_format*>(arg));
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF:
      return doStream(request, *static_cast<int*>(arg));
    case VIDIOC_ENUM_FMT:
    {
      auto& d = *static_cast<v4l2_fmtdesc*>(arg);
      if (d.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || d.index >= config_.formats.size())
        break;
      d.pixelformat = config_.formats[d.index].fourcc;
      d.flags = bytesPerPixelOf(d.pixelformat) == 0 ? V4L2_FMT_FLAG_COMPRESSED : 0;
      copyName(d.description, sizeof d.description, d.pixelformat == V4L2_PIX_FMT_MJPEG ? "Motion-JPEG" : "YUYV 4:2:2");
      return 0;
    }
    case VIDIOC_ENUM_FRAMESIZES:
      return doEnumFramesizes(*static_cast<v4l2_frmsizeenum*>(arg));
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM:
      return doParm(request, *static_cast<v4l2_streamparm*>(arg));
    case VIDIOC_REQBUFS:
      return doReqbufs(*static_cast<v4l2_requestbuffers*>(arg));
    case VIDIOC_QUERYBUF:
      return doQuerybuf(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_QBUF:
      return doQbuf(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_DQBUF:
      return doDqbuf(*static_cast<v4l2_buffer*>(arg));
    case VIDIOC_QUERYCTRL:
      return doQueryctrl(*static_cast<v4l2_queryctrl*>(arg));
    case VIDIOC_G_CTRL:
    case VIDIOC_S_CTRL:
      return doControl(request, *static_cast<v4l2_control*>(arg));
    default:
      errno = ENOTTY;
      return -1;
  }
  errno = EINVAL;
  return -1;
}

int FakeUvcDevice::doFormatIoctl(unsigned long request, v4l2_format& f)
{
  if (f.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
  {
    errno = EINVAL;
    return -1;
  }
  if (request == VIDIOC_G_FMT)
  {
    f.fmt.pix = pix_;
    return 0;
  }
  if (request == VIDIOC_TRY_FMT)
  {
    const v4l2_pix_format keep = pix_;
    const int r = doSetFormat(f);
    pix_ = keep;
    return r;
  }
  if (!buffers_.empty())
  {
    errno = EBUSY;  // uvc_v4l2_s_fmt(): buffers are allocated
    return -1;
  }
  return doSetFormat(f);
}

int FakeUvcDevice::doStream(unsigned long request, int type)
{
  if (type != V4L2_BUF_TYPE_VIDEO_CAPTURE || (request == VIDIOC_STREAMON && buffers_.empty()))
  {
    errno = EINVAL;
    return -1;
  }
  if (request == VIDIOC_STREAMON)
  {
    if (!streaming_)
    {
      streaming_ = true;
      sequence_ = 0;
      capture_times_.clear();
      next_frame_ = nowLocked() + period();
    }
    return 0;
  }
  streaming_ = false;  // STREAMOFF: every buffer back to the application
  queued_.clear();
  done_.clear();
  for (auto& b : buffers_)
    b->queued = b->done = false;
  return 0;
}

const FakeFormat* FakeUvcDevice::findFormat(uint32_t fourcc) const
{
  for (const FakeFormat& f : config_.formats)
    if (f.fourcc == fourcc)
      return &f;
  return nullptr;
}

int FakeUvcDevice::doEnumFramesizes(v4l2_frmsizeenum& e)
{
  const FakeFormat* f = findFormat(e.pixel_format);
  if (!f || e.index >= f->sizes.size())
  {
    errno = EINVAL;
    return -1;
  }
  e.type = V4L2_FRMSIZE_TYPE_DISCRETE;
  e.discrete.width = f->sizes[e.index].first;
  e.discrete.height = f->sizes[e.index].second;
  return 0;
}

int FakeUvcDevice::doSetFormat(v4l2_format& fmt)
{
  if (fmt.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
  {
    errno = EINVAL;
    return -1;
  }
  v4l2_pix_format& p = fmt.fmt.pix;
  const FakeFormat* f = findFormat(config_.forced_fourcc ? *config_.forced_fourcc : p.pixelformat);
  if (!f)
    f = &config_.formats.front();  // uvc_v4l2_try_format(): an unknown format gets the default one
  // uvc_v4l2_try_format(): the frame size nearest the request (least non-overlapping area)
  auto distance = [&](const std::pair<uint32_t, uint32_t>& s) {
    const int64_t w = s.first, h = s.second, rw = p.width, rh = p.height;
    const int64_t overlap = std::min(w, rw) * std::min(h, rh);
    return w * h + rw * rh - 2 * overlap;
  };
  const auto best = std::min_element(f->sizes.begin(), f->sizes.end(), [&](const auto& a, const auto& b) {
    return distance(a) < distance(b);
  });
  const uint32_t bpp = bytesPerPixelOf(f->fourcc);
  p.pixelformat = f->fourcc;
  p.width = best->first;
  p.height = best->second;
  p.field = V4L2_FIELD_NONE;
  p.bytesperline = bpp ? bpp * p.width + config_.row_padding : 0;
  p.sizeimage = bpp ? p.bytesperline * p.height : p.width * p.height;
  p.colorspace = V4L2_COLORSPACE_SRGB;
  pix_ = p;
  return 0;
}

int FakeUvcDevice::doParm(unsigned long request, v4l2_streamparm& parm)
{
  if (parm.type != V4L2_BUF_TYPE_VIDEO_CAPTURE)
  {
    errno = EINVAL;
    return -1;
  }
  auto& c = parm.parm.capture;
  if (request == VIDIOC_S_PARM)
  {
    if (streaming_)
    {
      errno = EBUSY;  // uvc_v4l2_s_parm() while streaming
      return -1;
    }
    const double wanted = (c.timeperframe.numerator > 0 && c.timeperframe.denominator > 0)
                              ? static_cast<double>(c.timeperframe.denominator) / c.timeperframe.numerator
                              : config_.frame_rates.front();
    frame_rate_ = *std::min_element(config_.frame_rates.begin(), config_.frame_rates.end(),
                                    [&](double a, double b) { return std::abs(a - wanted) < std::abs(b - wanted); });
  }
  c = {};
  c.capability = V4L2_CAP_TIMEPERFRAME;
  c.timeperframe.numerator = 1000;
  c.timeperframe.denominator = static_cast<uint32_t>(std::lround(frame_rate_ * 1000.0));
  return 0;
}

int FakeUvcDevice::doReqbufs(v4l2_requestbuffers& r)
{
  if (r.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || r.memory != V4L2_MEMORY_MMAP)
  {
    errno = EINVAL;
    return -1;
  }
  if (streaming_)
  {
    errno = EBUSY;
    return -1;
  }
  for (const auto& b : buffers_)
    for (const auto& m : mappings_)
      if (m.second.memory == b->memory)
      {
        errno = EBUSY;  // vb2: buffers still mapped by the application
        return -1;
      }
  buffers_.clear();
  queued_.clear();
  done_.clear();
  if (r.count == 0)
    return 0;
  r.count = std::clamp<uint32_t>(r.count, 2, config_.max_buffers);
  const size_t length = (pix_.sizeimage + kPage - 1) / kPage * kPage;
  for (uint32_t i = 0; i < r.count; ++i)
  {
    auto b = std::make_unique<Buffer>();
    b->memory = std::make_shared<std::vector<uint8_t>>(length, 0);
    b->offset = static_cast<uint32_t>(i * length);
    buffers_.push_back(std::move(b));
  }
  return 0;
}

void FakeUvcDevice::fillBufferInfo(size_t index, v4l2_buffer& v) const
{
  const Buffer& b = *buffers_[index];
  v.index = static_cast<uint32_t>(index);
  v.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  v.memory = V4L2_MEMORY_MMAP;
  v.length = static_cast<uint32_t>(b.memory->size());
  v.m.offset = b.offset;
  v.bytesused = b.bytesused;
  v.flags = b.flags & ~(V4L2_BUF_FLAG_QUEUED | V4L2_BUF_FLAG_DONE);
  if (b.queued)
    v.flags |= V4L2_BUF_FLAG_QUEUED;
  if (b.done)
    v.flags |= V4L2_BUF_FLAG_DONE;
  for (const auto& m : mappings_)
    if (m.second.memory == b.memory)
      v.flags |= V4L2_BUF_FLAG_MAPPED;
  v.sequence = b.sequence;
  v.timestamp = b.timestamp;
  v.field = V4L2_FIELD_NONE;
}

int FakeUvcDevice::doQuerybuf(v4l2_buffer& b)
{
  if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.index >= buffers_.size())
  {
    errno = EINVAL;
    return -1;
  }
  fillBufferInfo(b.index, b);
  return 0;
}

int FakeUvcDevice::doQbuf(v4l2_buffer& b)
{
  if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.memory != V4L2_MEMORY_MMAP || b.index >= buffers_.size() ||
      buffers_[b.index]->queued || buffers_[b.index]->done)
  {
    errno = EINVAL;
    return -1;
  }
  Buffer& buf = *buffers_[b.index];
  buf.queued = true;
  buf.flags = 0;
  buf.bytesused = 0;
  queued_.push_back(b.index);
  fillBufferInfo(b.index, b);
  return 0;
}

int FakeUvcDevice::doDqbuf(v4l2_buffer& b)
{
  if (b.type != V4L2_BUF_TYPE_VIDEO_CAPTURE || b.memory != V4L2_MEMORY_MMAP || !streaming_)
  {
    errno = EINVAL;
    return -1;
  }
  produceUntil(nowLocked());
  if (done_.empty())
  {
    errno = EAGAIN;  // opened O_NONBLOCK
    return -1;
  }
  const size_t index = done_.front();
  done_.pop_front();
  buffers_[index]->done = false;
  fillBufferInfo(index, b);
  ++delivered_;
  return 0;
}

int FakeUvcDevice::doQueryctrl(v4l2_queryctrl& q)
{
  auto it = controls_.end();
  if (q.id & V4L2_CTRL_FLAG_NEXT_CTRL)
    it = controls_.upper_bound(q.id & ~V4L2_CTRL_FLAG_NEXT_CTRL);
  else
    it = controls_.find(q.id);
  if (it == controls_.end())
  {
    errno = EINVAL;
    return -1;
  }
  q = it->second.query;
  if (q.id == V4L2_CID_EXPOSURE_ABSOLUTE && controls_[V4L2_CID_EXPOSURE_AUTO].value != V4L2_EXPOSURE_MANUAL)
    q.flags |= V4L2_CTRL_FLAG_INACTIVE;
  return 0;
}

int FakeUvcDevice::doControl(unsigned long request, v4l2_control& c)
{
  const auto it = controls_.find(c.id);
  if (it == controls_.end())
  {
    errno = EINVAL;
    return -1;
  }
  Control& ctl = it->second;
  if (request == VIDIOC_G_CTRL)
  {
    c.value = ctl.value;
    return 0;
  }
  if (ctl.query.type == V4L2_CTRL_TYPE_MENU)
  {
    // uvcvideo's exposure menu: manual (1) and aperture priority (3) only
    if (c.value != V4L2_EXPOSURE_MANUAL && c.value != V4L2_EXPOSURE_APERTURE_PRIORITY)
    {
      errno = EINVAL;
      return -1;
    }
    ctl.value = c.value;
    return 0;
  }
  ctl.value = std::clamp(c.value, ctl.query.minimum, ctl.query.maximum);  // the control framework clamps
  c.value = ctl.value;
  return 0;
}

// --- scripting and inspection ---------------------------------------------------------------------

void FakeUvcDevice::unplug()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    present_ = false;
    ++generation_;  // every open descriptor is now of a device that is gone
    buffers_.clear();  // the memory of mapped buffers lives on in mappings_ until munmap
    queued_.clear();
    done_.clear();
    streaming_ = false;
  }
  cv_.notify_all();
}

void FakeUvcDevice::replug()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (present_)
      return;
    present_ = true;
    resetInstance();
  }
  cv_.notify_all();
}

void FakeUvcDevice::failNext(FakeCall call, int err, int count, unsigned long request)
{
  std::lock_guard<std::mutex> lock(mutex_);
  faults_.push_back(Fault{call, request, err, count});
}

void FakeUvcDevice::stall(double seconds)
{
  std::lock_guard<std::mutex> lock(mutex_);
  next_frame_ = std::max(next_frame_, nowLocked() + seconds);
}

void FakeUvcDevice::faultFrames(FakeFrameFault fault, int count)
{
  std::lock_guard<std::mutex> lock(mutex_);
  for (int i = 0; i < count; ++i)
    frame_faults_.push_back(fault);
}

void FakeUvcDevice::setClockOffset(double seconds)
{
  std::lock_guard<std::mutex> lock(mutex_);
  config_.clock_offset = seconds;
}

void FakeUvcDevice::forceFourcc(std::optional<uint32_t> fourcc)
{
  std::lock_guard<std::mutex> lock(mutex_);
  config_.forced_fourcc = fourcc;
}

void FakeUvcDevice::advance(double seconds)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!config_.real_time && seconds > 0.0)
  {
    sim_now_ += seconds;
    produceUntil(sim_now_);
  }
}

bool FakeUvcDevice::present() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return present_;
}

int FakeUvcDevice::openDescriptors() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(handles_.size());
}

int FakeUvcDevice::mappedBuffers() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(mappings_.size());
}

int FakeUvcDevice::allocatedBuffers() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(buffers_.size());
}

bool FakeUvcDevice::streaming() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return streaming_;
}

uint64_t FakeUvcDevice::framesProduced() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return produced_;
}

uint64_t FakeUvcDevice::framesDelivered() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return delivered_;
}

uint64_t FakeUvcDevice::framesOverrun() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return overrun_;
}

std::vector<std::string> FakeUvcDevice::ioctlLog() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return log_;
}

void FakeUvcDevice::clearLog()
{
  std::lock_guard<std::mutex> lock(mutex_);
  log_.clear();
}

std::optional<double> FakeUvcDevice::trueCaptureTime(uint32_t sequence) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = capture_times_.find(sequence);
  if (it == capture_times_.end())
    return std::nullopt;
  return it->second;
}

std::optional<int32_t> FakeUvcDevice::control(uint32_t id) const
{
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = controls_.find(id);
  if (it == controls_.end())
    return std::nullopt;
  return it->second.value;
}

v4l2_pix_format FakeUvcDevice::format() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return pix_;
}

double FakeUvcDevice::frameRate() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return frame_rate_;
}

}  // namespace testing_support
}  // namespace ceiling_lamp_nav
