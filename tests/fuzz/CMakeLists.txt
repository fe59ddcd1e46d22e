# libFuzzer targets, one binary per parser (tests/fuzz/fuzz_targets.cpp picks the parser by
# TETRAST_FUZZ_TARGET). Configured by the `fuzz` preset: clang, every library compiled with
# -fsanitize=fuzzer-no-link,address,undefined, each target linked with -fsanitize=fuzzer.
set(TETRAST_FUZZ_TARGETS
  tetgen vtk vtu gmsh plot3d raw ucd off ply stl vp arbvp arbfp rc ts scene experiment)
set(TETRAST_FUZZ_TARGETS ${TETRAST_FUZZ_TARGETS} PARENT_SCOPE)
add_custom_target(fuzz_all)
foreach(t IN LISTS TETRAST_FUZZ_TARGETS)
  add_executable(fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_targets.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE TETRAST_FUZZ_TARGET="${t}")
  target_link_libraries(fuzz_${t} PRIVATE tetrast::scene)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(fuzz_all fuzz_${t})
endforeach()
