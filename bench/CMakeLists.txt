add_executable(identune_bench
  csv_bench.cpp
  fit_bench.cpp
  fit_process_bench.cpp
  loop_analysis_bench.cpp
  spectral_bench.cpp
  simulate_bench.cpp
  tune_bench.cpp
  batch_bench.cpp)
target_link_libraries(identune_bench PRIVATE identune::ident identune::design identune::analysis benchmark::benchmark_main)
# The process benchmarks run the identune executable itself.
add_dependencies(identune_bench identune)
target_compile_definitions(identune_bench PRIVATE IDENTUNE_EXECUTABLE="$<TARGET_FILE:identune>")
