identune_add_library(ident
  SOURCES
    src/io_data.cpp
    src/csv_reader.cpp
    src/recording_options.cpp
    src/mat_layout.cpp
    src/mat_reader.cpp
    src/recording_reader.cpp
    src/data_summary.cpp
    src/data_features.cpp
    src/excitation.cpp
    src/fit_metrics.cpp
    src/residual_analysis.cpp
    src/information_criteria.cpp
    src/spectral_analysis.cpp
    src/process_fit.cpp
    src/process_fit_deadzone.cpp
    src/fit_structure.cpp
    src/model_comparison.cpp
    src/selection_rule.cpp
    src/model_draws.cpp
  PUBLIC_DEPS identune::analysis
  PRIVATE_DEPS fmt::fmt Ceres::ceres Threads::Threads PkgConfig::MATIO ZLIB::ZLIB)
