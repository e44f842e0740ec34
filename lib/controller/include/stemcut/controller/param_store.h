// Parameter storage that survives power loss.
//
// Two slots, one flash sector each. A slot holds one record:
//
//   offset  size  field
//   0       4     magic "SCPS" (0x53504353 little-endian)
//   4       2     schema version (params::kSchemaVersion)
//   6       2     payload length n (a params blob, ≤ params::kMaxBlobSize)
//   8       4     sequence number (wraps; newer = (int32)(a - b) > 0)
//   12      n     payload: the params blob ("SCP1" ... with its own CRC-32)
//   12+n    4     CRC-32 of bytes 0 .. 12+n-1
//
// Save() writes the new set to the slot not holding the newest valid record:
// erase, header and payload, and the CRC last, so a record whose write was
// cut short never checks. Load() takes the newest slot whose record checks
// (magic, version, length, CRC, and the blob decodes and validates), and
// falls back to the compiled-in defaults with `fault` set when neither does.
// A power loss at any byte of a Save() therefore leaves either the old set or
// the new one, never a mix (tests/controller/param_store_test.cc cuts power
// after every byte and flips every bit).
#pragma once

#include <cstddef>
#include <cstdint>

#include "stemcut/controller/flash.h"
#include "stemcut/params/schema.h"

namespace stemcut::controller {

inline constexpr uint32_t kStoreMagic = 0x53504353u;  // "SCPS"
inline constexpr size_t kStoreHeaderSize = 12;
inline constexpr size_t kStoreRecordMax = kStoreHeaderSize + params::kMaxBlobSize + 4;

enum class LoadSource : uint8_t { kSlot0 = 0, kSlot1 = 1, kDefaults = 2 };

struct LoadResult {
  params::ParamSet set;
  LoadSource source = LoadSource::kDefaults;
  uint32_t sequence = 0;    // of the record loaded (0 for defaults)
  uint8_t valid_slots = 0;  // records that checked: 0, 1 or 2
  bool fault = false;       // no valid record: running on compiled-in defaults
};

// Reads both slots; see above.
LoadResult LoadParams(Flash& flash);

// Writes `set` (which must validate) to the older slot with sequence = newest + 1.
// False when the set does not validate, the flash is too small or an
// operation fails (power loss): the previous set is then still the one loaded.
bool SaveParams(Flash& flash, const params::ParamSet& set);

}  // namespace stemcut::controller
