# libFuzzer targets for the readers of untrusted files (the `fuzz` preset, clang-14):
# the CSV and .mat readers, the model, gains and dimensions readers. Each returns normally on any
# input that the reader accepts or refuses with identune's documented exceptions; anything
# else (a crash, a sanitizer report, another exception) is a finding.
#
# The readers' own source files, the ones the executable is built from, compiled once more
# with the fuzzing instrumentation. Only these: linking the whole libraries would also
# compile the fitting, tuning and synthesis code (Ceres) that no reader calls, which was
# two thirds of this preset's build time. A reader that starts to call more code fails to
# link here, and the file it needs is added to this list.
add_library(identune_fuzz_readers STATIC
  ${PROJECT_SOURCE_DIR}/ident/src/csv_reader.cpp
  ${PROJECT_SOURCE_DIR}/ident/src/recording_options.cpp
  ${PROJECT_SOURCE_DIR}/ident/src/mat_layout.cpp
  ${PROJECT_SOURCE_DIR}/ident/src/mat_reader.cpp
  ${PROJECT_SOURCE_DIR}/ident/src/io_data.cpp
  ${PROJECT_SOURCE_DIR}/analysis/src/transfer_function.cpp
  ${PROJECT_SOURCE_DIR}/analysis/src/process_model.cpp
  ${PROJECT_SOURCE_DIR}/analysis/src/input_map.cpp
  ${PROJECT_SOURCE_DIR}/analysis/src/process_structure.cpp
  ${PROJECT_SOURCE_DIR}/design/src/refined_pid.cpp
  ${PROJECT_SOURCE_DIR}/design/src/input_compensator.cpp
  ${PROJECT_SOURCE_DIR}/design/src/mechanism.cpp
  ${PROJECT_SOURCE_DIR}/design/src/synthesis_options.cpp
  ${PROJECT_SOURCE_DIR}/workflow/src/read_file.cpp
  ${PROJECT_SOURCE_DIR}/workflow/src/json_util.cpp
  ${PROJECT_SOURCE_DIR}/workflow/src/model_file.cpp
  ${PROJECT_SOURCE_DIR}/workflow/src/gains_file.cpp
  ${PROJECT_SOURCE_DIR}/workflow/src/mechanism_files.cpp)
target_include_directories(identune_fuzz_readers PUBLIC
  ${PROJECT_SOURCE_DIR}/analysis/include
  ${PROJECT_SOURCE_DIR}/ident/include
  ${PROJECT_SOURCE_DIR}/design/include
  ${PROJECT_SOURCE_DIR}/workflow/include)
# matio and HDF5 are Debian's, not instrumented: ASan still sees their heap through its
# malloc, but a fault inside them is reported in uninstrumented code.
target_link_libraries(identune_fuzz_readers PUBLIC
  Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json Threads::Threads PkgConfig::MATIO ZLIB::ZLIB)

foreach(target csv mat model gains dims)
  add_executable(identune_fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(identune_fuzz_${target} PRIVATE identune_fuzz_readers)
  target_compile_options(identune_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(identune_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Writes the .mat seeds (fuzz/corpus/mat) with matio: identune_mat_seeds DIR.
add_executable(identune_mat_seeds mat_seeds.cpp)
target_link_libraries(identune_mat_seeds PRIVATE PkgConfig::MATIO)
