identune_add_test(design_test
  SOURCES
    refined_pid_test.cpp
    closed_loop_test.cpp
    input_compensator_test.cpp
    loop_screen_test.cpp
    loop_screen_limits_test.cpp
    loop_screen_peaks_test.cpp
    tracking_cost_test.cpp
    genetic_algorithm_test.cpp
    tuning_rules_test.cpp
    pid_tuner_test.cpp
    tuning_optima_test.cpp
    tradeoff_test.cpp
    mechanism_test.cpp
    mechanism_drive_test.cpp
  LIBS identune::design)
