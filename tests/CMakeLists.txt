find_package(GTest REQUIRED)
include(GoogleTest)

# One fast test executable per stage (tests/<stage>/*_test.cpp) and one slow one
# (*_slowtest.cpp, ctest label "slow"). The default suite is `ctest -LE slow`.

function(skinspace_tests stage)  # ARGN: the libraries the tests link
  file(GLOB fast CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*_test.cpp)
  if(fast)
    add_executable(test_${stage} ${fast})
    target_link_libraries(test_${stage} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    # Tests find the CLI through this (or $SKINSPACE_CLI), the shipped files through
    # SKINSPACE_ROOT_DIR (or $SKINSPACE_ROOT).
    target_compile_definitions(test_${stage} PRIVATE SKINSPACE_CLI_PATH="$<TARGET_FILE:skinspace_cli>"
                               SKINSPACE_ROOT_DIR="${SKINSPACE_ROOT_DIR}")
    gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60)
  endif()
  file(GLOB slow CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*_slowtest.cpp)
  if(slow)
    add_executable(slowtest_${stage} ${slow})
    target_link_libraries(slowtest_${stage} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_include_directories(slowtest_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(slowtest_${stage} PRIVATE SKINSPACE_CLI_PATH="$<TARGET_FILE:skinspace_cli>"
                               SKINSPACE_ROOT_DIR="${SKINSPACE_ROOT_DIR}")
    gtest_discover_tests(slowtest_${stage} PROPERTIES LABELS slow DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

skinspace_tests(core skinspace_core)
skinspace_tests(config skinspace_config)
skinspace_tests(physics skinspace_physics)
skinspace_tests(color skinspace_color)
skinspace_tests(mc skinspace_mc)
skinspace_tests(table skinspace_bake)  # table_io_test bakes its tiny tables
skinspace_tests(bake skinspace_bake)
skinspace_tests(calibrate skinspace_calibrate)
skinspace_tests(forward skinspace_forward skinspace_bake)
skinspace_tests(inverse skinspace_inverse skinspace_bake)  # fixtures bake tiny tables
skinspace_tests(mlp skinspace_image skinspace_bake)  # the slow test renders the demo face
# The image and CLI tests write PNG / JPEG / TIFF fixtures with OpenImageIO directly.
skinspace_tests(image skinspace_image skinspace_bake PkgConfig::OIIO)
skinspace_tests(report skinspace_report skinspace_bake)
skinspace_tests(cli skinspace_image skinspace_bake PkgConfig::OIIO)
foreach(t test_cli test_mlp test_report slowtest_report)
  if(TARGET ${t})
    add_dependencies(${t} skinspace_cli)
  endif()
endforeach()
if(TARGET test_cli AND SKINSPACE_MPI AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(test_cli PRIVATE SKINSPACE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# The Python package (src/python) with pytest, from the build tree.
if(TARGET skinspace_python)
  add_test(NAME PythonPackage
           COMMAND ${SKINSPACE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(PythonPackage PROPERTIES TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${SKINSPACE_PYTHON_DIR};SKINSPACE_CLI=$<TARGET_FILE:skinspace_cli>;PYTHONDONTWRITEBYTECODE=1")
endif()
