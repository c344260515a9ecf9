#!/usr/bin/env bash
# Installs the Debian packages that mpm-service needs to build and test, when they are missing.
# Idempotent and silent when everything is present; works as root or through sudo.
#   scripts/deps.sh          build + test dependencies
# Then the viewer's npm packages (client/viewer: three.js for the page, puppeteer-core for its
# browser test), `npm ci` from the lockfile, skipped while node_modules matches it.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  g++ cmake ninja-build pkgconf
  libeigen3-dev           # mpm_core linear algebra
  libgtest-dev libgmock-dev  # tests
  libbenchmark-dev        # tests/bench
  libcli11-dev            # mpmctl command line
  libboost-dev            # mpmctl view: Boost.Beast (HTTP, WebSocket) and Asio, header-only
  libprotobuf-dev protobuf-compiler  # proto/: scene format (JSON mapping) and wire types
  libassimp-dev           # server/geometry, server/export: meshes in any format
  assimp-testmodels       # tests/geometry: real model files, broken ones included
  zlib1g-dev nlohmann-json3-dev  # server/base: CRC-32; server/export: manifest JSON
  libgrpc++-dev protobuf-compiler-grpc grpc-proto  # mpmd and mpmctl: gRPC, health.proto
  openssl                 # tests/service: certificates for the TLS tests
  clang-14 libclang-rt-14-dev libomp-14-dev  # fuzz.sh and the sanitizer trees: libFuzzer, ASan, UBSan, TSan, libomp (Archer)
  python3-grpcio python3-protobuf python3-numpy python3-pytest python3-matplotlib  # client/python, its tests, examples
  haproxy                 # tests/cluster and docker/: the gRPC front of many daemons
  chromium                # tests/viewer: the page in a real browser (headless, WebGL through SwiftShader)
)
# node and npm for client/viewer, from Debian unless some node is already there (NodeSource's
# nodejs carries its own npm and conflicts with Debian's npm package).
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -gt 0 ]]; then
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "deps.sh: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  echo "deps.sh: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  # Packages with a service (haproxy) must not start it: a policy-rc.d forbids starts during
  # this install (when the machine has none of its own); the tests start what they need.
  policy=/usr/sbin/policy-rc.d
  if [[ ! -e $policy ]]; then
    printf '#!/bin/sh\nexit 101\n' | "${sudo_cmd[@]}" tee "$policy" >/dev/null
    "${sudo_cmd[@]}" chmod +x "$policy"
    trap '"${sudo_cmd[@]}" rm -f "$policy"' EXIT
  fi
  "${sudo_cmd[@]}" apt-get update -qq >/dev/null
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# client/viewer/node_modules from package-lock.json; the stamp is the lockfile it was made from.
viewer=client/viewer
stamp=$viewer/node_modules/.deps-lock
if ! cmp -s "$viewer/package-lock.json" "$stamp"; then
  echo "deps.sh: npm ci in $viewer" >&2
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  cp "$viewer/package-lock.json" "$stamp"
fi
