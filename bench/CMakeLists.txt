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
# fleet_bench.cpp runs identune.fleet.fit_many in a Python child, on the package the build
# lays out (python/CMakeLists.txt); without the package the benchmark reports an error.
if(TARGET identune_python_package)
  add_dependencies(identune_bench identune_python_package)
  target_sources(identune_bench PRIVATE fleet_bench.cpp)
  target_compile_definitions(identune_bench PRIVATE
    IDENTUNE_PYTHON_DIR="${CMAKE_BINARY_DIR}/python"
    IDENTUNE_PYTHON_EXECUTABLE="${Python_EXECUTABLE}")
endif()
