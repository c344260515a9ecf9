# mpm_scene: proto Scene -> core Model + initial State, with validation, the mesh resolver and
# the scene's objects described.
add_library(mpm_scene admission.cc collider_validation.cc field_checks.cc mesh_resolver.cc object_geometry.cc object_transform.cc scene_builder.cc
            scene_colliders.cc scene_json.cc scene_objects.cc scene_validation.cc)
target_link_libraries(mpm_scene PUBLIC mpm_core mpm_proto mpm_geometry PRIVATE mpm_options mpm_surface)
