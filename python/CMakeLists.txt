# The Python module: `import semloc` (python/semloc/__init__.py over the pybind11 module
# _semloc, bindings.cc), built into ${build}/python/semloc/; docs/python.md. Debian's
# pybind11, numpy and pytest (scripts/bootstrap.sh installs them); without pybind11 the
# module is left out with a message.
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT Python3_Development.Module_FOUND)
  message(STATUS "semloc: pybind11 or Python 3's headers not found: the Python module is not built "
                 "(scripts/bootstrap.sh installs pybind11-dev python3-dev python3-numpy python3-pytest)")
  set(SEMLOC_PYTHON_MODULE OFF PARENT_SCOPE)
  return()
endif()
set(SEMLOC_PYTHON_MODULE ON PARENT_SCOPE)
pybind11_add_module(semloc_python MODULE bindings.cc)
set_target_properties(semloc_python PROPERTIES OUTPUT_NAME _semloc LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/semloc)
target_link_libraries(semloc_python PRIVATE semloc_harness)
configure_file(semloc/__init__.py ${PROJECT_BINARY_DIR}/python/semloc/__init__.py COPYONLY)
