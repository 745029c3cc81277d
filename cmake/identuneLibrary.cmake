# identune_add_library(NAME SOURCES... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# One library per folder: public headers in include/identune/<name>/, private code in
# src/. Exported as identune::<name> in the build tree and after install.
function(identune_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(identune_${name} ${ARG_SOURCES})
  add_library(identune::${name} ALIAS identune_${name})
  set_target_properties(identune_${name} PROPERTIES
    EXPORT_NAME ${name}
    OUTPUT_NAME identune_${name})
  target_include_directories(identune_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(identune_${name} PUBLIC cxx_std_20)
  # Bit-identity contracts (the tuner's cost and the exported C controller against the
  # simulation, the ZOH step shared by every simulator) need each expression rounded as
  # written: no fused multiply-adds, in the libraries and in whatever compiles their inline
  # kernels (PUBLIC: tests, the CLI and installed consumers get it too).
  target_compile_options(identune_${name} PUBLIC -ffp-contract=off)
  target_link_libraries(identune_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  install(TARGETS identune_${name} EXPORT identuneTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
