stemcut_add_library(
  NAME core
  SOURCES src/vocabulary.cc src/error.cc src/csv.cc src/atomic_file.cc src/output_table.cc
          src/number.cc src/random.cc src/sha256.cc src/yaml_input.cc src/text.cc src/json_input.cc
  PUBLIC_DEPS nlohmann_json::nlohmann_json yaml-cpp
  PRIVATE_DEPS fmt::fmt OpenSSL::Crypto)
