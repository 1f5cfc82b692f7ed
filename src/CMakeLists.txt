# memsnav::core — pure physics and estimators on value types. No file, device or console I/O.
file(GLOB_RECURSE MEMSNAV_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_library(memsnav_core STATIC ${MEMSNAV_CORE_SOURCES})
add_library(memsnav::core ALIAS memsnav_core)
target_include_directories(memsnav_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
target_compile_features(memsnav_core PUBLIC cxx_std_20)
# Arithmetic as written, on every machine: GCC's default -ffp-contract=fast fuses a*b+c into one fma
# wherever the target has it, across statements too (aarch64 always; x86-64 only with -mfma). That
# made the same commit compute different numbers on the board and on a PC: on arm64 an even 100 Hz
# clock had an interval std of 6.5e-12 s instead of 0 (t*1e-9 fused differently at each use), and the
# experiment JSON and the legacy pipeline's files differed in the last digits. With it they are
# byte-identical to the x86-64 build's (docs/board.md). PUBLIC: every target that includes core
# headers (inline code) gets it too. The baseline x86-64 build has no fma instructions: unchanged.
target_compile_options(memsnav_core PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
# FFTW, Boost.Math and threads are implementation details: no public core header includes them.
target_link_libraries(memsnav_core PUBLIC Eigen3::Eigen memsnav::sanitize
  PRIVATE PkgConfig::FFTW3 Boost::headers Threads::Threads memsnav::warnings)
# Not batched (memsnav_unity): the core's files share little header code, and batches of its
# Eigen-heavy estimators compiled slower than the files one by one (855 s against 516 s of compile
# jobs in the ASan build).

# memsnav::sim — seeded sensor simulator (truth trajectories, error models). No I/O.
file(GLOB_RECURSE MEMSNAV_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_library(memsnav_sim STATIC ${MEMSNAV_SIM_SOURCES})
add_library(memsnav::sim ALIAS memsnav_sim)
target_link_libraries(memsnav_sim PUBLIC memsnav::core PRIVATE memsnav::warnings)
memsnav_unity(memsnav_sim)
# TestBedSimulator::Impl holds file-local types (-Wsubobject-linkage in a batch).
set_source_files_properties(sim/testbed_sim.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

# memsnav::io — files, formats, profiles, plots: every adapter to the outside world.
file(GLOB_RECURSE MEMSNAV_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
add_library(memsnav_io STATIC ${MEMSNAV_IO_SOURCES})
add_library(memsnav::io ALIAS memsnav_io)
# MATLAB v5 files (PyShoe .mat, src/io/formats/pyshoe_mat.cpp): Debian's libmatio-dev, through pkg-config.
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
# Device sources and controls (src/io/devices): Debian's libiio (IIO devices) and libgpiod v1 (buttons, LEDs).
pkg_check_modules(LIBIIO REQUIRED IMPORTED_TARGET libiio)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod)
# Serial ports (the "serial:" source, src/io/serial_port.cpp): Debian's libserialport-dev; dlsym for its pty shim.
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
target_link_libraries(memsnav_io PRIVATE PkgConfig::SERIALPORT ${CMAKE_DL_LIBS})
# nlohmann/json appears in public io headers; YAML, fmt, xz, matio and the number parser do not.
target_link_libraries(memsnav_io PUBLIC memsnav::core memsnav::sim nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp fmt::fmt LibLZMA::LibLZMA FastFloat::fast_float PkgConfig::LIBGPIOD
  SQLite::SQLite3 Threads::Threads memsnav::warnings)
# libmatio and libiio are not linked: src/io/lazy_libs.cpp opens them (dlopen, by their SONAME) when a
# command first reads a .mat file or an iio: device, so that the other commands do not load their ~45
# dependent libraries (HDF5, libcurl, GnuTLS, libxml2, ICU, ...: about 6 MB resident at start-up).
include(${PROJECT_SOURCE_DIR}/cmake/memsnav_soname.cmake)
memsnav_soname(MEMSNAV_MATIO_SONAME matio "${MATIO_LINK_LIBRARIES}")
memsnav_soname(MEMSNAV_LIBIIO_SONAME iio "${LIBIIO_LINK_LIBRARIES}")
target_include_directories(memsnav_io SYSTEM PRIVATE ${MATIO_INCLUDE_DIRS} ${LIBIIO_INCLUDE_DIRS})
target_compile_options(memsnav_io PRIVATE ${MATIO_CFLAGS_OTHER} ${LIBIIO_CFLAGS_OTHER})
set_source_files_properties(io/lazy_libs.cpp PROPERTIES COMPILE_DEFINITIONS
  "MEMSNAV_MATIO_SONAME=\"${MEMSNAV_MATIO_SONAME}\";MEMSNAV_LIBIIO_SONAME=\"${MEMSNAV_LIBIIO_SONAME}\"")
# Incident telemetry (src/io/mqtt.cpp, incident_store.cpp, users.cpp): Debian's libmosquitto-dev and libssl-dev
# (PBKDF2 password hashes, TLS). SQLite3 is found once in the top-level CMakeLists.txt (the run store).
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
find_package(OpenSSL REQUIRED)
target_link_libraries(memsnav_io PRIVATE PkgConfig::MOSQUITTO OpenSSL::Crypto)
target_compile_definitions(memsnav_io PRIVATE MEMSNAV_VERSION="${PROJECT_VERSION}")
memsnav_unity(memsnav_io)
# Compiled on its own: LegacyFolderWriter::Impl holds file-local types (-Wsubobject-linkage in a batch).
set_source_files_properties(io/legacy_folder.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The only location compiled in: the install layout's path from bin/ to the data (set in
# cmake/memsnav_install.cmake), relative so an installed or unpacked tree can live anywhere.
set_source_files_properties(io/data_dir.cpp PROPERTIES
  COMPILE_DEFINITIONS MEMSNAV_DATA_RELDIR="${MEMSNAV_DATA_RELDIR}")

# memsnav::app — the application layer: one function per job, typed request in, typed result out.
# No printing and no command-line option names (apps/ adds those).
file(GLOB_RECURSE MEMSNAV_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
add_library(memsnav_app STATIC ${MEMSNAV_APP_SOURCES})
add_library(memsnav::app ALIAS memsnav_app)
target_link_libraries(memsnav_app PUBLIC memsnav::io memsnav::sim memsnav::core PRIVATE fmt::fmt memsnav::warnings)
target_compile_definitions(memsnav_app PRIVATE MEMSNAV_VERSION="${PROJECT_VERSION}")
memsnav_unity(memsnav_app)

# `memsnav serve` (src/app/serve*.cpp): Debian's cpp-httplib (built as libcpp-httplib.so with OpenSSL,
# zlib and brotli; pkg-config sets the matching CPPHTTPLIB_* defines), and the web page (web/) embedded
# as a generated source.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(MEMSNAV_WEB_FILES ${PROJECT_SOURCE_DIR}/web/index.html ${PROJECT_SOURCE_DIR}/web/app.js ${PROJECT_SOURCE_DIR}/web/style.css)
set(MEMSNAV_WEB_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.cpp)
add_custom_command(OUTPUT ${MEMSNAV_WEB_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${MEMSNAV_WEB_CPP} -DWEB_DIR=${PROJECT_SOURCE_DIR}/web
          -DHEADER=${CMAKE_CURRENT_SOURCE_DIR}/app/web_assets.hpp -P ${PROJECT_SOURCE_DIR}/cmake/embed_web.cmake
  DEPENDS ${MEMSNAV_WEB_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_web.cmake
  COMMENT "Embedding web/ into the binary")
target_sources(memsnav_app PRIVATE ${MEMSNAV_WEB_CPP})
target_link_libraries(memsnav_app PRIVATE PkgConfig::HTTPLIB Threads::Threads)
