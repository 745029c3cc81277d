# The refined PID, the GA tuner and the firmware export arrive with the tuning issues;
# until then design is a header-free interface target so that the dependency graph
# (design -> analysis) and the installed package already have their final shape.
add_library(identune_design INTERFACE)
add_library(identune::design ALIAS identune_design)
set_target_properties(identune_design PROPERTIES EXPORT_NAME design)
target_link_libraries(identune_design INTERFACE identune::analysis)
install(TARGETS identune_design EXPORT identuneTargets)
