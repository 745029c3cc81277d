identune_add_test(cli_test
  SOURCES cli_test.cpp bad_input_test.cpp batch_test.cpp mat_input_test.cpp
  LIBS identune_cli_files identune::ident identune::analysis identune::design
    nlohmann_json::nlohmann_json PkgConfig::MATIO identune_test_support)
target_compile_definitions(cli_test PRIVATE IDENTUNE_EXE="$<TARGET_FILE:identune>")
add_dependencies(cli_test identune)
