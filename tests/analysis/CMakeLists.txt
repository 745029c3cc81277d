identune_add_test(analysis_test
  SOURCES
    transfer_function_test.cpp
    process_model_test.cpp
    frequency_response_test.cpp
    discretization_test.cpp
    simulation_test.cpp
    step_info_test.cpp
    zoh_kernel_test.cpp
    loop_analysis_test.cpp
    continuous_loop_test.cpp
    loop_robustness_test.cpp
    state_space_test.cpp
    nyquist_winding_test.cpp
    random_test.cpp
    input_map_test.cpp
    process_structure_test.cpp
  LIBS identune::analysis)
