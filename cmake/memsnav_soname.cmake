# memsnav_soname(<var> <name> <libraries>): the SONAME (what dlopen is given, e.g. libmatio.so.11) of the
# shared library lib<name> among <libraries> (full paths, as pkg_check_modules' <PREFIX>_LINK_LIBRARIES
# lists them), read from its dynamic section at configure time. readelf reads any ELF machine, so a
# cross build (cmake/toolchain-aarch64.cmake) gets the target library's name. Each SONAME is also kept
# in the global property MEMSNAV_DLOPEN_SONAMES: the Debian package must depend on these libraries
# itself (dpkg-shlibdeps only sees the linked ones; cmake/memsnav_install.cmake).
function(memsnav_soname var name libraries)
  set(_lib "")
  foreach(l IN LISTS libraries)
    get_filename_component(_n "${l}" NAME)
    if(_n MATCHES "^lib${name}\\.so")
      set(_lib "${l}")
      break()
    endif()
  endforeach()
  if(NOT _lib)
    message(FATAL_ERROR "memsnav_soname: no lib${name}.so in '${libraries}'")
  endif()
  set(_readelf "${CMAKE_READELF}")
  if(NOT _readelf)
    find_program(_readelf NAMES readelf REQUIRED)
  endif()
  execute_process(COMMAND "${_readelf}" -d "${_lib}" OUTPUT_VARIABLE _dyn RESULT_VARIABLE _rc ERROR_QUIET)
  if(NOT _rc EQUAL 0 OR NOT _dyn MATCHES "\\(SONAME\\)[^[]*\\[([^]]+)\\]")
    message(FATAL_ERROR "memsnav_soname: cannot read the SONAME of ${_lib}")
  endif()
  set(${var} "${CMAKE_MATCH_1}" PARENT_SCOPE)
  set_property(GLOBAL APPEND PROPERTY MEMSNAV_DLOPEN_SONAMES "${CMAKE_MATCH_1}")
  message(STATUS "lib${name}: opened at run time as ${CMAKE_MATCH_1}")
endfunction()
