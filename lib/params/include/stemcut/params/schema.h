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
inline constexpr uint16_t kSchemaVersion = 1;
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

// A field's value as a double, and setting it (rounded for integer fields).
double GetField(const ParamSet& set, const FieldSpec& field);
void SetField(ParamSet* set, const FieldSpec& field, double value);

// The compiled-in defaults (every field's default, zero provenance).
ParamSet Defaults();

enum class Status : uint8_t {
  kOk = 0,
  kTooShort,  // fewer bytes than a header, or than the header's length implies
  kTooLong,   // more bytes than the header's length implies
  kBadMagic,
  kBadVersion,
  kBadLength,  // payload length differs from this schema's
  kBadCrc,
  kFieldOutOfRange,  // a field lies outside [min, max]; `field` names it
  kNotFinite,        // a float field is NaN or infinite; `field` names it
  kInconsistent,     // fields contradict each other (trapper open >= closed)
  kBufferTooSmall,
};
const char* ToString(Status status);

struct Result {
  Status status = Status::kOk;
  const FieldSpec* field = nullptr;  // the offending field, when there is one
  bool ok() const { return status == Status::kOk; }
};

// Checks every field against its range (and the cross-field rules).
Result Validate(const ParamSet& set);
// Writes the blob into out[0, capacity); *written gets its size. Validates first.
Result Encode(const ParamSet& set, uint8_t* out, size_t capacity, size_t* written);
// Reads and validates a blob of exactly `size` bytes.
Result Decode(const uint8_t* data, size_t size, ParamSet* out);

}  // namespace stemcut::params
