identune_add_library(design
  SOURCES
    src/refined_pid.cpp
    src/closed_loop.cpp
    src/input_compensator.cpp
    src/loop_screen.cpp
    src/tracking_cost.cpp
    src/tuning_objective.cpp
    src/tradeoff.cpp
    src/genetic_algorithm.cpp
    src/tuning_rules.cpp
    src/pid_tuner.cpp
    src/firmware_header.cpp
    src/mechanism.cpp
    src/mechanism_drive.cpp
    src/mechanism_synthesis.cpp
    src/synthesis_options.cpp
  PUBLIC_DEPS identune::analysis
  PRIVATE_DEPS fmt::fmt Ceres::ceres)
