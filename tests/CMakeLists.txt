include(GoogleTest)

# identune_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable per library.
function(identune_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main fmt::fmt)
  target_compile_definitions(${name} PRIVATE
    IDENTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(analysis)
add_subdirectory(ident)
add_subdirectory(design)
add_subdirectory(cli)
add_subdirectory(export)
add_subdirectory(report)
add_subdirectory(install)
