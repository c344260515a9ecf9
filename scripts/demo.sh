#!/usr/bin/env bash
# The main job: installs what is missing, builds mpmd and mpmctl, starts the daemon on a free
# loopback port, submits the default scene and streams its frames (particle PLY + per-object
# meshes + manifest.json) into out/default/ while it runs, then stops the daemon.
#   scripts/demo.sh [SCENE.json [more mpmctl submit options, e.g. --format glb]]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target mpmd mpmctl
scene=${1:-scenes/default.json}
[[ $# -gt 0 ]] && shift
out="out/$(basename "$scene" .json)"
port=${MPM_DEMO_PORT:-50051}
mkdir -p out
build/server/service/mpmd --listen "127.0.0.1:$port" --log-level warning 2> out/mpmd.log &
mpmd_pid=$!
trap 'kill "$mpmd_pid" 2>/dev/null; wait "$mpmd_pid" 2>/dev/null || true' EXIT
ctl=(build/client/cli/mpmctl --server "127.0.0.1:$port")
for _ in $(seq 50); do "${ctl[@]}" --timeout 1 health >/dev/null 2>&1 && break; sleep 0.2; done
"${ctl[@]}" submit "$scene" --watch --out "$out" "$@"
kill -TERM "$mpmd_pid"; wait "$mpmd_pid" || true; trap - EXIT
echo "frames in $out/: frame_NNNN_particles.ply (ParaView, Blender), frame_NNNN_<object>.obj"
echo "(Blender: File > Import > Wavefront; ParaView: open the .ply/.obj series), manifest.json"
