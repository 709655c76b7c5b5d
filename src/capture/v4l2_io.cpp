#include "ceiling_lamp_nav/capture/v4l2_io.h"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

namespace ceiling_lamp_nav
{
namespace
{
class SystemV4l2Io final : public V4l2Io
{
public:
  int stat(const std::string& path, struct stat& st) override { return ::stat(path.c_str(), &st); }
  int open(const std::string& path, int flags) override { return ::open(path.c_str(), flags); }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* arg) override { return ::ioctl(fd, request, arg); }
  void* mmap(size_t length, int prot, int flags, int fd, off_t offset) override
  {
    return ::mmap(nullptr, length, prot, flags, fd, offset);
  }
  int munmap(void* addr, size_t length) override { return ::munmap(addr, length); }
  int poll(pollfd* fds, nfds_t n, int timeout_ms) override { return ::poll(fds, n, timeout_ms); }
  double monotonicNow() override
  {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
};
}  // namespace

std::shared_ptr<V4l2Io> systemV4l2Io()
{
  static const std::shared_ptr<V4l2Io> io = std::make_shared<SystemV4l2Io>();
  return io;
}

}  // namespace ceiling_lamp_nav
