# Tests of mpm_run, one binary per source file of server/run; ctest names start with the
# binary's ("run_runner_test.RunnerTest.FramesAreTheEnginesBitForBit").
foreach(name frame_builder runner)
  mpm_add_test(run_${name}_test ${name}_test.cc PREFIXED mpm_run)
endforeach()

# The default scene's fluid surface over 120 frames (about a minute).
mpm_add_test(run_default_scene_surface_test default_scene_surface_test.cc PREFIXED mpm_run)
target_compile_definitions(run_default_scene_surface_test PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
