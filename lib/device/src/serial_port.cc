#include "stemcut/device/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "stemcut/core/error.h"

namespace stemcut::device {

namespace {

speed_t Speed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      return 0;
  }
}

}  // namespace

SerialPort::SerialPort(const std::string& path, int baud) : path_(path) {
  const speed_t speed = Speed(baud);
  if (speed == 0) {
    throw InputError(InFile(path), "unsupported baud rate " + std::to_string(baud) +
                                       " (expected 9600, 19200, 38400, 57600, 115200 or 230400)");
  }
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0)
    throw InputError(InFile(path),
                     std::string("cannot open the serial port: ") + std::strerror(errno));
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    ::close(fd_);
    throw InputError(InFile(path), "not a serial port (a terminal device was expected)");
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | CRTSCTS);
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    ::close(fd_);
    throw InputError(InFile(path),
                     std::string("cannot configure the serial port: ") + std::strerror(errno));
  }
  ::tcflush(fd_, TCIOFLUSH);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

void SerialPort::Write(const uint8_t* data, size_t count) {
  size_t done = 0;
  while (done < count) {
    const ssize_t n = ::write(fd_, data + done, count - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      throw DeviceError(path_ + ": write failed: " + std::strerror(errno));
    }
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, 1000) == 0) throw DeviceError(path_ + ": write timed out after 1000 ms");
  }
}

int SerialPort::Read(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  for (;;) {
    const int r = ::poll(&p, 1, timeout_ms);
    if (r == 0) return -1;
    if (r < 0) {
      if (errno == EINTR) continue;
      throw DeviceError(path_ + ": read failed: " + std::strerror(errno));
    }
    if (p.revents & (POLLERR | POLLNVAL)) throw DeviceError(path_ + ": the port reported an error");
    uint8_t byte = 0;
    const ssize_t n = ::read(fd_, &byte, 1);
    if (n == 1) return byte;
    if (n == 0 || (p.revents & POLLHUP))
      throw DeviceError(path_ + ": the other end closed the port");
    if (errno != EAGAIN && errno != EINTR)
      throw DeviceError(path_ + ": read failed: " + std::strerror(errno));
  }
}

}  // namespace stemcut::device
