stemcut_add_library(
  NAME core
  SOURCES src/vocabulary.cc src/error.cc src/csv.cc src/atomic_file.cc src/output_table.cc
          src/number.cc src/random.cc src/sha256.cc
  PUBLIC_DEPS nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt OpenSSL::Crypto)
