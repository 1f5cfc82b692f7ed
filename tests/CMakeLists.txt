# Tests mirror the source tree: one GoogleTest executable per folder under tests/.
file(GLOB MEMSNAV_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${MEMSNAV_TEST_DIRS})
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(srcs)
      memsnav_add_test(NAME memsnav_tests_${name} SOURCES ${srcs}
        LIBS memsnav::app memsnav::io memsnav::sim memsnav::core nlohmann_json::nlohmann_json)
      target_include_directories(memsnav_tests_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
      add_dependencies(memsnav_tests_${name} memsnav_cli)
    endif()
  endif()
endforeach()
