include(GoogleTest)

# Each build tree's tests write their files under its own folder (GoogleTest's TempDir()
# reads TEST_TMPDIR), so that two checkouts, or two presets of one, running at once do not
# remove each other's folders, as they did under /tmp (the folders are named by test).
set(IDENTUNE_TEST_TMPDIR "${CMAKE_BINARY_DIR}/test-tmp")
file(MAKE_DIRECTORY "${IDENTUNE_TEST_TMPDIR}")

# identune_add_test(NAME SOURCES... LIBS ...): one GoogleTest executable per library.
# Its files compile as unity batches: each test file parses GoogleTest, Eigen and often
# Ceres again, and batching them saves minutes of every CI build. So names at file scope
# (anonymous namespaces included) must be unique within a test executable. The libraries
# are not batched: the tidy preset reads their own files from the compile database.
function(identune_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main fmt::fmt)
  target_compile_definitions(${name} PRIVATE
    IDENTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "TEST_TMPDIR=${IDENTUNE_TEST_TMPDIR}")
endfunction()

add_subdirectory(support)
add_subdirectory(analysis)
add_subdirectory(ident)
add_subdirectory(design)
add_subdirectory(workflow)
add_subdirectory(cli)
add_subdirectory(export)
add_subdirectory(report)
add_subdirectory(install)
