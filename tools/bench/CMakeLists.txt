# Benchmarks (Google Benchmark) and measurement tools. Each *_bench.cpp is a Google Benchmark
# binary; each *_tool.cpp is a plain executable that prints a measurement.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  if(TARGET benchmark::benchmark)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE skinspace benchmark::benchmark)
  endif()
endforeach()
file(GLOB mtools CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_tool.cpp)
foreach(src ${mtools})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE skinspace)
  target_compile_definitions(${name} PRIVATE SKINSPACE_TOOL_CLI_PATH="$<TARGET_FILE:skinspace_cli>"
                             SKINSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
