# cpack -G DEB: a Debian package of what `cmake --install` puts in place
# (bin/stemcut and its command runner, the man pages and bash completion,
# the shipped data and fits, the libraries with headers and the
# find_package files), with its run-time dependencies worked out by
# dpkg-shlibdeps from the binaries.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME stemcut)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
string(CONCAT CPACK_PACKAGE_DESCRIPTION
       "Turns laser stem-cutting trials (tables and videos) into tuned settings for a strawberry "
       "harvester's controller: video event timing, C_p(D) fits with an honest optimum, lens "
       "placement, the parameter set and a reproducible report.")
set(CPACK_PACKAGE_CONTACT "stemcut maintainers <stemcut@example.org>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
include(CPack)
