// The three forms of a parameter set, all generated from the one schema in
// stemcut/params/schema.h: params.bin (the blob the firmware loads),
// params.json (units in the names) and params.h (constexpr defaults the
// firmware compiles in). Reading any form validates it; a problem is an
// InputError naming the file and, where there is one, the field.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "stemcut/core/output_table.h"
#include "stemcut/params/schema.h"

namespace stemcut::paramio {

inline constexpr char kParamsJsonSchema[] = "stemcut.params/2";

std::vector<uint8_t> ParamsToBlob(const params::ParamSet& set);
std::string ParamsToJson(const params::ParamSet& set);
// `source` is named in the header's comment.
std::string ParamsToHeader(const params::ParamSet& set, const std::string& source);

params::ParamSet ParamsFromBlob(const std::vector<uint8_t>& blob, const std::string& path);
params::ParamSet ParamsFromJson(const std::string& text, const std::string& path);
params::ParamSet ParamsFromHeader(const std::string& text, const std::string& path);

enum class ParamForm { kBin, kJson, kHeader };
const char* ToString(ParamForm form);
// Reads a file in any form (by its first bytes: the blob magic, '{', or C++).
params::ParamSet ReadParamFile(const std::string& path, ParamForm* form = nullptr);

// The C++ constant name of a field: "laser_on_time_limit_s" → "kLaserOnTimeLimitS".
std::string ConstantName(const char* field_name);
// "field laser_on_time_limit_s = 45 is out of range [0.5, 30] s" etc.
// The set as a table: field, value, unit, min, max, default, meaning (and provenance).
OutputTable ParamsTable(const params::ParamSet& set);

// Writes params.bin, params.json and params.h into `dir` (atomically; all three
// are encoded before any is written). `source` names the tuned file in params.h.
// Returns the blob's size in bytes.
size_t WriteParamFiles(const params::ParamSet& set, const std::string& dir,
                       const std::string& source);

std::string DescribeProblem(const params::Result& result, const params::ParamSet* set);
// Empty when `value` is acceptable for `field` (params::CheckFieldValue),
// else "name = value is out of range (expected [min, max] unit)" or the like.
std::string DescribeValueProblem(const params::FieldSpec& field, double value);

}  // namespace stemcut::paramio
