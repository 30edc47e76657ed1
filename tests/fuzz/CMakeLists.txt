# libFuzzer targets (SKINSPACE_FUZZ=ON, clang; tools/fuzz.sh builds and runs them) or, in a
# normal build, replays of their seeds and regression inputs as fast CTest tests.
set(fuzz_targets table_loader config spectra_csv image_input maps)
set(fuzz_lib_table_loader skinspace_table)
set(fuzz_lib_config skinspace_bake)
set(fuzz_lib_spectra_csv skinspace_color)
set(fuzz_lib_image_input skinspace_image)
set(fuzz_lib_maps skinspace_image)

foreach(t ${fuzz_targets})
  if(SKINSPACE_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set(exe fuzz_${t})
  else()
    add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
    set(exe fuzz_replay_${t})
    add_test(NAME FuzzReplay.${t}
             COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/${t}/seeds
                     ${CMAKE_CURRENT_SOURCE_DIR}/${t}/regressions)
  endif()
  target_link_libraries(${exe} PRIVATE ${fuzz_lib_${t}})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE SKINSPACE_ROOT_DIR="${SKINSPACE_ROOT_DIR}")
endforeach()
