#include "stemcut/params/schema.h"

#include "stemcut/params/byte_order.h"

#include <cmath>
#include <cstring>

#include "stemcut/params/crc32.h"
#include "stemcut/params/limits.h"

namespace stemcut::params {
namespace {

// The schema. Order is blob order; append new fields at the end and bump
// kSchemaVersion.
constexpr FieldSpec kFields[] = {
    {"spot_diameter_mm", "mm", FieldType::kF32, limits::kMinSpotDiameterMm,
     limits::kMaxSpotDiameterMm, 0.9, offsetof(ParamSet, spot_diameter_mm),
     "laser spot diameter on the stem at nominal focal length"},
    {"lens_distance_mm", "mm", FieldType::kF32, limits::kMinLensDistanceMm,
     limits::kMaxLensDistanceMm, 332.0, offsetof(ParamSet, lens_distance_mm),
     "distance from the lens centre plane to the groove centre"},
    {"focus_side", "", FieldType::kU8, 0, 1, 1, offsetof(ParamSet, focus_side),
     "0 = stem before the focus (converging), 1 = beyond it (diverging)"},
    {"lateral_speed_mm_s", "mm/s", FieldType::kF32, limits::kMinLateralSpeedMmS,
     limits::kMaxLateralSpeedMmS, 96.0, offsetof(ParamSet, lateral_speed_mm_s),
     "lens stage sweep speed"},
    {"lateral_stroke_mm", "mm", FieldType::kF32, limits::kMinLateralStrokeMm,
     limits::kMaxLateralStrokeMm, 4.0, offsetof(ParamSet, lateral_stroke_mm),
     "lens stage sweep stroke"},
    {"expected_cut_time_s", "s", FieldType::kF32, 0.1, limits::kMaxLaserOnTimeS, 2.88,
     offsetof(ParamSet, expected_cut_time_s), "predicted mean cut time"},
    {"laser_on_time_limit_s", "s", FieldType::kF32, limits::kMinLaserOnTimeS,
     limits::kMaxLaserOnTimeS, 10.0, offsetof(ParamSet, laser_on_time_limit_s),
     "laser on-time after which the laser goes off whatever the beams say"},
    {"approach_below_mm", "mm", FieldType::kF32, limits::kMinApproachMm, limits::kMaxApproachMm,
     30.0, offsetof(ParamSet, approach_below_mm), "approach start below the fruit's lower bound"},
    {"approach_above_mm", "mm", FieldType::kF32, limits::kMinApproachMm, limits::kMaxApproachMm,
     20.0, offsetof(ParamSet, approach_above_mm), "rise above the fruit's top"},
    {"trapper_open_deg", "deg", FieldType::kF32, limits::kMinTrapperAngleDeg,
     limits::kMaxTrapperAngleDeg, 90.0, offsetof(ParamSet, trapper_open_deg),
     "trapper servo angle, open"},
    {"trapper_closed_deg", "deg", FieldType::kF32, limits::kMinTrapperAngleDeg,
     limits::kMaxTrapperAngleDeg, 120.0, offsetof(ParamSet, trapper_closed_deg),
     "trapper servo angle, closed"},
    {"beam_debounce_ms", "ms", FieldType::kU16, limits::kMinBeamDebounceMs,
     limits::kMaxBeamDebounceMs, 5, offsetof(ParamSet, beam_debounce_ms),
     "photo-interrupter debounce"},
};
constexpr size_t kFieldCount = sizeof(kFields) / sizeof(kFields[0]);

}  // namespace

const FieldSpec* Fields() {
  return kFields;
}
size_t FieldCount() {
  return kFieldCount;
}

const FieldSpec* FindField(const char* name) {
  for (const FieldSpec& f : kFields) {
    if (std::strcmp(f.name, name) == 0) return &f;
  }
  return nullptr;
}

size_t PayloadSize() {
  size_t n = kProvenanceSize;
  for (const FieldSpec& f : kFields) n += FieldSize(f.type);
  return n;
}

double GetField(const ParamSet& set, const FieldSpec& field) {
  const auto* base = reinterpret_cast<const uint8_t*>(&set) + field.offset;
  switch (field.type) {
    case FieldType::kU8:
      return *base;
    case FieldType::kU16: {
      uint16_t v;
      std::memcpy(&v, base, sizeof v);
      return v;
    }
    case FieldType::kF32: {
      float v;
      std::memcpy(&v, base, sizeof v);
      return v;
    }
  }
  return 0.0;
}

void SetField(ParamSet* set, const FieldSpec& field, double value) {
  auto* base = reinterpret_cast<uint8_t*>(set) + field.offset;
  switch (field.type) {
    case FieldType::kU8:
      *base = static_cast<uint8_t>(std::lround(value));
      break;
    case FieldType::kU16: {
      const uint16_t v = static_cast<uint16_t>(std::lround(value));
      std::memcpy(base, &v, sizeof v);
      break;
    }
    case FieldType::kF32: {
      const float v = static_cast<float>(value);
      std::memcpy(base, &v, sizeof v);
      break;
    }
  }
}

ParamSet Defaults() {
  ParamSet set;
  std::memset(&set, 0, sizeof set);
  for (const FieldSpec& f : kFields) SetField(&set, f, f.default_value);
  return set;
}

const char* ToString(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kTooShort:
      return "blob too short";
    case Status::kTooLong:
      return "blob longer than its header says";
    case Status::kBadMagic:
      return "wrong magic (not a stemcut parameter blob)";
    case Status::kBadVersion:
      return "unsupported schema version";
    case Status::kBadLength:
      return "payload length does not match the schema";
    case Status::kBadCrc:
      return "CRC-32 mismatch (corrupted)";
    case Status::kFieldOutOfRange:
      return "field out of range";
    case Status::kNotFinite:
      return "field is not a finite number";
    case Status::kInconsistent:
      return "trapper_open_deg must be below trapper_closed_deg";
    case Status::kBufferTooSmall:
      return "output buffer too small";
  }
  return "unknown";
}

Result Validate(const ParamSet& set) {
  for (const FieldSpec& f : kFields) {
    const double v = GetField(set, f);
    if (!std::isfinite(v)) return {Status::kNotFinite, &f};
    // Float fields compare in float precision, so a limit written as a double
    // literal (0.1) still admits its own float value.
    const double lo =
        f.type == FieldType::kF32 ? static_cast<double>(static_cast<float>(f.min)) : f.min;
    const double hi =
        f.type == FieldType::kF32 ? static_cast<double>(static_cast<float>(f.max)) : f.max;
    if (v < lo || v > hi) return {Status::kFieldOutOfRange, &f};
  }
  if (!(set.trapper_open_deg < set.trapper_closed_deg)) {
    return {Status::kInconsistent, FindField("trapper_open_deg")};
  }
  if (set.expected_cut_time_s > set.laser_on_time_limit_s) {
    return {Status::kFieldOutOfRange, FindField("expected_cut_time_s")};
  }
  return {};
}

Result Encode(const ParamSet& set, uint8_t* out, size_t capacity, size_t* written) {
  const Result valid = Validate(set);
  if (!valid.ok()) return valid;
  const size_t payload = PayloadSize();
  const size_t total = kHeaderSize + payload + kCrcSize;
  if (capacity < total) return {Status::kBufferTooSmall, nullptr};
  PutU32(out, kMagic);
  PutU16(out + 4, kSchemaVersion);
  PutU16(out + 6, static_cast<uint16_t>(payload));
  uint8_t* p = out + kHeaderSize;
  for (const FieldSpec& f : kFields) {
    const auto* src = reinterpret_cast<const uint8_t*>(&set) + f.offset;
    switch (f.type) {
      case FieldType::kU8:
        *p = *src;
        break;
      case FieldType::kU16: {
        uint16_t v;
        std::memcpy(&v, src, sizeof v);
        PutU16(p, v);
        break;
      }
      case FieldType::kF32: {
        uint32_t v;
        std::memcpy(&v, src, sizeof v);
        PutU32(p, v);
        break;
      }
    }
    p += FieldSize(f.type);
  }
  std::memcpy(p, set.provenance, kProvenanceSize);
  p += kProvenanceSize;
  PutU32(p, Crc32(out, kHeaderSize + payload));
  *written = total;
  return {};
}

Result Decode(const uint8_t* data, size_t size, ParamSet* out) {
  if (size < kHeaderSize) return {Status::kTooShort, nullptr};
  if (GetU32(data) != kMagic) return {Status::kBadMagic, nullptr};
  if (GetU16(data + 4) != kSchemaVersion) return {Status::kBadVersion, nullptr};
  const size_t payload = GetU16(data + 6);
  if (payload != PayloadSize()) return {Status::kBadLength, nullptr};
  const size_t total = kHeaderSize + payload + kCrcSize;
  if (size < total) return {Status::kTooShort, nullptr};
  if (size > total) return {Status::kTooLong, nullptr};
  if (GetU32(data + kHeaderSize + payload) != Crc32(data, kHeaderSize + payload)) {
    return {Status::kBadCrc, nullptr};
  }
  ParamSet set;
  std::memset(&set, 0, sizeof set);
  const uint8_t* p = data + kHeaderSize;
  for (const FieldSpec& f : kFields) {
    auto* dst = reinterpret_cast<uint8_t*>(&set) + f.offset;
    switch (f.type) {
      case FieldType::kU8:
        *dst = *p;
        break;
      case FieldType::kU16: {
        const uint16_t v = GetU16(p);
        std::memcpy(dst, &v, sizeof v);
        break;
      }
      case FieldType::kF32: {
        const uint32_t v = GetU32(p);
        std::memcpy(dst, &v, sizeof v);
        break;
      }
    }
    p += FieldSize(f.type);
  }
  std::memcpy(set.provenance, p, kProvenanceSize);
  const Result valid = Validate(set);
  if (!valid.ok()) return valid;
  *out = set;
  return {};
}

}  // namespace stemcut::params
