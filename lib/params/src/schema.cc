#include "stemcut/params/schema.h"

#include <cmath>
#include <cstring>

#include "stemcut/params/byte_order.h"
#include "stemcut/params/code_table.h"
#include "stemcut/params/crc32.h"
#include "stemcut/params/limits.h"

namespace stemcut::params {
namespace {

constexpr FieldSpec Spec(const char* name, const char* unit, FieldType type, double min, double max,
                         double default_value, size_t offset, const char* meaning) {
  return FieldSpec{name,
                   unit,
                   type,
                   min,
                   max,
                   default_value,
                   offset,
                   meaning,
                   static_cast<float>(min),
                   static_cast<float>(max)};
}

// The schema. Order is blob order; append new fields at the end and bump
// kSchemaVersion.
constexpr FieldSpec kFields[] = {
    Spec("spot_diameter_mm", "mm", FieldType::kF32, limits::kMinSpotDiameterMm,
         limits::kMaxSpotDiameterMm, 0.9, offsetof(ParamSet, spot_diameter_mm),
         "laser spot diameter on the stem at nominal focal length"),
    Spec("lens_distance_mm", "mm", FieldType::kF32, limits::kMinLensDistanceMm,
         limits::kMaxLensDistanceMm, 332.0, offsetof(ParamSet, lens_distance_mm),
         "distance from the lens centre plane to the groove centre"),
    Spec("focus_side", "", FieldType::kU8, 0, 1, 1, offsetof(ParamSet, focus_side),
         "0 = stem before the focus (converging), 1 = beyond it (diverging)"),
    Spec("lateral_speed_mm_s", "mm/s", FieldType::kF32, limits::kMinLateralSpeedMmS,
         limits::kMaxLateralSpeedMmS, 96.0, offsetof(ParamSet, lateral_speed_mm_s),
         "lens stage sweep speed"),
    Spec("lateral_stroke_mm", "mm", FieldType::kF32, limits::kMinLateralStrokeMm,
         limits::kMaxLateralStrokeMm, 4.0, offsetof(ParamSet, lateral_stroke_mm),
         "lens stage sweep stroke"),
    Spec("expected_cut_time_s", "s", FieldType::kF32, 0.1, limits::kMaxLaserOnTimeS, 2.88,
         offsetof(ParamSet, expected_cut_time_s), "predicted mean cut time"),
    Spec("laser_on_time_limit_s", "s", FieldType::kF32, limits::kMinLaserOnTimeS,
         limits::kMaxLaserOnTimeS, 10.0, offsetof(ParamSet, laser_on_time_limit_s),
         "laser on-time after which the laser goes off whatever the beams say"),
    Spec("approach_below_mm", "mm", FieldType::kF32, limits::kMinApproachMm, limits::kMaxApproachMm,
         30.0, offsetof(ParamSet, approach_below_mm),
         "approach start below the fruit's lower bound"),
    Spec("approach_above_mm", "mm", FieldType::kF32, limits::kMinApproachMm, limits::kMaxApproachMm,
         20.0, offsetof(ParamSet, approach_above_mm), "rise above the fruit's top"),
    Spec("trapper_open_deg", "deg", FieldType::kF32, limits::kMinTrapperAngleDeg,
         limits::kMaxTrapperAngleDeg, 90.0, offsetof(ParamSet, trapper_open_deg),
         "trapper servo angle, open"),
    Spec("trapper_closed_deg", "deg", FieldType::kF32, limits::kMinTrapperAngleDeg,
         limits::kMaxTrapperAngleDeg, 120.0, offsetof(ParamSet, trapper_closed_deg),
         "trapper servo angle, closed"),
    Spec("beam_debounce_ms", "ms", FieldType::kU16, limits::kMinBeamDebounceMs,
         limits::kMaxBeamDebounceMs, 5, offsetof(ParamSet, beam_debounce_ms),
         "photo-interrupter debounce"),
    // The controller runs either; host tools refuse to send a 0 unless told
    // (stemcut push --allow-unconfirmed). Schema version 2.
    Spec("values_confirmed", "", FieldType::kU8, 0, 1, 0, offsetof(ParamSet, values_confirmed),
         "1 = every tuning input was a measured value; 0 = some (e.g. the laser's M^2) are "
         "placeholders"),
};
constexpr size_t kFieldCount = sizeof(kFields) / sizeof(kFields[0]);
static_assert(kFieldCount < kNoIndex, "field indices fit the link's byte");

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

void SetFieldUnchecked(ParamSet* set, const FieldSpec& field, double value) {
  auto* base = reinterpret_cast<uint8_t*>(set) + field.offset;
  // Integers wrap as the C++ conversion of a rounded long does; values no
  // long holds (and NaN) become 0.
  const long whole = std::isfinite(value) && std::fabs(value) < 2e9 ? std::lround(value) : 0;
  switch (field.type) {
    case FieldType::kU8:
      *base = static_cast<uint8_t>(whole);
      break;
    case FieldType::kU16: {
      const uint16_t v = static_cast<uint16_t>(whole);
      std::memcpy(base, &v, sizeof v);
      break;
    }
    case FieldType::kF32: {
      // Beyond float's range becomes infinity (a plain conversion is undefined).
      const float v = !std::isfinite(value) || std::fabs(value) <= 3.4e38
                          ? static_cast<float>(value)
                          : (value > 0 ? __builtin_huge_valf() : -__builtin_huge_valf());
      std::memcpy(base, &v, sizeof v);
      break;
    }
  }
}

Result CheckFieldValue(const FieldSpec& field, double value) {
  if (!std::isfinite(value)) return {BlobStatus::kNotFinite, &field};
  if (field.type == FieldType::kF32) {
    // In float precision, so a limit written as a double literal (0.1)
    // admits its own float value; a double beyond float's range fails here
    // rather than becoming infinity.
    if (value < static_cast<double>(field.min_f32) || value > static_cast<double>(field.max_f32)) {
      if (std::fabs(value) > 3.4e38) return {BlobStatus::kFieldOutOfRange, &field};  // beyond float
      const float f = static_cast<float>(value);
      if (!(f >= field.min_f32 && f <= field.max_f32))
        return {BlobStatus::kFieldOutOfRange, &field};
    }
    return {};
  }
  if (value != std::floor(value)) return {BlobStatus::kNotIntegral, &field};
  if (value < field.min || value > field.max) return {BlobStatus::kFieldOutOfRange, &field};
  return {};
}

Result SetField(ParamSet* set, const FieldSpec& field, double value) {
  const Result r = CheckFieldValue(field, value);
  if (r.ok()) SetFieldUnchecked(set, field, value);
  return r;
}

uint8_t FieldIndex(const FieldSpec* field) {
  if (field == nullptr || field < kFields || field >= kFields + kFieldCount) return kNoIndex;
  return static_cast<uint8_t>(field - kFields);
}

ParamSet Defaults() {
  ParamSet set;
  std::memset(&set, 0, sizeof set);
  for (const FieldSpec& f : kFields) SetFieldUnchecked(&set, f, f.default_value);
  return set;
}

const char* ToString(BlobStatus status) {
  switch (status) {
    case BlobStatus::kOk:
      return "ok";
    case BlobStatus::kTooShort:
      return "blob too short";
    case BlobStatus::kTooLong:
      return "blob longer than its header says";
    case BlobStatus::kBadMagic:
      return "wrong magic (not a stemcut parameter blob)";
    case BlobStatus::kBadVersion:
      return "unsupported schema version";
    case BlobStatus::kBadLength:
      return "payload length does not match the schema";
    case BlobStatus::kBadCrc:
      return "CRC-32 mismatch (corrupted)";
    case BlobStatus::kFieldOutOfRange:
      return "field out of range";
    case BlobStatus::kNotFinite:
      return "field is not a finite number";
    case BlobStatus::kInconsistent:
      return "fields contradict each other";
    case BlobStatus::kBufferTooSmall:
      return "output buffer too small";
    case BlobStatus::kNotIntegral:
      return "field must be a whole number";
  }
  return "unknown";
}

const char* ToString(Rule rule) {
  static constexpr CodeText kTexts[] = {STEMCUT_PARAM_RULES(STEMCUT_CODE_TEXT)};
  return LookUpCode(kTexts, static_cast<uint8_t>(rule), "unknown rule");
}

namespace {

// One field of a stored set against its range, in the field's own type (no
// double arithmetic: this runs on the MCU for every stored or received set).
Result CheckStored(const ParamSet& set, const FieldSpec& f) {
  const auto* base = reinterpret_cast<const uint8_t*>(&set) + f.offset;
  switch (f.type) {
    case FieldType::kU8:
      if (static_cast<float>(*base) < f.min_f32 || static_cast<float>(*base) > f.max_f32)
        return {BlobStatus::kFieldOutOfRange, &f};
      return {};
    case FieldType::kU16: {
      uint16_t v;
      std::memcpy(&v, base, sizeof v);
      if (static_cast<float>(v) < f.min_f32 || static_cast<float>(v) > f.max_f32)
        return {BlobStatus::kFieldOutOfRange, &f};
      return {};
    }
    case FieldType::kF32: {
      float v;
      std::memcpy(&v, base, sizeof v);
      if (!std::isfinite(v)) return {BlobStatus::kNotFinite, &f};
      if (!(v >= f.min_f32 && v <= f.max_f32)) return {BlobStatus::kFieldOutOfRange, &f};
      return {};
    }
  }
  return {BlobStatus::kFieldOutOfRange, &f};
}

bool RuleHolds(Rule rule, const ParamSet& set) {
  switch (rule) {
    case Rule::kTrapperOpensBelowClosed:
      return set.trapper_open_deg < set.trapper_closed_deg;
    case Rule::kExpectedCutWithinOnTimeLimit:
      return set.expected_cut_time_s <= set.laser_on_time_limit_s;
  }
  return false;
}

// The field a broken rule is reported against.
const FieldSpec* RuleField(Rule rule) {
  return FindField(rule == Rule::kTrapperOpensBelowClosed ? "trapper_open_deg"
                                                          : "expected_cut_time_s");
}

}  // namespace

Result Validate(const ParamSet& set) {
  for (const FieldSpec& f : kFields) {
    const Result r = CheckStored(set, f);
    if (!r.ok()) return r;
  }
#define STEMCUT_PARAM_RULE_CHECK(number, name, text) \
  if (!RuleHolds(Rule::name, set))                   \
    return {BlobStatus::kInconsistent, RuleField(Rule::name), number};
  STEMCUT_PARAM_RULES(STEMCUT_PARAM_RULE_CHECK)
#undef STEMCUT_PARAM_RULE_CHECK
  return {};
}

Result Encode(const ParamSet& set, uint8_t* out, size_t capacity, size_t* written) {
  const Result valid = Validate(set);
  if (!valid.ok()) return valid;
  const size_t payload = PayloadSize();
  const size_t total = kHeaderSize + payload + kCrcSize;
  if (capacity < total) return {BlobStatus::kBufferTooSmall, nullptr};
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
  if (size < kHeaderSize) return {BlobStatus::kTooShort, nullptr};
  if (GetU32(data) != kMagic) return {BlobStatus::kBadMagic, nullptr};
  if (GetU16(data + 4) != kSchemaVersion) return {BlobStatus::kBadVersion, nullptr};
  const size_t payload = GetU16(data + 6);
  if (payload != PayloadSize()) return {BlobStatus::kBadLength, nullptr};
  const size_t total = kHeaderSize + payload + kCrcSize;
  if (size < total) return {BlobStatus::kTooShort, nullptr};
  if (size > total) return {BlobStatus::kTooLong, nullptr};
  if (GetU32(data + kHeaderSize + payload) != Crc32(data, kHeaderSize + payload)) {
    return {BlobStatus::kBadCrc, nullptr};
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
