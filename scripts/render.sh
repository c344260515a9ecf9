#!/usr/bin/env bash
# Renders frames of a finished run with Blender, headless (Cycles on the CPU), to PNGs:
#   scripts/render.sh [--install] OUT_DIR FRAME... [--png-dir DIR] [--prefix NAME]
#                     [--samples N] [--resolution W H] [--engine cycles|eevee]
#                     [--domain X Y Z] [--view-height F] [--save FILE.blend]
# OUT_DIR is what `mpmctl run SCENE --out OUT_DIR` (OBJ meshes, the default --format) or
# `mpmctl frames ID --out OUT_DIR --meshes` wrote; PNGs go to DIR/NAME<FRAME as 4 digits>.png
# (default OUT_DIR/render_0060.png). The options are client/python/examples/blender_render.py's.
# Blender is not in scripts/deps.sh; --install installs Debian's (apt-get install -y blender)
# when it is missing. $BLENDER overrides the blender binary.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
install=0
args=()
for a in "$@"; do
  if [[ $a == --install ]]; then install=1; else args+=("$a"); fi
done
if [[ ${#args[@]} -lt 2 || ${args[0]} == -h || ${args[0]} == --help ]]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
blender=${BLENDER:-blender}
if ! command -v "$blender" >/dev/null 2>&1; then
  if [[ $install == 0 ]]; then
    echo "render.sh: blender is not installed: apt-get install blender (or rerun with --install)" >&2
    exit 1
  fi
  sudo=(); [[ $(id -u) -ne 0 ]] && sudo=(sudo)
  "${sudo[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y blender
fi
exec "$blender" -b --factory-startup --python-exit-code 1 \
  --python "$here/client/python/examples/blender_render.py" -- "${args[@]}"
