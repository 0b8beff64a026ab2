# libFuzzer targets (clang only): configure with CC=clang CXX=clang++
# -DPENRELIEF_FUZZ=ON and CMAKE_CXX_FLAGS with -fsanitize=fuzzer-no-link,address,undefined
# (tests/fuzz/run does all of it in its own build folder).
function(penrelief_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE PENRELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

penrelief_fuzzer(fuzz_firmware_line fuzz_firmware_line.cc)
target_link_libraries(fuzz_firmware_line PRIVATE penrelief::firmware)

penrelief_fuzzer(fuzz_gcode_job fuzz_gcode_job.cc)
target_link_libraries(fuzz_gcode_job PRIVATE penrelief::drivers penrelief::core)

penrelief_fuzzer(fuzz_svg fuzz_svg.cc)
target_link_libraries(fuzz_svg PRIVATE penrelief::toolpath)

penrelief_fuzzer(fuzz_strokes_json fuzz_strokes_json.cc)
target_link_libraries(fuzz_strokes_json PRIVATE penrelief::toolpath)

# The scene loader alone (its config checks), without the rest of the renderer.
penrelief_fuzzer(fuzz_scene_toml fuzz_scene_toml.cc ${PROJECT_SOURCE_DIR}/render/scene/scene.cc ${PROJECT_SOURCE_DIR}/render/scene/scene_keys.cc
  ${PROJECT_SOURCE_DIR}/render/terrain/vertical_units.cc)
target_link_libraries(fuzz_scene_toml PRIVATE penrelief::core glm::glm)

penrelief_fuzzer(fuzz_machine_toml fuzz_machine_toml.cc)
target_link_libraries(fuzz_machine_toml PRIVATE penrelief::machine)
