# `cmake --install <build> --prefix PREFIX` and the Debian package (`cpack -G DEB`).
#
#   PREFIX/bin/memsnav                          the tool
#   PREFIX/share/memsnav/{profiles,scenarios,data}   its data (found relative to bin/, see memsnav_layout)
#   PREFIX/share/doc/memsnav/                   README.md and docs/
#   PREFIX/libexec/memsnav/, PREFIX/lib/systemd/system/, /etc/memsnav/   the recorder at boot
#                                               (cmake/memsnav_board.cmake, docs/board.md)
#
# Only the tool is installed: the libraries are internal (no headers or CMake package are shipped).
install(TARGETS memsnav_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT memsnav)
install(DIRECTORY ${MEMSNAV_DATA_FOLDERS} DESTINATION ${MEMSNAV_INSTALL_DATADIR} COMPONENT memsnav)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT memsnav)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT memsnav)
include(memsnav_board)  # the recorder at boot: systemd unit, its script and /etc/memsnav/record.env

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
# Install into the package's root through DESTDIR with the real prefix /usr (whatever
# CMAKE_INSTALL_PREFIX the build was configured with), so that files outside it (/etc/memsnav,
# cmake/memsnav_board.cmake) land where they belong.
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX ${CPACK_PACKAGING_INSTALL_PREFIX})
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${MEMSNAV_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # memsnav_<version>_<arch>.deb
# Runtime dependencies computed from the binary's shared libraries (dpkg-shlibdeps, from dpkg-dev), plus
# the libraries it opens on first use (src/io/lazy_libs.cpp), which dpkg-shlibdeps cannot see: their
# Debian package names follow from the SONAME (libmatio.so.11 -> libmatio11, libiio.so.0 -> libiio0;
# a name ending in a digit takes a hyphen: libfoo2.so.1 -> libfoo2-1). CPack appends the computed list.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
get_property(_memsnav_dlopen GLOBAL PROPERTY MEMSNAV_DLOPEN_SONAMES)
set(_memsnav_deps "")
foreach(_so IN LISTS _memsnav_dlopen)
  if(NOT _so MATCHES "^(lib.+)\\.so\\.([0-9.]+)$")
    message(FATAL_ERROR "memsnav_install: cannot name the Debian package of ${_so}")
  endif()
  set(_name "${CMAKE_MATCH_1}")
  set(_version "${CMAKE_MATCH_2}")
  if(_name MATCHES "[0-9]$")
    list(APPEND _memsnav_deps "${_name}-${_version}")
  else()
    list(APPEND _memsnav_deps "${_name}${_version}")
  endif()
endforeach()
list(JOIN _memsnav_deps ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS OFF)
# CPack asks dpkg for the architecture, which is the build machine's: a cross build names the target's
# (aarch64-linux-gnu -> arm64, cmake/toolchain-aarch64.cmake).
if(CMAKE_CROSSCOMPILING AND CMAKE_LIBRARY_ARCHITECTURE)
  execute_process(COMMAND dpkg-architecture -t ${CMAKE_LIBRARY_ARCHITECTURE} -qDEB_HOST_ARCH
    OUTPUT_VARIABLE _memsnav_deb_arch OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _memsnav_rc)
  if(NOT _memsnav_rc EQUAL 0 OR NOT _memsnav_deb_arch)
    message(FATAL_ERROR "dpkg-architecture does not know the target ${CMAKE_LIBRARY_ARCHITECTURE} (dpkg-dev)")
  endif()
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${_memsnav_deb_arch})
endif()
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/package)
include(CPack)
