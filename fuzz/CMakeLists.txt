# libFuzzer targets for the readers of untrusted files (the `fuzz` preset, clang-14):
# the CSV reader, the model, gains and dimensions readers. Each returns normally on any
# input that the reader accepts or refuses with identune's documented exceptions; anything
# else (a crash, a sanitizer report, another exception) is a finding.
foreach(target csv model gains dims)
  add_executable(identune_fuzz_${target} ${target}_fuzz.cpp)
  target_link_libraries(identune_fuzz_${target} PRIVATE identune_cli_files identune::ident)
  target_compile_options(identune_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(identune_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
