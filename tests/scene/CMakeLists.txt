foreach(name admission collider_scene material_sand material_scene object_transform scene_json scene_validation scene_builder scene_objects)
  mpm_add_test(${name}_test ${name}_test.cc mpm_scene)
  target_compile_definitions(${name}_test PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endforeach()
# The physics tests of colliders and materials resume runs from checkpoint bytes as recovery
# does (session/checkpoint.h).
foreach(name collider_scene material_sand material_scene)
  target_link_libraries(${name}_test PRIVATE mpm_session)
endforeach()
mpm_add_test(mesh_resolver_test mesh_resolver_test.cc mpm_scene)
target_compile_definitions(mesh_resolver_test PRIVATE
  MPM_MESH_RESOLVER_CASES="${CMAKE_CURRENT_SOURCE_DIR}/mesh_resolver_cases.txt")
mpm_add_test(scene_defaults_test scene_defaults_test.cc mpm_scene mpm_surface)
target_compile_definitions(scene_defaults_test PRIVATE
  MPM_SCENE_PROTO="${PROJECT_SOURCE_DIR}/proto/mpm/v1/scene.proto")
