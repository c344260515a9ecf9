# mpmctl: the command-line client (daemon commands over gRPC, `run` with the embedded engine, and
# `view`, the browser viewer's gateway).
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast (HTTP, WebSocket) and Asio, header-only
find_package(nlohmann_json REQUIRED)

# The viewer page and the three.js files it imports (client/viewer, its node_modules from
# scripts/deps.sh's `npm ci`), embedded into mpmctl.
set(viewer ${PROJECT_SOURCE_DIR}/client/viewer)
set(viewer_files
  /index.html=${viewer}/index.html
  /viewer.js=${viewer}/viewer.js
  /viewer.css=${viewer}/viewer.css
  /three.module.js=${viewer}/node_modules/three/build/three.module.js
  /three.core.js=${viewer}/node_modules/three/build/three.core.js
  /OrbitControls.js=${viewer}/node_modules/three/examples/jsm/controls/OrbitControls.js)
set(viewer_inputs "")
foreach(entry ${viewer_files})
  string(REGEX REPLACE "^[^=]*=" "" file ${entry})
  if(EXISTS ${file})
    list(APPEND viewer_inputs ${file})
  endif()
endforeach()
if(NOT EXISTS ${viewer}/node_modules/three/build/three.module.js)
  message(WARNING "three.js is not installed in client/viewer/node_modules (scripts/deps.sh runs "
                  "npm ci there): mpmctl view will serve a page that says so")
endif()
add_executable(embed_assets embed_assets.cc)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc
                   COMMAND embed_assets ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc ${viewer_files}
                   DEPENDS embed_assets ${viewer_inputs}
                   COMMENT "Embedding the viewer page")

add_library(mpmctl_lib connection.cc frames_command.cc output.cc run_command.cc
            scene_embed.cc session_commands.cc view_protocol.cc view_server.cc
            ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cc)
target_include_directories(mpmctl_lib PUBLIC ${PROJECT_SOURCE_DIR}/client)
target_link_libraries(mpmctl_lib PUBLIC mpm_run mpm_wire mpm_wire_proto mpm_export mpm_grpc mpm_scene
                                 mpm_core mpm_channel CLI11::CLI11 Boost::headers nlohmann_json::nlohmann_json
                                 PRIVATE mpm_options)
add_executable(mpmctl main.cc)
target_link_libraries(mpmctl PRIVATE mpmctl_lib mpm_options)
