include(${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake)
identune_embed_text(${CMAKE_CURRENT_BINARY_DIR}/default_dataset.cpp identune::cli
  DefaultDatasetCsv ${PROJECT_SOURCE_DIR}/datasets/paper-servo/data.csv
  DefaultModelJson ${PROJECT_SOURCE_DIR}/datasets/paper-servo/model.json)

# The atomic writer, in a library of its own that the executable and the tests link (the
# file formats are the workflow's, workflow/). Internal: not installed.
add_library(identune_cli_files STATIC src/atomic_file.cpp)
target_include_directories(identune_cli_files PUBLIC src)
target_link_libraries(identune_cli_files PUBLIC identune::workflow identune::analysis fmt::fmt)

# Ceres' log (glog, which Ceres' package brings along) routed off the terminal, for the
# executable and the Python module. Internal: not installed.
add_library(identune_solver_log STATIC src/solver_log.cpp)
target_include_directories(identune_solver_log PUBLIC src)
target_link_libraries(identune_solver_log PRIVATE glog::glog fmt::fmt)

# Everything of the CLI but main(): the parsing, reading, calling, writing and printing
# around the workflow's steps (workflow/), in a library that the executable links, and the
# Python module for identune.fleet (batch's recording, which parses manifest cells as
# batch's flags). Internal: not installed.
add_library(identune_pipeline STATIC
  src/render/summary_printer.cpp
  src/render/comparison_printer.cpp
  src/render/tuning_printer.cpp
  src/render/analysis_printer.cpp
  src/progress_bar.cpp
  src/commands/options.cpp
  src/commands/analyze.cpp
  src/commands/data.cpp
  src/commands/fit.cpp
  src/commands/run.cpp
  src/commands/batch.cpp
  src/commands/batch_options.cpp
  src/commands/simulate.cpp
  src/commands/tune.cpp
  src/commands/export.cpp
  src/commands/report.cpp
  src/commands/mechanism.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_dataset.cpp)
target_include_directories(identune_pipeline PUBLIC src)
target_compile_definitions(identune_pipeline PUBLIC IDENTUNE_VERSION="${PROJECT_VERSION}")
target_link_libraries(identune_pipeline PUBLIC
  identune_cli_files identune::ident identune::analysis identune::design
  CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(identune_pipeline PUBLIC identune_solver_log)

add_executable(identune src/main.cpp)
target_link_libraries(identune PRIVATE identune_pipeline)
install(TARGETS identune EXPORT identuneTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
