foreach(name admission collider_scene object_transform scene_json scene_validation scene_builder scene_objects)
  mpm_add_test(${name}_test ${name}_test.cc mpm_scene)
  target_compile_definitions(${name}_test PRIVATE MPM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
endforeach()
# The collider tests resume a run from checkpoint bytes as recovery does (session/checkpoint.h).
target_link_libraries(collider_scene_test PRIVATE mpm_session)
# The materials in motion (plasticine, Neo-Hookean, viscous fluid), resumed from checkpoints too.
mpm_add_test(material_scene_test material_scene_test.cc mpm_scene)
target_link_libraries(material_scene_test PRIVATE mpm_session)
mpm_add_test(mesh_resolver_test mesh_resolver_test.cc mpm_scene)
target_compile_definitions(mesh_resolver_test PRIVATE
  MPM_MESH_RESOLVER_CASES="${CMAKE_CURRENT_SOURCE_DIR}/mesh_resolver_cases.txt")
mpm_add_test(scene_defaults_test scene_defaults_test.cc mpm_scene mpm_surface)
target_compile_definitions(scene_defaults_test PRIVATE
  MPM_SCENE_PROTO="${PROJECT_SOURCE_DIR}/proto/mpm/v1/scene.proto")
