# The Python package `identune`: the extension module identune._core (pybind11, a thin
# binding over the steps of workflow/ and the libraries) and the pure-Python
# files beside it. The build lays out a complete, importable package in
# ${CMAKE_BINARY_DIR}/python/identune (PYTHONPATH=build/release/python); setup.py
# (pip install) copies that folder into the wheel.
set(identune_python_dir ${CMAKE_BINARY_DIR}/python/identune)
# NO_EXTRAS: no link-time optimisation (the libraries are not LTO objects; it only costs
# link time) and no stripping (gdb keeps the symbols).
pybind11_add_module(identune_python MODULE NO_EXTRAS
  src/module.cpp
  src/conversions.cpp
  src/errors.cpp
  src/bind_settings.cpp
  src/bind_analysis.cpp
  src/bind_model.cpp
  src/bind_core.cpp
  src/bind_fleet.cpp)
set_target_properties(identune_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${identune_python_dir})
target_include_directories(identune_python PRIVATE src)
# The workflow alone (no CLI11, no CLI): the steps, the settings, the formats and batch's
# recording; and the routing of Ceres' log.
target_link_libraries(identune_python PRIVATE identune::workflow identune_solver_log)

# The pure-Python files, copied next to the module on every build (copy_if_different: a
# change to one is picked up without a reconfigure).
set(identune_python_files __init__.py __init__.pyi fleet.py fleet.pyi py.typed)
set(identune_python_copies)
foreach(file IN LISTS identune_python_files)
  list(APPEND identune_python_copies COMMAND ${CMAKE_COMMAND} -E copy_if_different
       ${CMAKE_CURRENT_SOURCE_DIR}/identune/${file} ${identune_python_dir}/${file})
endforeach()
add_custom_target(identune_python_package ALL ${identune_python_copies}
  DEPENDS identune_python
  COMMENT "identune: the Python package in ${identune_python_dir}")
