# Every dependency comes from a Debian package (see scripts/setup.sh).
find_package(fmt 9 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math distributions
find_package(Ceres 2.1 REQUIRED)
find_package(NLopt 2.7 CONFIG REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(OpenSSL 3 REQUIRED)  # SHA-256 for provenance
