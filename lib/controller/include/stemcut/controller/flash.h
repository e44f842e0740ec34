// The controller's view of non-volatile memory: NOR flash, erased to 0xFF a
// sector at a time, programmed by clearing bits. Freestanding (firmware and
// host). An operation cut short by a power loss reports false.
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut::controller {

class Flash {
 public:
  virtual size_t size() const = 0;         // bytes
  virtual size_t sector_size() const = 0;  // erase unit, bytes
  virtual bool Read(size_t offset, uint8_t* out, size_t count) = 0;
  // Programs bytes: each stored bit can only go from 1 to 0.
  virtual bool Write(size_t offset, const uint8_t* data, size_t count) = 0;
  // Sets the sector starting at `offset` to 0xFF.
  virtual bool Erase(size_t offset) = 0;

 protected:
  ~Flash() = default;
};

}  // namespace stemcut::controller
