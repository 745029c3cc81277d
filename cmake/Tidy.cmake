# The `tidy` target (and build preset): clang-tidy with the project's .clang-tidy over every
# source file of analysis/, ident/, design/, workflow/, cli/ and python/ in this build's compile database, their
# own headers included through the HeaderFilterRegex. .clang-tidy makes every finding an
# error, so the target fails unless the code is clean. It compiles nothing: it reads the
# compile commands that CMAKE_EXPORT_COMPILE_COMMANDS (the base preset) writes.
# clang-tidy runs through scripts/tidy-cache, which skips a unit that passed before when
# nothing it reads has changed (a cache in ~/.cache/identune/tidy, keyed on the
# preprocessed unit, clang-tidy's version and .clang-tidy): a rerun on the same machine
# checks only what changed, and a cold run checks everything.
find_program(IDENTUNE_RUN_CLANG_TIDY NAMES run-clang-tidy-14 run-clang-tidy)
find_program(IDENTUNE_CLANG_TIDY NAMES clang-tidy-14 clang-tidy)
if(IDENTUNE_RUN_CLANG_TIDY AND IDENTUNE_CLANG_TIDY)
  cmake_host_system_information(RESULT identune_cores QUERY NUMBER_OF_LOGICAL_CORES)
  add_custom_target(tidy
    COMMAND ${CMAKE_COMMAND} -E env IDENTUNE_CLANG_TIDY=${IDENTUNE_CLANG_TIDY}
            ${IDENTUNE_RUN_CLANG_TIDY} -quiet -p ${CMAKE_BINARY_DIR}
            -clang-tidy-binary ${PROJECT_SOURCE_DIR}/scripts/tidy-cache -j ${identune_cores}
            "^${PROJECT_SOURCE_DIR}/(analysis|ident|design|workflow|cli|python)/.*\\.cpp$"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    COMMENT "clang-tidy on analysis/ ident/ design/ workflow/ cli/ python/"
    VERBATIM USES_TERMINAL)
endif()
