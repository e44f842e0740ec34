#include "stemcut/paramio/param_files.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "stemcut/core/atomic_file.h"
#include "stemcut/core/error.h"
#include "stemcut/core/json_input.h"
#include "stemcut/core/sha256.h"
#include "stemcut/core/text.h"

namespace stemcut::paramio {
namespace {

using params::FieldSpec;
using params::FieldType;
using params::ParamSet;

// Shortest text that reads back as the same value in the field's type.
std::string FieldText(const ParamSet& set, const FieldSpec& f) {
  const double v = params::GetField(set, f);
  if (f.type == FieldType::kF32) return fmt::format("{}", static_cast<float>(v));
  return fmt::format("{}", static_cast<long long>(v));
}

std::string Range(const FieldSpec& f) {
  return fmt::format("[{:g}, {:g}]{}{}", f.min, f.max, *f.unit ? " " : "", f.unit);
}

// A C++ float literal: "96" → "96.0f", "0.7656636f" as is.
std::string FloatLiteral(std::string text) {
  if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
  return text + "f";
}

ParamSet Checked(const ParamSet& set, const std::string& path) {
  const params::Result r = params::Validate(set);
  if (!r.ok()) throw InputError({path, 0, 0, ""}, DescribeProblem(r, &set));
  return set;
}

bool ParseHexBytes(const std::string& hex, uint8_t* out, size_t size) {
  if (hex.size() != 2 * size) return false;
  for (size_t i = 0; i < size; ++i) {
    unsigned v = 0;
    if (std::sscanf(hex.c_str() + 2 * i, "%2x", &v) != 1) return false;
    out[i] = static_cast<uint8_t>(v);
  }
  return true;
}

}  // namespace

std::string ConstantName(const char* field_name) {
  std::string out = "k";
  bool upper = true;
  for (const char* c = field_name; *c; ++c) {
    if (*c == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(*c))) : *c;
    upper = false;
  }
  return out;
}

std::string DescribeProblem(const params::Result& result, const params::ParamSet* set) {
  if (result.status == params::BlobStatus::kInconsistent && result.rule != params::kNoIndex) {
    return fmt::format("the rule \"{}\" is broken{}",
                       params::ToString(static_cast<params::Rule>(result.rule)),
                       set ? fmt::format(" (trapper_open_deg {}, trapper_closed_deg {}, "
                                         "expected_cut_time_s {}, laser_on_time_limit_s {})",
                                         set->trapper_open_deg, set->trapper_closed_deg,
                                         set->expected_cut_time_s, set->laser_on_time_limit_s)
                           : std::string());
  }
  if (result.field && set &&
      (result.status == params::BlobStatus::kFieldOutOfRange ||
       result.status == params::BlobStatus::kNotFinite)) {
    return fmt::format(
        "field {} = {} is {} (expected {})", result.field->name, FieldText(*set, *result.field),
        result.status == params::BlobStatus::kNotFinite ? "not finite" : "out of range",
        Range(*result.field));
  }
  if (result.field) {
    return fmt::format(
        "field {}: {} (expected {}{})", result.field->name, params::ToString(result.status),
        result.field->type == FieldType::kF32 ? "" : "a whole number in ", Range(*result.field));
  }
  return params::ToString(result.status);
}

std::string DescribeValueProblem(const params::FieldSpec& field, double value) {
  const params::Result r = params::CheckFieldValue(field, value);
  if (r.ok()) return {};
  const char* what = r.status == params::BlobStatus::kNotFinite     ? "not a finite number"
                     : r.status == params::BlobStatus::kNotIntegral ? "not a whole number"
                                                                    : "out of range";
  return fmt::format("{} = {} is {} (expected {}{})", field.name, value, what,
                     field.type == FieldType::kF32 ? "" : "a whole number in ", Range(field));
}

const char* ToString(ParamForm form) {
  switch (form) {
    case ParamForm::kBin:
      return "bin";
    case ParamForm::kJson:
      return "json";
    case ParamForm::kHeader:
      return "header";
  }
  return "unknown";
}

std::vector<uint8_t> ParamsToBlob(const ParamSet& set) {
  std::vector<uint8_t> blob(params::kMaxBlobSize);
  size_t written = 0;
  const params::Result r = params::Encode(set, blob.data(), blob.size(), &written);
  if (!r.ok()) throw InputError("cannot encode the parameter set: " + DescribeProblem(r, &set));
  blob.resize(written);
  return blob;
}

std::string ParamsToJson(const ParamSet& set) {
  nlohmann::ordered_json j;
  j["schema"] = kParamsJsonSchema;
  j["schema_version"] = params::kSchemaVersion;
  nlohmann::ordered_json fields = nlohmann::ordered_json::object();
  for (size_t i = 0; i < params::FieldCount(); ++i) {
    const FieldSpec& f = params::Fields()[i];
    // Through the shortest text of the field's own type, so the value reads
    // back bit-exactly.
    fields[f.name] = f.type == FieldType::kF32
                         ? nlohmann::ordered_json(std::stod(FieldText(set, f)))
                         : nlohmann::ordered_json(std::stoll(FieldText(set, f)));
  }
  j["fields"] = fields;
  j["provenance"] = ToHex(set.provenance, params::kProvenanceSize);
  return DumpJson(j) + "\n";
}

std::string ParamsToHeader(const ParamSet& set, const std::string& source) {
  std::string out =
      "// Generated by `stemcut export` from " + source +
      ". Do not edit: re-run the export.\n"
      "// The harvester controller's compiled-in parameter defaults (schema version " +
      std::to_string(params::kSchemaVersion) + ").\n" +
      (set.values_confirmed
           ? std::string()
           : std::string("// values_confirmed = 0: tuned from placeholder inputs (e.g. the laser's "
                         "M^2 and beam diameter);\n// confirm them and tune again before relying "
                         "on the spot diameter and lens distance.\n")) +
      "#pragma once\n\n#include <cstdint>\n\n"
      "namespace stemcut::params::tuned {\n\n";
  for (size_t i = 0; i < params::FieldCount(); ++i) {
    const FieldSpec& f = params::Fields()[i];
    const char* type =
        f.type == FieldType::kF32 ? "float" : (f.type == FieldType::kU16 ? "uint16_t" : "uint8_t");
    out += fmt::format("// {}; {}\n", f.meaning, Range(f));
    out += fmt::format(
        "inline constexpr {} {} = {};\n", type, ConstantName(f.name),
        f.type == FieldType::kF32 ? FloatLiteral(FieldText(set, f)) : FieldText(set, f));
  }
  out += "// First 16 bytes of the SHA-256 of the inputs the set was tuned from.\n";
  out += "inline constexpr uint8_t kProvenance[16] = {";
  for (size_t i = 0; i < params::kProvenanceSize; ++i) {
    out += fmt::format("{}0x{:02x}", i ? ", " : "", set.provenance[i]);
  }
  out += "};\n\n}  // namespace stemcut::params::tuned\n";
  return out;
}

ParamSet ParamsFromBlob(const std::vector<uint8_t>& blob, const std::string& path) {
  ParamSet set;
  const params::Result r = params::Decode(blob.data(), blob.size(), &set);
  if (!r.ok()) {
    // Out-of-range values are reported with the offending value: decode the
    // fields without validation to show it.
    if (r.status == params::BlobStatus::kFieldOutOfRange ||
        r.status == params::BlobStatus::kNotFinite) {
      ParamSet raw = params::Defaults();
      const uint8_t* p = blob.data() + params::kHeaderSize;
      for (size_t i = 0; i < params::FieldCount(); ++i) {
        const FieldSpec& f = params::Fields()[i];
        auto* dst = reinterpret_cast<uint8_t*>(&raw) + f.offset;
        std::memcpy(dst, p, params::FieldSize(f.type));  // host is little-endian like the blob
        p += params::FieldSize(f.type);
      }
      throw InputError({path, 0, 0, ""}, DescribeProblem(r, &raw));
    }
    throw InputError({path, 0, 0, ""}, DescribeProblem(r, nullptr));
  }
  return set;
}

ParamSet ParamsFromJson(const std::string& text, const std::string& path) {
  const nlohmann::json j = ParseJson(text, path);
  if (!j.is_object())
    throw InputError(InFile(path), "expected a JSON object, got " + JsonKindName(j));
  if (!j.contains("schema") || !j["schema"].is_string() ||
      j["schema"].get<std::string>() != kParamsJsonSchema) {
    throw InputError(InFile(path),
                     std::string("expected \"schema\": \"") + kParamsJsonSchema + "\"");
  }
  if (JsonInteger(path, j, "", "schema_version") != params::kSchemaVersion) {
    throw InputError(InFile(path), fmt::format("unsupported schema_version {} (expected {})",
                                               j["schema_version"].dump(), params::kSchemaVersion));
  }
  for (const auto& [key, value] : j.items()) {
    if (key != "schema" && key != "schema_version" && key != "fields" && key != "provenance") {
      throw InputError(InFile(path), "unknown key '" + key +
                                         "'; expected schema, schema_version, fields, provenance");
    }
  }
  const nlohmann::json& fields = JsonMember(path, j, "", "fields");
  if (!fields.is_object())
    throw InputError(InFile(path), "'fields' must be an object, got " + JsonKindName(fields));
  ParamSet set = params::Defaults();
  for (const auto& [key, value] : fields.items()) {
    if (!params::FindField(key.c_str())) {
      throw InputError(InFile(path), "unknown field '" + key + "'");
    }
  }
  for (size_t i = 0; i < params::FieldCount(); ++i) {
    const FieldSpec& f = params::Fields()[i];
    if (!fields.contains(f.name))
      throw InputError(InFile(path), std::string("missing field ") + f.name);
    const double x = JsonNumber(path, fields, "fields", f.name);
    // Checked as the number it is, before any conversion to the field's type.
    if (const std::string problem = DescribeValueProblem(f, x); !problem.empty()) {
      throw InputError(InFile(path), "field " + problem);
    }
    (void)params::SetField(&set, f, x);
  }
  const std::string hex = JsonString(path, j, "", "provenance");
  if (!ParseHexBytes(hex, set.provenance, params::kProvenanceSize)) {
    throw InputError({path, 0, 0, "provenance"}, "provenance must be 32 hex digits");
  }
  return Checked(set, path);
}

ParamSet ParamsFromHeader(const std::string& text, const std::string& path) {
  ParamSet set = params::Defaults();
  const std::regex constant(
      R"(inline constexpr (float|uint8_t|uint16_t) (k\w+) = ([-+0-9.eE]+)f?;)");
  std::vector<bool> seen(params::FieldCount(), false);
  for (auto it = std::sregex_iterator(text.begin(), text.end(), constant);
       it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[2];
    for (size_t i = 0; i < params::FieldCount(); ++i) {
      const FieldSpec& f = params::Fields()[i];
      if (ConstantName(f.name) == name) {
        if (seen[i]) throw InputError(InFile(path), "constant " + name + " is defined twice");
        const std::string literal = (*it)[3];
        double x = 0.0;
        try {
          x = std::stod(literal);
        } catch (const std::exception&) {
          throw InputError({path, 0, 0, f.name}, "constant " + name + " = " + literal +
                                                     " is not a number a double holds");
        }
        if (const std::string problem = DescribeValueProblem(f, x); !problem.empty()) {
          throw InputError(InFile(path), "constant " + name + ": " + problem);
        }
        (void)params::SetField(&set, f, x);
        seen[i] = true;
      }
    }
  }
  for (size_t i = 0; i < params::FieldCount(); ++i) {
    if (!seen[i]) {
      throw InputError({path, 0, 0, params::Fields()[i].name},
                       "missing constant " + ConstantName(params::Fields()[i].name));
    }
  }
  const std::regex provenance(R"(kProvenance\[16\] = \{([^}]*)\})");
  std::smatch m;
  if (!std::regex_search(text, m, provenance)) {
    throw InputError({path, 0, 0, "provenance"}, "missing constant kProvenance");
  }
  std::istringstream bytes(m[1].str());
  std::string token;
  size_t i = 0;
  static const std::regex byte_literal(R"(\s*0[xX]([0-9a-fA-F]{1,2})\s*)");
  while (std::getline(bytes, token, ',') && i < params::kProvenanceSize) {
    std::smatch b;
    if (!std::regex_match(token, b, byte_literal)) {
      throw InputError(
          {path, 0, 0, "provenance"},
          fmt::format("kProvenance byte {}: expected 0x00 to 0xff, got '{}'", i, Printable(token)));
    }
    set.provenance[i++] = static_cast<uint8_t>(std::stoul(b[1].str(), nullptr, 16));
  }
  if (i != params::kProvenanceSize)
    throw InputError({path, 0, 0, "provenance"}, "kProvenance needs 16 bytes");
  return Checked(set, path);
}

ParamSet ReadParamFile(const std::string& path, ParamForm* form) {
  const std::string bytes = ReadFile(path, kMaxConfigBytes);
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "SCP1", 4) == 0) {
    if (form) *form = ParamForm::kBin;
    return ParamsFromBlob(std::vector<uint8_t>(bytes.begin(), bytes.end()), path);
  }
  size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && bytes[first] == '{') {
    if (form) *form = ParamForm::kJson;
    return ParamsFromJson(bytes, path);
  }
  if (bytes.find("namespace stemcut::params::tuned") != std::string::npos) {
    if (form) *form = ParamForm::kHeader;
    return ParamsFromHeader(bytes, path);
  }
  throw InputError({path, 0, 0, ""},
                   "not a parameter file: expected a params.bin blob (magic SCP1), params.json or "
                   "a generated params.h");
}

OutputTable ParamsTable(const params::ParamSet& set) {
  OutputTable table;
  table.columns = {"field", "value", "unit", "min", "max", "default", "meaning"};
  for (size_t i = 0; i < params::FieldCount(); ++i) {
    const params::FieldSpec& f = params::Fields()[i];
    table.AddRow({std::string(f.name), params::GetField(set, f), std::string(f.unit), f.min, f.max,
                  f.default_value, std::string(f.meaning)});
  }
  table.AddRow({std::string("provenance"), ToHex(set.provenance, params::kProvenanceSize),
                std::string(), Cell(), Cell(), Cell(),
                std::string("SHA-256 (first 16 bytes) of the tuning inputs")});
  return table;
}

size_t WriteParamFiles(const params::ParamSet& set, const std::string& dir,
                       const std::string& source) {
  const std::filesystem::path d(dir);
  const std::vector<uint8_t> blob = ParamsToBlob(set);
  const std::string json = ParamsToJson(set);
  const std::string header = ParamsToHeader(set, source);
  WriteFileAtomic(d / "params.bin",
                  std::string_view(reinterpret_cast<const char*>(blob.data()), blob.size()));
  WriteFileAtomic(d / "params.json", json);
  WriteFileAtomic(d / "params.h", header);
  return blob.size();
}

}  // namespace stemcut::paramio
