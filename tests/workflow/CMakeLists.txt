identune_add_test(workflow_test
  SOURCES json_format_test.cpp setting_rules_test.cpp recording_settings_test.cpp analyze_test.cpp
    report_page_test.cpp gains_file_test.cpp
  LIBS identune::workflow nlohmann_json::nlohmann_json)
