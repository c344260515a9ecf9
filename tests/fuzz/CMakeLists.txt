# libFuzzer targets (MPM_FUZZ=ON, clang; the root CMakeLists.txt instruments the libraries) and
# fuzz_corpus, the seed writer. scripts/fuzz.sh builds only these and runs them.
find_package(GTest REQUIRED)  # support/test_frames.h, for fuzz_corpus

# mpm_add_fuzzer(NAME SOURCE LIBS...): one libFuzzer binary; tests/ on its include path.
function(mpm_add_fuzzer name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARGN} mpm_options)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

mpm_add_fuzzer(scene_fuzz scene_fuzz.cc mpm_scene)
mpm_add_fuzzer(mesh_fuzz mesh_fuzz.cc mpm_geometry)
mpm_add_fuzzer(frame_fuzz frame_fuzz.cc mpm_wire_proto)
mpm_add_fuzzer(particle_ply_fuzz particle_ply_fuzz.cc mpm_export)

add_executable(fuzz_corpus fuzz_corpus.cc)
target_include_directories(fuzz_corpus PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(fuzz_corpus PRIVATE mpm_scene mpm_wire_proto mpm_export GTest::gtest mpm_options)

add_custom_target(mpm_fuzz DEPENDS scene_fuzz mesh_fuzz frame_fuzz particle_ply_fuzz fuzz_corpus)
