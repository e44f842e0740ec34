// A byte stream to the controller, and a serial port (or pty) behind it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace stemcut::device {

// The controller did not answer, answered out of turn, or the port failed.
class DeviceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual void Write(const uint8_t* data, size_t count) = 0;
  // The next byte, or -1 when none arrives within timeout_ms.
  virtual int Read(int timeout_ms) = 0;
  virtual std::string name() const = 0;
};

// A serial device in raw mode, 8N1 at `baud`, no flow control. Opening
// something that is not a terminal device is an InputError naming the path.
class SerialPort final : public Transport {
 public:
  SerialPort(const std::string& path, int baud);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  void Write(const uint8_t* data, size_t count) override;
  int Read(int timeout_ms) override;
  std::string name() const override { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace stemcut::device
