#!/usr/bin/env bash
# Installs the Debian packages that mpm-service needs to build and test, when they are missing.
# Idempotent and silent when everything is present; works as root or through sudo.
#   scripts/deps.sh          build + test dependencies
set -euo pipefail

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
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "deps.sh: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
echo "deps.sh: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq >/dev/null
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
