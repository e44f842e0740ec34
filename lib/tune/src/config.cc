#include "stemcut/tune/config.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "stemcut/core/error.h"
#include "stemcut/core/yaml_input.h"
#include "stemcut/paramio/param_files.h"
#include "stemcut/params/schema.h"

namespace stemcut::tune {
namespace {

// Reads the numbers of `fields` (key → target) from a mapping; every key of
// the mapping must be known, every field present.
void ReadNumbers(const std::string& path, const YAML::Node& map, const std::string& prefix,
                 const std::map<std::string, double*>& fields,
                 const std::set<std::string>& sections = {}) {
  std::set<std::string> known = sections;
  for (const auto& [k, v] : fields) known.insert(k);
  CheckYamlKeys(path, map, prefix, known);
  for (const auto& [key, target] : fields) {
    const YAML::Node node = map[key];
    if (!node) {
      throw InputError(YamlWhere(path, map, prefix + key), "missing key '" + prefix + key + "'");
    }
    try {
      *target = node.as<double>();
    } catch (const YAML::Exception&) {
      throw InputError(YamlWhere(path, node, prefix + key),
                       "expected a number for '" + prefix + key + "', got '" +
                           (node.IsScalar() ? node.Scalar() : std::string("a non-scalar")) + "'");
    }
    if (!std::isfinite(*target)) {
      throw InputError(YamlWhere(path, node, prefix + key),
                       "'" + prefix + key + "' must be finite");
    }
  }
}

YAML::Node Section(const std::string& path, const YAML::Node& root, const std::string& name) {
  const YAML::Node node = root[name];
  if (!node || !node.IsMap()) {
    throw InputError(YamlWhere(path, root, name), "missing section '" + name + "' (a mapping)");
  }
  return node;
}

// Where a Validate() message points: its first word is the dotted key
// ("lens.focal_length_tolerance must be ..."); its line, when the file has it.
SourceLocation WhereOf(const std::string& path, const YAML::Node& root,
                       const std::string& message) {
  size_t n = 0;
  while (n < message.size() && (std::isalnum(static_cast<unsigned char>(message[n])) ||
                                message[n] == '_' || message[n] == '.'))
    ++n;
  const std::string key = message.substr(0, n);
  YAML::Node node = root;
  size_t start = 0;
  while (start < key.size()) {
    const size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (!node.IsMap() || !node[part]) return InFile(path);
    node = node[part];
    start = dot == std::string::npos ? key.size() : dot + 1;
  }
  return key.empty() ? InFile(path) : YamlWhere(path, node, key);
}

}  // namespace

bool HarvesterConfig::Validate(std::string* error) const {
  auto fail = [&](std::string m) {
    *error = std::move(m);
    return false;
  };
  if (!(lateral_speed_mm_s > 0.0)) return fail("lateral_speed_mm_s must be > 0");
  if (!(lateral_stroke_mm > 0.0)) return fail("lateral_stroke_mm must be > 0");
  if (!(max_stem_diameter_mm > 0.0)) return fail("max_stem_diameter_mm must be > 0");
  if (!(typical_stem_diameter_mm > 0.0 && typical_stem_diameter_mm <= max_stem_diameter_mm)) {
    return fail("typical_stem_diameter_mm must be in (0, max_stem_diameter_mm]");
  }
  if (!(on_time_safety_margin >= 1.0)) return fail("on_time_safety_margin must be >= 1");
  if (!(trapper_open_deg < trapper_closed_deg)) {
    return fail("trapper_open_deg must be below trapper_closed_deg");
  }
  if (!(beam_debounce_ms >= 1.0)) return fail("beam_debounce_ms must be >= 1");
  return true;
}

OpticsConfig ReadOpticsConfig(const std::string& path) {
  return WithYamlErrors(path, [&] {
    const YAML::Node root = LoadYamlMap(path);
    OpticsConfig c;
    ReadNumbers(path, root, "", {}, {"laser", "lens", "placement"});
    const YAML::Node laser = Section(path, root, "laser");
    std::map<std::string, double*> laser_fields = {{"wavelength_nm", &c.laser.wavelength_nm},
                                                   {"m2", &c.laser.m2},
                                                   {"beam_diameter_mm", &c.laser.beam_diameter_mm}};
    // values_confirmed is a flag, read apart from the numbers.
    YAML::Node laser_numbers = YAML::Clone(laser);
    if (laser_numbers["values_confirmed"]) {
      try {
        c.laser.values_confirmed = laser_numbers["values_confirmed"].as<bool>();
      } catch (const YAML::Exception&) {
        throw InputError(YamlWhere(path, laser["values_confirmed"], "laser.values_confirmed"),
                         "expected true or false for 'laser.values_confirmed'");
      }
      laser_numbers.remove("values_confirmed");
    }
    ReadNumbers(path, laser_numbers, "laser.", laser_fields);
    ReadNumbers(path, Section(path, root, "lens"), "lens.",
                {{"focal_length_mm", &c.lens.focal_length_mm},
                 {"focal_length_tolerance", &c.lens.focal_length_tolerance}});
    ReadNumbers(path, Section(path, root, "placement"), "placement.",
                {{"lens_distance_min_mm", &c.placement.lens_distance_min_mm},
                 {"lens_distance_max_mm", &c.placement.lens_distance_max_mm},
                 {"groove_width_mm", &c.placement.groove_width_mm}});
    std::string error;
    if (!c.Validate(&error)) throw InputError(WhereOf(path, root, error), error);
    return c;
  });
}

HarvesterConfig ReadHarvesterConfig(const std::string& path) {
  return WithYamlErrors(path, [&] {
    const YAML::Node root = LoadYamlMap(path);
    HarvesterConfig c;
    ReadNumbers(path, root, "",
                {{"lateral_speed_mm_s", &c.lateral_speed_mm_s},
                 {"lateral_stroke_mm", &c.lateral_stroke_mm},
                 {"max_stem_diameter_mm", &c.max_stem_diameter_mm},
                 {"typical_stem_diameter_mm", &c.typical_stem_diameter_mm},
                 {"on_time_safety_margin", &c.on_time_safety_margin},
                 {"approach_below_mm", &c.approach_below_mm},
                 {"approach_above_mm", &c.approach_above_mm},
                 {"trapper_open_deg", &c.trapper_open_deg},
                 {"trapper_closed_deg", &c.trapper_closed_deg},
                 {"beam_debounce_ms", &c.beam_debounce_ms}});
    // Keys that become controller parameters are held to the controller's
    // schema here, on the number as written, with its line.
    for (const char* key :
         {"lateral_speed_mm_s", "lateral_stroke_mm", "approach_below_mm", "approach_above_mm",
          "trapper_open_deg", "trapper_closed_deg", "beam_debounce_ms"}) {
      const params::FieldSpec* field = params::FindField(key);
      const std::string problem = paramio::DescribeValueProblem(*field, root[key].as<double>());
      if (!problem.empty()) throw InputError(YamlWhere(path, root[key], key), problem);
    }
    std::string error;
    if (!c.Validate(&error)) throw InputError(WhereOf(path, root, error), error);
    return c;
  });
}

}  // namespace stemcut::tune
