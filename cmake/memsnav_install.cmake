# `cmake --install <build> --prefix PREFIX` and the Debian package (`cpack -G DEB`).
#
#   PREFIX/bin/memsnav                          the tool
#   PREFIX/share/memsnav/{profiles,scenarios,data}   its data (found relative to bin/, see memsnav_layout)
#   PREFIX/share/doc/memsnav/                   README.md and docs/
#
# Only the tool is installed: the libraries are internal (no headers or CMake package are shipped).
install(TARGETS memsnav_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT memsnav)
install(DIRECTORY ${MEMSNAV_DATA_FOLDERS} DESTINATION ${MEMSNAV_INSTALL_DATADIR} COMPONENT memsnav)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT memsnav)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT memsnav)

set(MEMSNAV_PACKAGE_MAINTAINER "memsnav maintainers <maintainers@memsnav.invalid>"
  CACHE STRING "Maintainer field of the Debian package")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME memsnav)
set(CPACK_PACKAGE_VENDOR memsnav)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION
  "Software rebuild of a 2007 MEMS firefighter-locator test bed: sensor simulator, Allan deviation and PSD
characterization, calibration and dead-reckoning navigation, with the sensor profiles, scripted scenarios,
a bundled sample recording and the 2007 report's tables.")
set(CPACK_PACKAGE_CONTACT "${MEMSNAV_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${MEMSNAV_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # memsnav_<version>_<arch>.deb
# Runtime dependencies computed from the binary's shared libraries (dpkg-shlibdeps, from dpkg-dev).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS OFF)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/package)
include(CPack)
