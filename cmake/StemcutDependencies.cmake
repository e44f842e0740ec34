# Every dependency comes from a Debian package (see scripts/setup.sh).
find_package(fmt 9 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only Boost.Math distributions
find_package(Ceres 2.1 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # localize: rig transforms in its headers
find_package(Threads REQUIRED)  # localize: cameras and clustering slabs on threads
find_package(NLopt 2.7 CONFIG REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(OpenSSL 3 REQUIRED)  # SHA-256 for provenance
# OpenCV's image processing on frames; not imgcodecs, which loads about 80
# shared libraries (GDAL, GDCM, ...) at every start: PNGs are written with libpng.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)  # the review page's frames: small JPEGs inline
find_package(PkgConfig REQUIRED)
# FFmpeg's libraries: decoding with container timestamps, no BGR conversion of every frame.
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
# PLplot: deterministic SVG and PNG figures.
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot-c++)
