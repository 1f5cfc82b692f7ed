# Warnings and sanitizers applied through INTERFACE targets, never through global flags.
add_library(memsnav_warnings INTERFACE)
add_library(memsnav::warnings ALIAS memsnav_warnings)
target_compile_options(memsnav_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wnull-dereference
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough
  # g++ 12 reports false -Wrestrict positives inside std::string (GCC bug 105329).
  -Wno-restrict)
if(MEMSNAV_WARNINGS_AS_ERRORS)
  target_compile_options(memsnav_warnings INTERFACE -Werror)
endif()

add_library(memsnav_sanitize INTERFACE)
add_library(memsnav::sanitize ALIAS memsnav_sanitize)
if(MEMSNAV_SANITIZE)
  string(REPLACE ";" "," _memsnav_san "${MEMSNAV_SANITIZE}")
  target_compile_options(memsnav_sanitize INTERFACE -fsanitize=${_memsnav_san} -fno-omit-frame-pointer
    -fno-sanitize-recover=all
    # g++ 12 with -fsanitize reports false -Wmaybe-uninitialized inside std::regex/std::function.
    -Wno-maybe-uninitialized)
  target_link_options(memsnav_sanitize INTERFACE -fsanitize=${_memsnav_san})
endif()

# memsnav_add_test(NAME <name> SOURCES <files...> LIBS <targets...>)
# One GoogleTest executable per source folder, discovered by CTest.
function(memsnav_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock
    memsnav::warnings memsnav::sanitize)
  target_compile_definitions(${T_NAME} PRIVATE
    MEMSNAV_SOURCE_DIR="${MEMSNAV_SOURCE_DIR}"
    MEMSNAV_SHARED_DATA_DIR="${MEMSNAV_SHARED_DATA_DIR}"
    MEMSNAV_EXE="$<TARGET_FILE:memsnav_cli>")
  include(GoogleTest)
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
