identune_add_library(analysis
  SOURCES
    src/transfer_function.cpp
    src/process_model.cpp
    src/frequency_response.cpp
    src/state_space.cpp
    src/discretization.cpp
    src/continuous_loop.cpp
    src/simulation.cpp
    src/step_info.cpp
    src/delay_ripple.cpp
    src/frequency_search.cpp
    src/loop_analysis.cpp
    src/nyquist_winding.cpp
    src/input_map.cpp
    src/process_structure.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)
