#include "stemcut/controller/param_store.h"

#include "stemcut/params/byte_order.h"
#include "stemcut/params/crc32.h"

namespace stemcut::controller {
namespace {

using params::GetU16;
using params::GetU32;
using params::PutU16;
using params::PutU32;

bool Newer(uint32_t a, uint32_t b) {
  return static_cast<int32_t>(a - b) > 0;
}

struct Slot {
  bool valid = false;
  uint32_t sequence = 0;
  params::ParamSet set{};
};

Slot ReadSlot(Flash& flash, size_t offset) {
  Slot slot;
  uint8_t record[kStoreRecordMax];
  if (!flash.Read(offset, record, kStoreHeaderSize)) return slot;
  if (GetU32(record) != kStoreMagic || GetU16(record + 4) != params::kSchemaVersion) return slot;
  const size_t length = GetU16(record + 6);
  if (length == 0 || length > params::kMaxBlobSize) return slot;
  if (!flash.Read(offset + kStoreHeaderSize, record + kStoreHeaderSize, length + 4)) return slot;
  const uint32_t crc = params::Crc32(record, kStoreHeaderSize + length);
  if (crc != GetU32(record + kStoreHeaderSize + length)) return slot;
  if (params::Decode(record + kStoreHeaderSize, length, &slot.set).status !=
      params::BlobStatus::kOk)
    return slot;
  slot.sequence = GetU32(record + 8);
  slot.valid = true;
  return slot;
}

}  // namespace

LoadResult LoadParams(Flash& flash) {
  LoadResult result;
  result.set = params::Defaults();
  const size_t sector = flash.sector_size();
  if (flash.size() < 2 * sector || sector < kStoreRecordMax) {
    result.fault = true;
    return result;
  }
  const Slot a = ReadSlot(flash, 0), b = ReadSlot(flash, sector);
  result.valid_slots = static_cast<uint8_t>(a.valid + b.valid);
  const Slot* best = nullptr;
  if (a.valid) best = &a;
  if (b.valid && (!best || Newer(b.sequence, a.sequence))) best = &b;
  if (!best) {
    result.fault = true;
    return result;
  }
  result.set = best->set;
  result.sequence = best->sequence;
  result.source = best == &a ? LoadSource::kSlot0 : LoadSource::kSlot1;
  return result;
}

bool SaveParams(Flash& flash, const params::ParamSet& set) {
  const size_t sector = flash.sector_size();
  if (flash.size() < 2 * sector || sector < kStoreRecordMax) return false;
  uint8_t record[kStoreRecordMax];
  size_t length = 0;
  if (params::Encode(set, record + kStoreHeaderSize, params::kMaxBlobSize, &length).status !=
      params::BlobStatus::kOk) {
    return false;
  }
  const Slot a = ReadSlot(flash, 0), b = ReadSlot(flash, sector);
  // The target is the slot not holding the newest valid record.
  size_t target = 0;
  uint32_t sequence = 1;
  if (a.valid && (!b.valid || Newer(a.sequence, b.sequence))) {
    target = sector;
    sequence = a.sequence + 1;
  } else if (b.valid) {
    target = 0;
    sequence = b.sequence + 1;
  }
  PutU32(record, kStoreMagic);
  PutU16(record + 4, params::kSchemaVersion);
  PutU16(record + 6, static_cast<uint16_t>(length));
  PutU32(record + 8, sequence);
  PutU32(record + kStoreHeaderSize + length, params::Crc32(record, kStoreHeaderSize + length));
  if (!flash.Erase(target)) return false;
  if (!flash.Write(target, record, kStoreHeaderSize + length)) return false;
  // The CRC last: until it is written the record does not check.
  return flash.Write(target + kStoreHeaderSize + length, record + kStoreHeaderSize + length, 4);
}

}  // namespace stemcut::controller
