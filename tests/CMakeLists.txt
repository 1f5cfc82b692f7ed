# Tests mirror the source tree: one GoogleTest executable per folder under tests/.
file(GLOB MEMSNAV_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
set(MEMSNAV_TEST_LISTS "")
foreach(dir ${MEMSNAV_TEST_DIRS})
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(srcs)
      memsnav_add_test(NAME memsnav_tests_${name} SOURCES ${srcs}
        LIBS memsnav::app memsnav::io memsnav::sim memsnav::core nlohmann_json::nlohmann_json
             Boost::headers LibLZMA::LibLZMA)
      target_include_directories(memsnav_tests_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
      add_dependencies(memsnav_tests_${name} memsnav_cli)
      list(APPEND MEMSNAV_TEST_LISTS memsnav_tests_${name}_TESTS)
    endif()
  endif()
endforeach()

# Label `long`: the slow statistical tests (Monte Carlo, multi-seed noise fits, big Allan runs), chosen
# by measured time: `ctest -j2 -O log` on the 2-core machine (Release, loaded by other builds) showed the
# whole suite at 56 s with these the slowest statistical ones (10.6 s, 3.6 s, 2.3 s; every other test
# under 2 s apart from gnuplot and install checks). scripts/test.sh runs them once in the Release pass
# and skips them in the sanitizer pass (ctest -LE long). A test is long when its full name
# "Suite.Test" matches one of these regular expressions; the convention for new slow tests is a suite
# or test name ending in "Long" (e.g. MonteCarloLong.ErrorGrowth), caught by the first pattern
# without editing this list.
set(MEMSNAV_LONG_TESTS
  "Long\\.|Long$"
  "^AllanNoiseFit\\.BiasInstabilityFromFlickerApproximation$"
  "^AllanNoiseFit\\.RecoversArwAndRrwOverSeeds$"
  "^NoiseModel\\.AllanSlopesWhiteMinusHalfRandomWalkPlusHalf$"
)
memsnav_label_tests(LABEL long LISTS ${MEMSNAV_TEST_LISTS} PATTERNS ${MEMSNAV_LONG_TESTS})

# Label `emulator_slow`: two tests whose work is all in code that emulates slowly under qemu-user
# (scripts/cross-arm64.sh): xz compression of a 9 MB table, and a full Allan analysis of a real .mat
# recording in a memsnav the test starts (5-30 s under qemu-aarch64 on the loaded 2-core build machine,
# 1.2 s and 0.6 s natively; once thought to take minutes, which was the cross C library's thread hang,
# cmake/toolchain-aarch64.cmake). The cross script runs them in a pass of their own with the timeout it
# puts in MEMSNAV_EMULATOR_SLOW_TIMEOUT (--skip-slow, for a slower emulator host: not run, and reported
# as not run); natively they are ordinary tests.
set(MEMSNAV_EMULATOR_SLOW_TESTS
  "^FastReader\\.XzStageDeliversEveryBlockInOrder$"
  "^OneReadingPath\\.ImuTkCountsAsAGenericTable$"
)
memsnav_label_tests(LABEL emulator_slow LISTS ${MEMSNAV_TEST_LISTS} PATTERNS ${MEMSNAV_EMULATOR_SLOW_TESTS}
  TIMEOUT_ENV MEMSNAV_EMULATOR_SLOW_TIMEOUT)

# Checks on the tree and on the installed tool (scripts/, Python standard library and POSIX shell).
option(MEMSNAV_STRUCTURE_STRICT "Make the file-length and function-length checks fail the structure test" ON)
set(_structure_args "")
if(MEMSNAV_STRUCTURE_STRICT)
  set(_structure_args --strict)
endif()
add_test(NAME structure.layers_and_sizes
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_structure.py --root ${PROJECT_SOURCE_DIR} ${_structure_args})
set_tests_properties(structure.layers_and_sizes PROPERTIES LABELS structure)

set(_install_args "")
if(NOT MEMSNAV_SANITIZE)
  set(_install_args --no-source-path ${PROJECT_SOURCE_DIR})  # sanitizer builds embed source file names
endif()
add_test(NAME install.run_from_any_directory
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_install.sh ${PROJECT_BINARY_DIR} ${_install_args})
set_tests_properties(install.run_from_any_directory PROPERTIES LABELS install TIMEOUT 300
  ENVIRONMENT CMAKE=${CMAKE_COMMAND})

# The subcommand x input format table (tests/app/format_matrix.tsv): README.md shows the rendered table,
# and every row is run through the CLI (accepted: exit 0; not-applicable: exit 2 or 64 with a message).
add_test(NAME format_matrix.readme_table
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/format_matrix.py check)
set_tests_properties(format_matrix.readme_table PROPERTIES LABELS structure)
add_test(NAME format_matrix.walk
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/format_matrix.py walk --exe $<TARGET_FILE:memsnav_cli>
          --shared ${MEMSNAV_SHARED_DATA_DIR})
set_tests_properties(format_matrix.walk PROPERTIES LABELS cli TIMEOUT 900)
