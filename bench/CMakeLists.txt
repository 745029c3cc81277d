add_executable(identune_bench
  csv_bench.cpp
  fit_bench.cpp
  loop_analysis_bench.cpp
  spectral_bench.cpp
  simulate_bench.cpp
  tune_bench.cpp)
target_link_libraries(identune_bench PRIVATE identune::ident identune::design identune::analysis benchmark::benchmark_main)
