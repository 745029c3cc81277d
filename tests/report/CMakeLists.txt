# report.html in a real browser: headless Chromium (Debian's chromium, installed by
# scripts/test.sh) opens it from a file:// URL with networking off.
find_program(IDENTUNE_CHROMIUM NAMES chromium chromium-browser google-chrome)
if(NOT IDENTUNE_CHROMIUM)
  set(IDENTUNE_CHROMIUM "")
endif()
identune_add_test(report_test
  SOURCES report_test.cpp
  LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(report_test PRIVATE
  IDENTUNE_EXE="$<TARGET_FILE:identune>"
  IDENTUNE_CHROMIUM="${IDENTUNE_CHROMIUM}"
  IDENTUNE_SCREENSHOT="${CMAKE_CURRENT_BINARY_DIR}/report-screenshot.png")
add_dependencies(report_test identune)
