# Install rules: the stage libraries as an exported CMake package (find_package(skinspace)
# gives skinspace::skinspace and skinspace::<stage>), their headers as
# <prefix>/include/skinspace/<stage>/*.h, a pkg-config file, the CLI, the shipped data
# (config/, lut/, the report renderer) under <prefix>/share/skinspace, and the bash completion.
include(CMakePackageConfigHelpers)

get_property(stages GLOBAL PROPERTY SKINSPACE_STAGES)
install(TARGETS ${stages} skinspace EXPORT skinspaceTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/skinspace
        FILES_MATCHING PATTERN "*.h" PATTERN "python" EXCLUDE)
install(TARGETS skinspace_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS skinspace_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/skinspace)

set(cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/skinspace)
install(EXPORT skinspaceTargets NAMESPACE skinspace:: DESTINATION ${cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/tools/cmake/skinspaceConfig.cmake.in
  ${PROJECT_BINARY_DIR}/skinspaceConfig.cmake INSTALL_DESTINATION ${cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/skinspaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/skinspaceConfig.cmake ${PROJECT_BINARY_DIR}/skinspaceConfigVersion.cmake
        DESTINATION ${cmake_dir})

# pkg-config: the stage archives in link order and what they need (for Makefile users).
set(pc_libs "")
foreach(s calibrate image report inverse mlp forward bake table mc color physics config core)
  string(APPEND pc_libs " -lskinspace_${s}")
endforeach()
set(pc_extra "")
set(pc_cflags "")
foreach(d ${HDF5_INCLUDE_DIRS})
  string(APPEND pc_cflags " -I${d}")
endforeach()
foreach(l ${HDF5_CXX_LIBRARIES})
  string(APPEND pc_extra " ${l}")
endforeach()
if(SKINSPACE_MPI)
  foreach(l ${MPI_CXX_LIBRARIES})
    string(APPEND pc_extra " ${l}")
  endforeach()
endif()
file(RELATIVE_PATH pc_up "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(${PROJECT_SOURCE_DIR}/tools/cmake/skinspace.pc.in ${PROJECT_BINARY_DIR}/skinspace.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/skinspace.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/ DESTINATION ${SKINSPACE_DATA_SUBDIR}/config)
install(FILES ${PROJECT_SOURCE_DIR}/lut/default.h5 ${PROJECT_SOURCE_DIR}/lut/default_mlp.bin
              ${PROJECT_SOURCE_DIR}/lut/README.md DESTINATION ${SKINSPACE_DATA_SUBDIR}/lut)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/report/ DESTINATION ${SKINSPACE_DATA_SUBDIR}/tools/report
        PATTERN "__pycache__" EXCLUDE)
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/completion/skinspace.bash)
  install(FILES ${PROJECT_SOURCE_DIR}/tools/completion/skinspace.bash
          DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME skinspace)
endif()
