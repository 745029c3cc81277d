identune_add_test(ident_test
  SOURCES
    io_data_test.cpp
    csv_reader_test.cpp
    mat_reader_test.cpp
    data_summary_test.cpp
    data_features_test.cpp
    excitation_test.cpp
    fit_metrics_test.cpp
    residual_analysis_test.cpp
    information_criteria_test.cpp
    spectral_analysis_test.cpp
    process_fit_test.cpp
    initial_condition_test.cpp
    model_comparison_test.cpp
    selection_rule_test.cpp
    model_draws_test.cpp
    auto_candidates_test.cpp
  LIBS identune::ident identune_test_support PkgConfig::MATIO)

# White-box: a structure defined in the test and fitted by the private fit template
# (ident/src/fit_structure.h), which no public header exposes.
identune_add_test(ident_structure_test
  SOURCES
    structure_extension_test.cpp
  LIBS identune::ident Ceres::ceres)
target_include_directories(ident_structure_test PRIVATE ${PROJECT_SOURCE_DIR}/ident/src)
