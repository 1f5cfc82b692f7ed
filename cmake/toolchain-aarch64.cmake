# Cross build for 64-bit ARM Linux (Raspberry Pi 3/4/5-class boards running Debian or Raspberry Pi OS 12
# arm64) with Debian's cross toolchain and multiarch libraries. scripts/cross-arm64.sh installs what this
# needs and uses it:
#   cmake -S . -B build/arm64 -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/toolchain-aarch64.cmake
#
# Target libraries are Debian's own arm64 packages installed next to the native ones
# (`dpkg --add-architecture arm64`, `apt-get install libfoo-dev:arm64`): headers in /usr/include (shared
# by every architecture), libraries, CMake packages and pkg-config files in /usr/lib/aarch64-linux-gnu.
# A few -dev packages cannot be installed for two architectures at once (Debian marks them without
# Multi-Arch: same; here libyaml-cpp-dev and libhdf5-dev under libmatio-dev). scripts/cross-arm64.sh
# unpacks their arm64 versions into a private folder instead of installing them; MEMSNAV_ARM64_UNPACKED
# names that folder, and it is searched before the system.
#
# Test executables run under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR), so ctest and GoogleTest's test
# discovery work on the build machine.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(MEMSNAV_CROSS_TRIPLET aarch64-linux-gnu)

set(CMAKE_C_COMPILER ${MEMSNAV_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${MEMSNAV_CROSS_TRIPLET}-g++)
set(CMAKE_LIBRARY_ARCHITECTURE ${MEMSNAV_CROSS_TRIPLET})

# Where the unpacked (not installable side by side) -dev packages live; kept in the cache so that a
# re-run of CMake from the build tool sees the same folder.
set(MEMSNAV_ARM64_UNPACKED "$ENV{MEMSNAV_ARM64_UNPACKED}" CACHE PATH
    "Folder with arm64 -dev packages unpacked by scripts/cross-arm64.sh (searched first)")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES MEMSNAV_ARM64_UNPACKED)

# Search the target's folders for libraries, headers and packages: the unpacked folder first, then the
# root file system (multiarch puts the arm64 files under lib/aarch64-linux-gnu there). Programs (code
# generators, pkg-config, the shell) are always the build machine's own.
set(CMAKE_FIND_ROOT_PATH "")
if(MEMSNAV_ARM64_UNPACKED)
  list(APPEND CMAKE_FIND_ROOT_PATH ${MEMSNAV_ARM64_UNPACKED})
endif()
list(APPEND CMAKE_FIND_ROOT_PATH /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config: only the arm64 (and architecture-independent) .pc files, never the build machine's.
set(_memsnav_pc_dirs /usr/lib/${MEMSNAV_CROSS_TRIPLET}/pkgconfig /usr/share/pkgconfig)
if(MEMSNAV_ARM64_UNPACKED)
  list(PREPEND _memsnav_pc_dirs ${MEMSNAV_ARM64_UNPACKED}/usr/lib/${MEMSNAV_CROSS_TRIPLET}/pkgconfig)
endif()
string(REPLACE ";" ":" _memsnav_pc_libdir "${_memsnav_pc_dirs}")
set(ENV{PKG_CONFIG_LIBDIR} "${_memsnav_pc_libdir}")
set(ENV{PKG_CONFIG_PATH} "")
unset(_memsnav_pc_dirs)
unset(_memsnav_pc_libdir)

# The linker resolves the dependencies of shared libraries it links (e.g. libmatio -> libhdf5) in the
# multiarch folders and, for the unpacked packages, in their folder.
set(_memsnav_rpath_link "-Wl,-rpath-link,/usr/lib/${MEMSNAV_CROSS_TRIPLET}:/lib/${MEMSNAV_CROSS_TRIPLET}")
if(MEMSNAV_ARM64_UNPACKED)
  string(APPEND _memsnav_rpath_link ":${MEMSNAV_ARM64_UNPACKED}/usr/lib/${MEMSNAV_CROSS_TRIPLET}")
endif()
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_memsnav_rpath_link}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${_memsnav_rpath_link}")
unset(_memsnav_rpath_link)

# Run arm64 executables on the build machine (ctest, gtest_discover_tests) with qemu-user, on the arm64
# C library and dynamic loader of the multiarch package libc6:arm64 (/lib/ld-linux-aarch64.so.1; every
# :arm64 library depends on it), the one a Debian 12 board runs. Not the cross toolchain's copy in
# /usr/aarch64-linux-gnu (`-L /usr/aarch64-linux-gnu`): under Debian 12's qemu-user 7.2 its
# pthread_create never returns (libc6-arm64-cross 2.36-8cross1; libc6:arm64 2.36-9+deb12u15 works), so
# every test that starts a thread hung until its timeout. That copy is used only when libc6:arm64 is
# missing.
find_program(MEMSNAV_QEMU_AARCH64 qemu-aarch64 NO_CMAKE_FIND_ROOT_PATH)
if(MEMSNAV_QEMU_AARCH64)
  if(EXISTS /lib/ld-linux-aarch64.so.1)
    set(CMAKE_CROSSCOMPILING_EMULATOR ${MEMSNAV_QEMU_AARCH64} -L /)
  else()
    set(CMAKE_CROSSCOMPILING_EMULATOR ${MEMSNAV_QEMU_AARCH64} -L /usr/${MEMSNAV_CROSS_TRIPLET})
  endif()
endif()
