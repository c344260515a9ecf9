#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the engine on the default scene,
# writing per-frame statistics to out/default/stats.csv (out/<scene name>/ for another scene).
#   scripts/demo.sh [SCENE.json [more mpmctl run options, e.g. --frames 30]]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target mpmctl
scene=${1:-scenes/default.json}
[[ $# -gt 0 ]] && shift
build/client/cli/mpmctl run "$scene" --out "out/$(basename "$scene" .json)" "$@"
