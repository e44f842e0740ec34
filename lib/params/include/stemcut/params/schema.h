// The tuned parameter set the harvester controller runs on, defined once.
//
// The schema table below drives everything: the binary blob (params.bin), the
// JSON form (params.json), the generated C++ header of constexpr defaults,
// validation (every field's min and max are the hard limits of limits.h or
// tighter), and `stemcut params show`. Freestanding C++: no heap, no
// exceptions, no RTTI; errors are values. Shared by host tools and firmware.
//
// Binary layout, little-endian, no padding:
//   offset  size  field
//   0       4     magic "SCP1" (0x31504353)
//   4       2     schema version
//   6       2     payload length in bytes
//   8       n     payload: the fields in schema order, each in its type's size
//   8+n     4     CRC-32 of bytes [0, 8+n)
#pragma once

#include <cstddef>
#include <cstdint>

namespace stemcut::params {

inline constexpr uint32_t kMagic = 0x31504353u;  // "SCP1" read little-endian
inline constexpr uint16_t kSchemaVersion = 2;    // 2: values_confirmed added
inline constexpr size_t kHeaderSize = 8;
inline constexpr size_t kCrcSize = 4;
inline constexpr size_t kProvenanceSize = 16;  // first 16 bytes of the inputs' SHA-256

enum class FieldType : uint8_t { kU8, kU16, kF32 };

enum class FocusSide : uint8_t {
  kBeforeFocus = 0,  // stem between lens and focus (converging beam)
  kBeyondFocus = 1,  // stem past the focus (diverging beam)
};

// The parameter set as the controller holds it.
struct ParamSet {
  float spot_diameter_mm;               // spot diameter on the stem at nominal focus
  float lens_distance_mm;               // lens centre plane to the stem (groove centre)
  uint8_t focus_side;                   // FocusSide
  float lateral_speed_mm_s;             // lens stage sweep speed
  float lateral_stroke_mm;              // lens stage sweep stroke
  float expected_cut_time_s;            // predicted mean cut time, for the cycle plan
  float laser_on_time_limit_s;          // the laser goes off at this on-time, whatever happens
  float approach_below_mm;              // start this far below the fruit's lower bound
  float approach_above_mm;              // rise this far above the fruit's top
  float trapper_open_deg;               // trapper servo angle, open
  float trapper_closed_deg;             // trapper servo angle, closed
  uint16_t beam_debounce_ms;            // photo-interrupter debounce
  uint8_t values_confirmed;             // 1: no tuning input was a placeholder; 0: some were
  uint8_t provenance[kProvenanceSize];  // SHA-256 (first 16 bytes) of the tuning inputs
};

struct FieldSpec {
  const char* name;  // JSON key and header constant, unit in the name
  const char* unit;  // for tables
  FieldType type;
  double min;  // valid range, inclusive
  double max;
  double default_value;
  size_t offset;        // offsetof(ParamSet, field)
  const char* meaning;  // one line
  // The range in the field's own precision, for the checks on the MCU (no
  // double arithmetic there): min/max rounded to float for kF32 fields.
  float min_f32;
  float max_f32;
};

// The numeric fields in blob order (the provenance bytes follow them).
const FieldSpec* Fields();
size_t FieldCount();
// The field called `name`, or nullptr.
const FieldSpec* FindField(const char* name);

inline constexpr size_t FieldSize(FieldType t) {
  return t == FieldType::kU8 ? 1 : (t == FieldType::kU16 ? 2 : 4);
}
// Payload bytes: every field plus the provenance.
size_t PayloadSize();
inline size_t BlobSize() {
  return kHeaderSize + PayloadSize() + kCrcSize;
}
inline constexpr size_t kMaxBlobSize = 128;

// A field's value as a double.
double GetField(const ParamSet& set, const FieldSpec& field);

// The compiled-in defaults (every field's default, zero provenance).
ParamSet Defaults();

// Why a blob or a set was refused. The numbers go over the serial link
// (a refused parameter write carries them), so they never change meaning.
enum class BlobStatus : uint8_t {
  kOk = 0,
  kTooShort = 1,  // fewer bytes than a header, or than the header's length implies
  kTooLong = 2,   // more bytes than the header's length implies
  kBadMagic = 3,
  kBadVersion = 4,
  kBadLength = 5,  // payload length differs from this schema's
  kBadCrc = 6,
  kFieldOutOfRange = 7,  // a field lies outside [min, max]; `field` names it
  kNotFinite = 8,        // a float field is NaN or infinite; `field` names it
  kInconsistent = 9,     // a cross-field rule is broken; `rule` names it
  kBufferTooSmall = 10,
  kNotIntegral = 11,  // an integer field was given a fractional value; `field` names it
};
const char* ToString(BlobStatus status);

// Rules between fields, each with a number (sent over the link with a
// refusal) and the text that states it.
#define STEMCUT_PARAM_RULES(X)                                                        \
  X(0, kTrapperOpensBelowClosed, "trapper_open_deg must be below trapper_closed_deg") \
  X(1, kExpectedCutWithinOnTimeLimit, "expected_cut_time_s must not exceed laser_on_time_limit_s")

enum class Rule : uint8_t {
#define STEMCUT_PARAM_RULE_ENUM(number, name, text) name = number,
  STEMCUT_PARAM_RULES(STEMCUT_PARAM_RULE_ENUM)
#undef STEMCUT_PARAM_RULE_ENUM
};
const char* ToString(Rule rule);
inline constexpr uint8_t kNoIndex = 0xFF;  // "no field" / "no rule" on the wire

struct Result {
  BlobStatus status = BlobStatus::kOk;
  const FieldSpec* field = nullptr;  // the offending field, when there is one
  uint8_t rule = kNoIndex;           // the broken Rule, for kInconsistent
  bool ok() const { return status == BlobStatus::kOk; }
};

// Index of `field` in Fields(), or kNoIndex for nullptr.
uint8_t FieldIndex(const FieldSpec* field);

// A value for `field` as any reader gets it (a double from JSON, YAML or a
// header): finite, a whole number for integer fields, and within [min, max]
// in the field's own precision. Checked on the value, before any conversion,
// so 257 is never taken for the uint8_t 1.
[[nodiscard]] Result CheckFieldValue(const FieldSpec& field, double value);
// Sets a field from a checked value; refuses (and leaves `set` unchanged)
// what CheckFieldValue refuses.
[[nodiscard]] Result SetField(ParamSet* set, const FieldSpec& field, double value);
// Sets a field without any check (rounding integer fields, wrapping as the
// C++ conversion does): for decoders and tests that build invalid sets.
void SetFieldUnchecked(ParamSet* set, const FieldSpec& field, double value);

// Checks every field against its range, then the cross-field rules.
Result Validate(const ParamSet& set);
// Writes the blob into out[0, capacity); *written gets its size. Validates first.
Result Encode(const ParamSet& set, uint8_t* out, size_t capacity, size_t* written);
// Reads and validates a blob of exactly `size` bytes.
Result Decode(const uint8_t* data, size_t size, ParamSet* out);

}  // namespace stemcut::params
