identune_add_library(ident
  SOURCES
    src/io_data.cpp
    src/csv_reader.cpp
    src/data_summary.cpp
    src/excitation.cpp
    src/fit_metrics.cpp
  PUBLIC_DEPS identune::analysis
  PRIVATE_DEPS fmt::fmt Ceres::ceres)
