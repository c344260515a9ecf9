# mpm_export: the files a person opens: particle PLY, meshes (OBJ ours, PLY / GLB through assimp),
# the export folder's manifest.json and file names, and the frame exporter that writes a Frame
# as all of these (frame_export.h).
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(mpm_export export_names.cc frame_export.cc manifest.cc mesh_export.cc obj_writer.cc
                       particle_ply.cc)
target_link_libraries(mpm_export PUBLIC mpm_frame mpm_surface mpm_base
                                 PRIVATE assimp::assimp nlohmann_json::nlohmann_json mpm_options)
