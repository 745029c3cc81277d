# The workflow: the steps of the main job (fit, tune, analyze, export, report) on typed
# settings and results, and the file formats (models.json, gains.json, analysis.json, the
# C header, the report page), beside the types they write. Below the two adapters, the
# command line (cli/) and the Python module (python/), and above the three libraries. It
# parses no command line, writes no file and prints nothing (it reads the files a user
# names: a models.json, a gains file, a reference profile).
#
# Internal, not installed: its headers carry nlohmann::json values (a document's
# provenance), which the installed libraries' public headers never do (CONVENTIONS.md).
include(${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/Plotly.cmake)
identune_embed_text(${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp identune::workflow
  ReportHtmlTemplate ${PROJECT_SOURCE_DIR}/cli/report/report.html
  ReportJs ${PROJECT_SOURCE_DIR}/cli/report/report.js)

add_library(identune_workflow STATIC
  src/read_file.cpp
  src/setting_rules.cpp
  src/recording_settings.cpp
  src/flag_names.cpp
  src/csv_writer.cpp
  src/sha256.cpp
  src/json_util.cpp
  src/text_format.cpp
  src/reference_profile.cpp
  src/model_file.cpp
  src/gains_file.cpp
  src/mechanism_files.cpp
  src/manifest_file.cpp
  src/models_file.cpp
  src/gains_json.cpp
  src/analysis_file.cpp
  src/export_file.cpp
  src/report.cpp
  src/report_assets.cpp
  src/fit.cpp
  src/tune.cpp
  src/analyze.cpp
  src/export.cpp
  src/batch_recording.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report_page.cpp)
add_library(identune::workflow ALIAS identune_workflow)
target_include_directories(identune_workflow PUBLIC include)
target_compile_features(identune_workflow PUBLIC cxx_std_20)
target_compile_options(identune_workflow PRIVATE -ffp-contract=off)
target_compile_definitions(identune_workflow PUBLIC IDENTUNE_VERSION="${PROJECT_VERSION}")
set_source_files_properties(src/report_assets.cpp PROPERTIES
  COMPILE_DEFINITIONS IDENTUNE_PLOTLY_JS=${IDENTUNE_PLOTLY_JS}
  OBJECT_DEPENDS ${IDENTUNE_PLOTLY_JS})
target_link_libraries(identune_workflow PUBLIC
  identune::ident identune::analysis identune::design nlohmann_json::nlohmann_json fmt::fmt)
