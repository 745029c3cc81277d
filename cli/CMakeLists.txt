include(${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake)
include(${PROJECT_SOURCE_DIR}/cmake/Plotly.cmake)
identune_embed_text(${CMAKE_CURRENT_BINARY_DIR}/default_dataset.cpp identune::cli
  DefaultDatasetCsv ${PROJECT_SOURCE_DIR}/datasets/paper-servo/data.csv
  DefaultModelJson ${PROJECT_SOURCE_DIR}/datasets/paper-servo/model.json
  ReportHtmlTemplate ${CMAKE_CURRENT_SOURCE_DIR}/report/report.html
  ReportJs ${CMAKE_CURRENT_SOURCE_DIR}/report/report.js)

# The file readers, the JSON writer and the atomic writer, in a library of their own that
# the executable and the tests link (fuzz/ compiles the same files with its own
# instrumentation). Internal: not installed.
add_library(identune_cli_files STATIC
  src/atomic_file.cpp
  src/json_util.cpp
  src/files/model_file.cpp
  src/files/gains_file.cpp
  src/files/mechanism_files.cpp
  src/files/manifest_file.cpp)
target_include_directories(identune_cli_files PUBLIC src)
target_link_libraries(identune_cli_files PUBLIC
  identune::analysis identune::design nlohmann_json::nlohmann_json fmt::fmt)

# Everything of the CLI but main(): the steps (commands/steps.h), the file writers and the
# subcommands, in a library that the executable and the Python module (python/) link, so
# that `identune.fit(...).to_json()` is the very text `identune fit --out` writes.
# Internal: not installed.
add_library(identune_pipeline STATIC
  src/csv_writer.cpp
  src/flag_names.cpp
  src/files/models_file.cpp
  src/files/gains_json.cpp
  src/files/analysis_file.cpp
  src/files/export_file.cpp
  src/render/summary_printer.cpp
  src/text_format.cpp
  src/render/comparison_printer.cpp
  src/render/tuning_printer.cpp
  src/render/analysis_printer.cpp
  src/reference_profile.cpp
  src/progress_bar.cpp
  src/report.cpp
  src/report_assets.cpp
  src/sha256.cpp
  src/solver_log.cpp
  src/commands/options.cpp
  src/commands/analyze.cpp
  src/commands/data.cpp
  src/commands/fit.cpp
  src/commands/run.cpp
  src/commands/batch.cpp
  src/commands/batch_recording.cpp
  src/commands/simulate.cpp
  src/commands/tune.cpp
  src/commands/export.cpp
  src/commands/report.cpp
  src/commands/mechanism.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_dataset.cpp)
target_include_directories(identune_pipeline PUBLIC src)
set_source_files_properties(src/report_assets.cpp PROPERTIES
  COMPILE_DEFINITIONS IDENTUNE_PLOTLY_JS=${IDENTUNE_PLOTLY_JS}
  OBJECT_DEPENDS ${IDENTUNE_PLOTLY_JS})
target_compile_definitions(identune_pipeline PUBLIC IDENTUNE_VERSION="${PROJECT_VERSION}")
target_link_libraries(identune_pipeline PUBLIC
  identune_cli_files identune::ident identune::analysis identune::design
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
# solver_log.cpp routes Ceres' log (glog, which Ceres' package brings along).
target_link_libraries(identune_pipeline PRIVATE glog::glog)

add_executable(identune src/main.cpp)
target_link_libraries(identune PRIVATE identune_pipeline)
install(TARGETS identune EXPORT identuneTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
