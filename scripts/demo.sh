#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the engine on the default scene,
# writing per-frame statistics to out/default/stats.csv.
#   scripts/demo.sh [mpmctl run options, e.g. --scene seed --frames 300]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMPM_BUILD_TESTS=OFF >/dev/null
cmake --build build --target mpmctl
build/client/cli/mpmctl run --out out/default "$@"
