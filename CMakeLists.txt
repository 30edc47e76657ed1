cmake_minimum_required(VERSION 3.22)
project(skinspace VERSION 0.1.0 LANGUAGES CXX)

# One library per stage (src/<stage>), thin tools, tests that mirror src/.
# Each stage is its own static library so a stage's tests link only what they use.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SKINSPACE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SKINSPACE_BUILD_BENCH "Build the Google Benchmark tools" ON)
option(SKINSPACE_MPI "Distribute `skinspace bake` over MPI ranks (OpenMPI, libopenmpi-dev)" OFF)
option(SKINSPACE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see tools/fuzz.sh)" OFF)
option(SKINSPACE_PYTHON "Build the Python module `skinspace` (pybind11-dev, python3-dev, python3-numpy)" ON)

include(GNUInstallDirs)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
# OpenEXR carries the maps; OpenImageIO reads the other image formats. Both through pkg-config:
# Debian 12's OpenImageIO CMake package wants openimageio-tools and OpenCV headers.
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS CXX)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG QUIET)
find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra)

# The shipped data (config/, lut/, tools/report/) is found at run time (src/core/paths.h):
# $SKINSPACE_ROOT, else <dir>/share/skinspace above the executable or module, else the install
# prefix's. The build tree gets <build>/share/skinspace linking to the source folders, so
# binaries in the build tree find them the way installed ones do.
set(SKINSPACE_DATA_SUBDIR ${CMAKE_INSTALL_DATADIR}/skinspace)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/share/skinspace/tools)
foreach(d config lut tools/report)
  if(NOT EXISTS ${CMAKE_CURRENT_BINARY_DIR}/share/skinspace/${d})
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${d} ${CMAKE_CURRENT_BINARY_DIR}/share/skinspace/${d} SYMBOLIC)
  endif()
endforeach()
# Tests and fuzz replays read the source tree's files directly.
set(SKINSPACE_ROOT_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

# The git version is refreshed at every build (tools/cmake/write_version.cmake).
set(SKINSPACE_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/git_version.cpp)
add_custom_target(skinspace_git_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${SKINSPACE_VERSION_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/cmake/write_version.cmake
  BYPRODUCTS ${SKINSPACE_VERSION_CPP})

function(skinspace_stage name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${name}/*.cpp)
  # An always-present stub keeps a stage without sources yet (mid-development) buildable.
  set(stub ${CMAKE_CURRENT_BINARY_DIR}/stage_${name}.cpp)
  if(NOT EXISTS ${stub})
    file(WRITE ${stub} "// generated: keeps the stage library non-empty\n")
  endif()
  add_library(skinspace_${name} STATIC ${srcs} ${stub})
  add_library(skinspace::${name} ALIAS skinspace_${name})
  set_target_properties(skinspace_${name} PROPERTIES EXPORT_NAME ${name})
  # Installed headers: <prefix>/include/skinspace/<stage>/*.h, included as
  # <skinspace/<stage>/x.h>; inside, headers include each other as "<stage>/x.h".
  target_include_directories(skinspace_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/skinspace>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(skinspace_${name} PUBLIC ${ARG_DEPS})
  set_property(GLOBAL APPEND PROPERTY SKINSPACE_STAGES skinspace_${name})
endfunction()

skinspace_stage(core DEPS Threads::Threads)
target_sources(skinspace_core PRIVATE ${SKINSPACE_VERSION_CPP})
add_dependencies(skinspace_core skinspace_git_version)
target_compile_definitions(skinspace_core PUBLIC SKINSPACE_VERSION="${PROJECT_VERSION}")
set_source_files_properties(src/core/paths.cpp PROPERTIES COMPILE_DEFINITIONS
  SKINSPACE_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/skinspace")
target_link_libraries(skinspace_core PUBLIC ${CMAKE_DL_LIBS})
skinspace_stage(config DEPS skinspace_core)
if(TARGET tomlplusplus::tomlplusplus)
  target_link_libraries(skinspace_config PUBLIC tomlplusplus::tomlplusplus)
endif()
skinspace_stage(physics DEPS skinspace_config)
skinspace_stage(color DEPS skinspace_core PkgConfig::OCIO Eigen3::Eigen)
# The float batch CIEDE2000 loops vectorise only with these: `#pragma omp simd` (the colour stage
# does not link OpenMP; -fopenmp-simd needs no runtime) and a std::sqrt without its errno branch.
set_source_files_properties(src/color/ciede2000_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno")
skinspace_stage(mc DEPS skinspace_core OpenMP::OpenMP_CXX)
# The white walk kernel vectorises over walks (`#pragma omp simd`; no errno branch of sqrt; no
# trapping FP, without which AVX2 cannot if-convert the selects);
# without FMA contraction every target clone (AVX-512, AVX2, baseline) gives the same bits.
set_source_files_properties(src/mc/white_lanes.cpp PROPERTIES
  COMPILE_OPTIONS "-fopenmp-simd;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
# The table format (grid, table, table I/O, identity): core + HDF5 only, so a reader of tables
# links no Monte Carlo, OCIO or MPI.
skinspace_stage(table DEPS skinspace_core ${HDF5_CXX_LIBRARIES})
target_include_directories(skinspace_table PUBLIC ${HDF5_INCLUDE_DIRS})
# The generator: bake, checkpoints, MPI, path reweighting, simulate.
skinspace_stage(bake DEPS skinspace_table skinspace_physics skinspace_color skinspace_mc
                Eigen3::Eigen OpenMP::OpenMP_CXX)
# Single-threaded Eigen in the bake: bitwise results independent of thread count.
target_compile_definitions(skinspace_bake PRIVATE EIGEN_DONT_PARALLELIZE)
if(SKINSPACE_MPI)
  # The C API only (src/bake/mpi_bake.cpp); MPI_Init runs only under mpirun / srun.
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_link_libraries(skinspace_bake PUBLIC MPI::MPI_CXX)
  target_compile_definitions(skinspace_bake PUBLIC SKINSPACE_HAVE_MPI=1)
endif()
skinspace_stage(forward DEPS skinspace_table skinspace_color Eigen3::Eigen)
# The compact MLP (issue 5): network, losses, training; single-threaded Eigen so training is
# bitwise reproducible. Below the inverse, which makes it one of its methods.
skinspace_stage(mlp DEPS skinspace_forward skinspace_config OpenMP::OpenMP_CXX)
target_compile_definitions(skinspace_mlp PRIVATE EIGEN_DONT_PARALLELIZE)
skinspace_stage(inverse DEPS skinspace_forward skinspace_mlp skinspace_config lz4 OpenMP::OpenMP_CXX)
skinspace_stage(image DEPS skinspace_inverse PkgConfig::OPENEXR OpenMP::OpenMP_CXX)
# The OpenImageIO plugin (image/oiio_plugin.h): PNG / JPEG / TIFF, loaded at run time, so that
# OIIO's ~260 shared libraries (0.55 s and 131 MB at every start when linked) are paid only by
# the commands that read or write such a file. A module with hidden symbols; it carries its own
# copies of the two checks it runs before decoding.
add_library(skinspace_oiio MODULE src/oiio/skinspace_oiio.cpp src/image/image_integrity.cpp src/core/input_limits.cpp)
target_include_directories(skinspace_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(skinspace_oiio PRIVATE PkgConfig::OIIO)
set_target_properties(skinspace_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
set_source_files_properties(src/image/oiio_plugin.cpp PROPERTIES COMPILE_DEFINITIONS
  "SKINSPACE_OIIO_BUILD_PATH=\"$<TARGET_FILE:skinspace_oiio>\";SKINSPACE_OIIO_INSTALL_PATH=\"${CMAKE_INSTALL_FULL_LIBDIR}/skinspace/libskinspace_oiio.so\";SKINSPACE_INSTALL_LIBDIR=\"${CMAKE_INSTALL_LIBDIR}\"")
add_dependencies(skinspace_image skinspace_oiio)
find_package(nlohmann_json 3 REQUIRED)
skinspace_stage(report DEPS skinspace_inverse nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
# Model calibration against measured spectra (issue 14): white walks + reweighting + fits.
skinspace_stage(calibrate DEPS skinspace_bake skinspace_report)

# Everything: skinspace::skinspace.
add_library(skinspace INTERFACE)
add_library(skinspace::skinspace ALIAS skinspace)
target_link_libraries(skinspace INTERFACE skinspace_image skinspace_report skinspace_bake skinspace_calibrate)

file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/skinspace/*.cpp)
add_executable(skinspace_cli ${cli_srcs})
set_target_properties(skinspace_cli PROPERTIES OUTPUT_NAME skinspace)
target_link_libraries(skinspace_cli PRIVATE skinspace CLI11::CLI11)
# `--version` names OpenImageIO's version from its header (the plugin is not loaded for that).
target_include_directories(skinspace_cli PRIVATE ${OIIO_INCLUDE_DIRS})

if(SKINSPACE_PYTHON)
  add_subdirectory(src/python)
endif()

include(tools/cmake/install.cmake)

if(SKINSPACE_BUILD_BENCH)
  find_package(benchmark QUIET)
  add_subdirectory(tools/bench)
endif()

if(SKINSPACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Fuzz targets (SKINSPACE_FUZZ) or, in a normal build with tests, their corpus replays.
if(SKINSPACE_FUZZ OR SKINSPACE_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
