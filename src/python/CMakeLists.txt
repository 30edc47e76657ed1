# The Python module `skinspace` (pybind11 from Debian's pybind11-dev, numpy in and out):
# <build>/python/skinspace/ (importable with PYTHONPATH=<build>/python) and, on install,
# <prefix>/lib/python3.X/dist-packages/skinspace/. Debian's own interpreter (/usr/bin/python3)
# is the default: Debian's python3-numpy and python3-pytest are installed for it.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(pkg_dir ${PROJECT_BINARY_DIR}/python/skinspace)
pybind11_add_module(skinspace_python MODULE py_module.cpp py_table.cpp py_images.cpp)
target_link_libraries(skinspace_python PRIVATE skinspace)
set_target_properties(skinspace_python PROPERTIES OUTPUT_NAME _skinspace LIBRARY_OUTPUT_DIRECTORY ${pkg_dir})
# The pure-Python part, copied next to the extension at every build.
add_custom_command(TARGET skinspace_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/skinspace/__init__.py
          ${CMAKE_CURRENT_SOURCE_DIR}/skinspace/mlp_export.py ${pkg_dir}/)
set(SKINSPACE_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "")
set(SKINSPACE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "")

set(SKINSPACE_PYTHON_INSTALL_DIR
    ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
    CACHE STRING "Where `cmake --install` puts the Python package (relative to the prefix)")
install(TARGETS skinspace_python LIBRARY DESTINATION ${SKINSPACE_PYTHON_INSTALL_DIR}/skinspace)
install(FILES skinspace/__init__.py skinspace/mlp_export.py DESTINATION ${SKINSPACE_PYTHON_INSTALL_DIR}/skinspace)
