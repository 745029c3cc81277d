# Test support shared by the C++ tests (identune_test_support) and the Python tests
# (identune_realistic_recordings writes the same recordings as CSV + JSON).
add_library(identune_test_support STATIC realistic_recording.cpp)
target_include_directories(identune_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(identune_test_support PUBLIC identune::analysis)

add_executable(identune_realistic_recordings realistic_recordings_main.cpp)
target_link_libraries(identune_realistic_recordings PRIVATE
  identune_test_support nlohmann_json::nlohmann_json)
