#pragma once
//! @file v4l2_io.h
//! @brief The system calls V4l2Camera makes, behind an interface: the default implementation calls
//! the kernel; tests substitute a fake device that plays a UVC driver's ioctl sequence
//! (test/support/fake_uvc_device.h). Every call has the system call's contract: it returns what the
//! call returns and sets errno on failure. ROS-free.

#include <poll.h>
#include <sys/stat.h>
#include <sys/types.h>

#include <cstddef>
#include <memory>
#include <string>

namespace ceiling_lamp_nav
{

//! @brief open/close/ioctl/mmap/munmap/poll/stat and CLOCK_MONOTONIC, as V4l2Camera uses them.
//! Implementations may be shared by several cameras (a device that is unplugged and replugged is
//! reopened through the same object) and must then be thread-safe.
class V4l2Io
{
public:
  virtual ~V4l2Io() = default;

  //! @brief stat(2) of a device node: 0, or -1 with errno (ENOENT when the node is missing).
  virtual int stat(const std::string& path, struct stat& st) = 0;
  //! @brief open(2): a file descriptor, or -1 with errno.
  virtual int open(const std::string& path, int flags) = 0;
  //! @brief close(2).
  virtual int close(int fd) = 0;
  //! @brief ioctl(2) with one argument: 0 (or a non-negative value), or -1 with errno. Does not
  //! retry EINTR (the caller does, as it would with the kernel).
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  //! @brief mmap(2) of a driver buffer: the address, or MAP_FAILED with errno.
  virtual void* mmap(size_t length, int prot, int flags, int fd, off_t offset) = 0;
  //! @brief munmap(2).
  virtual int munmap(void* addr, size_t length) = 0;
  //! @brief poll(2): the number of ready descriptors, 0 on timeout (ms), -1 with errno (EINTR).
  virtual int poll(pollfd* fds, nfds_t n, int timeout_ms) = 0;
  //! @brief CLOCK_MONOTONIC now, s: the clock the driver stamps buffers with
  //! (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC).
  virtual double monotonicNow() = 0;
};

//! @brief The kernel's system calls (one shared, stateless instance).
std::shared_ptr<V4l2Io> systemV4l2Io();

}  // namespace ceiling_lamp_nav
