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
# The realistic fleet (fleet_spread_bench.cpp) comes from the tests' recording generator.
if(TARGET identune_test_support)
  target_sources(identune_bench PRIVATE fleet_spread_bench.cpp)
  target_link_libraries(identune_bench PRIVATE identune_test_support)
endif()

# The Python call overhead (python_bench.cpp): an embedded interpreter importing the package
# from the build folder, against the library functions the binding calls. Only with the
# package; the embedding needs libpython (Development.Embed: python3-dev), which the
# extension module itself does not link; and NumPy (python3-numpy).
if(TARGET identune_python)
  find_package(Python ${Python_VERSION} EXACT COMPONENTS Interpreter Development.Embed)
endif()
if(TARGET identune_python AND Python_Development.Embed_FOUND)
  # Where the configured interpreter has NumPy (Debian's: /usr/lib/python3/dist-packages):
  # the embedded interpreter's own sys.path depends on how libpython finds its prefix.
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
            "import numpy, os; print(os.path.dirname(os.path.dirname(numpy.__file__)))"
    OUTPUT_VARIABLE identune_numpy_parent OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE identune_numpy_found)
endif()
if(TARGET identune_python AND Python_Development.Embed_FOUND AND identune_numpy_found EQUAL 0)
  target_sources(identune_bench PRIVATE python_bench.cpp)
  target_link_libraries(identune_bench PRIVATE identune_pipeline pybind11::embed Python::Python)
  add_dependencies(identune_bench identune_python_package)
  target_compile_definitions(identune_bench PRIVATE
    IDENTUNE_PYTHON_PATH="${CMAKE_BINARY_DIR}/python:${identune_numpy_parent}"
    IDENTUNE_PAPER_CSV="${PROJECT_SOURCE_DIR}/datasets/paper-servo/data.csv")
endif()

# fleet_bench.cpp runs identune.fleet.fit_many in a Python child, on the package the build
# lays out (python/CMakeLists.txt); without the package the benchmark reports an error.
if(TARGET identune_python_package)
  add_dependencies(identune_bench identune_python_package)
  target_sources(identune_bench PRIVATE fleet_bench.cpp)
  target_compile_definitions(identune_bench PRIVATE
    IDENTUNE_PYTHON_DIR="${CMAKE_BINARY_DIR}/python"
    IDENTUNE_PYTHON_EXECUTABLE="${Python_EXECUTABLE}")
endif()
