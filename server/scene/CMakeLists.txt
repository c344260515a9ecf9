# mpm_scene: scenes -> core Model + initial State.
add_library(mpm_scene builtin_scenes.cc)
target_link_libraries(mpm_scene PUBLIC mpm_core PRIVATE mpm_options)
