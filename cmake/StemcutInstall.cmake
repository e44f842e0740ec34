# cmake --install: the stemcut executable, the libraries with their headers, and
# a package config so another project can find_package(stemcut) and link
# stemcut::analysis and friends.
include(CMakePackageConfigHelpers)

install(FILES "${STEMCUT_GENERATED_INCLUDE_DIR}/stemcut/version.h"
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stemcut)
install(TARGETS stemcut RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS stemcut_commands RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/stemcut)
# The shipped data (paper tables, configs, studies, videos, the sim scene) and
# the committed fits the scene and studies point at, as in the source tree, so
# an installed `stemcut run` or `stemcut sim` finds its defaults (ShippedFile).
install(DIRECTORY "${PROJECT_SOURCE_DIR}/data" "${PROJECT_SOURCE_DIR}/fits"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/stemcut")
install(
  EXPORT stemcutTargets
  NAMESPACE stemcut::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/stemcut)
configure_package_config_file(
  "${PROJECT_SOURCE_DIR}/cmake/stemcutConfig.cmake.in" "${PROJECT_BINARY_DIR}/stemcutConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/stemcut)
write_basic_package_version_file("${PROJECT_BINARY_DIR}/stemcutConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/stemcutConfig.cmake"
              "${PROJECT_BINARY_DIR}/stemcutConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/stemcut)
