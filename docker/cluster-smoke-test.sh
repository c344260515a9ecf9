#!/usr/bin/env bash
# Cluster smoke test: builds the image mpm-service:latest (docker/Dockerfile) unless it is there,
# brings up docker/compose.cluster.yaml (three mpmd and the HAProxy front) without building,
# runs three short sessions through the front from the host's mpmctl, checks that the front
# lists them, that their ids name the three nodes and that their frames stream through the
# front, then takes the cluster down with its volumes (trap on EXIT). Exits non-zero on any
# failure, with the end of compose up's output and the containers' logs.
#
#   docker/cluster-smoke-test.sh
#   DOCKER=../shared/tools/podman-docker MPM_HOST_NETWORK=1 docker/cluster-smoke-test.sh
#
# With MPM_HOST_NETWORK=1 the compose files are docker/compose.cluster.yaml and
# docker/compose.cluster.host.yaml (network_mode: host), and where compose is podman-compose it
# runs podman through docker/podman-host-network (podman-compose 1.0.3 adds a network to every
# container, which podman refuses beside host networking).
#
# Environment:
#   DOCKER=docker                  the docker command (builds the image; podman-docker works)
#   COMPOSE="$DOCKER compose"      or another compose command
#   MPM_HOST_NETWORK=1             the containers share the host's network (podman-docker):
#                                  each daemon and the front get a free port on 127.0.0.1
#   MPM_PUBLISH=127.0.0.1:50071    the front's host address (compose.cluster.yaml's MPM_PUBLISH)
#   SMOKE_REBUILD=1                build the image even when mpm-service:latest exists
#   BUILD_ARGS="..."               extra `docker build` arguments, e.g. --build-arg JOBS=4 or
#                                  --build-arg MPM_TEST_DIRS= (no unit tests in the build stage)
#   MPMCTL=build/client/cli/mpmctl the host's mpmctl
#   SMOKE_TIMEOUT=300              seconds the session may take
set -euo pipefail
cd "$(dirname "$0")/.."

DOCKER=${DOCKER:-docker}
read -r -a COMPOSE <<<"${COMPOSE:-$DOCKER compose}"
IMAGE=mpm-service:latest  # the image compose.cluster.yaml names
files=(-f docker/compose.cluster.yaml)
if [ "${MPM_HOST_NETWORK:-0}" = 1 ]; then
  # four distinct free ports (each socket stays bound until all four are chosen)
  read -r MPM_NODE0_PORT MPM_NODE1_PORT MPM_NODE2_PORT MPM_FRONT_PORT < <(/usr/bin/python3 -c '
import socket
ss = [socket.socket() for _ in range(4)]
for s in ss: s.bind(("127.0.0.1", 0))
print(*(s.getsockname()[1] for s in ss))')
  [ -n "$MPM_FRONT_PORT" ] || { echo "cluster-smoke-test: FAIL: no free ports" >&2; exit 1; }
  export MPM_NODE_HOST=127.0.0.1 MPM_NODE0_PORT MPM_NODE1_PORT MPM_NODE2_PORT MPM_FRONT_PORT
  export MPM_PUBLISH=127.0.0.1:$MPM_FRONT_PORT
  files+=(-f docker/compose.cluster.host.yaml)
fi
export MPM_PUBLISH=${MPM_PUBLISH:-127.0.0.1:50071}
MPMCTL=${MPMCTL:-build/client/cli/mpmctl}
TIMEOUT=${SMOKE_TIMEOUT:-300}
started=$(date +%s)
say() { echo "cluster-smoke-test: $*"; }
fail() { echo "cluster-smoke-test: FAIL: $*" >&2; exit 1; }
elapsed() { echo "$(( $(date +%s) - started )) s"; }
[ -x "$MPMCTL" ] || fail "no host mpmctl at $MPMCTL (set MPMCTL)"
podman_compose=no
case "$("${COMPOSE[@]}" version 2>&1 || true)" in *podman-compose*) podman_compose=yes ;; esac
if [ "${MPM_HOST_NETWORK:-0}" = 1 ] && [ "$podman_compose" = yes ]; then
  COMPOSE+=(--podman-path "$PWD/docker/podman-host-network")
fi
# A project of its own: compose up and down -v leave a cluster brought up as the README says
# (project mpm-cluster, compose.cluster.yaml's `name:`) and its volumes alone. podman-compose
# 1.0.3 ignores `name:` anyway.
project=mpm-cluster-smoke
COMPOSE+=(-p "$project" "${files[@]}")
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mpm-cluster-smoke.XXXXXX")
cleanup() {
  local rc=$?
  if [ "$rc" -ne 0 ]; then
    if [ -s "$tmp/up.log" ]; then
      echo "cluster-smoke-test: --- the end of compose up's output ---" >&2
      tail -n 40 "$tmp/up.log" >&2
    fi
    echo "cluster-smoke-test: --- the containers' logs ---" >&2
    "${COMPOSE[@]}" logs --tail 30 >&2 2>&1 || true
  fi
  "${COMPOSE[@]}" down -v >"$tmp/down.log" 2>&1 || { tail -n 20 "$tmp/down.log" >&2; rc=1; }
  local label=label=com.docker.compose.project=$project left
  left=$( ("$DOCKER" ps -aq --filter "$label"; "$DOCKER" volume ls -q --filter "$label") 2>/dev/null | tr '\n' ' ' || true)
  [ -z "$left" ] || { echo "cluster-smoke-test: left after compose down (containers, volumes): $left" >&2; rc=1; }
  rm -rf "$tmp"
  if [ "$rc" -eq 0 ]; then say "PASS in $(elapsed)"; else echo "cluster-smoke-test: failed after $(elapsed)" >&2; fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- the image: built here, once, so that compose up builds nothing --------------------------
if [ "${SMOKE_REBUILD:-0}" != 1 ] && "$DOCKER" image inspect "$IMAGE" >/dev/null 2>&1; then
  say "image $IMAGE exists: not rebuilt (SMOKE_REBUILD=1 rebuilds it)"
else
  say "building $IMAGE (docker/Dockerfile${BUILD_ARGS:+ with $BUILD_ARGS})..."
  DOCKER=$DOCKER docker/build-image.sh "$IMAGE" cluster-smoke-test || fail "docker build failed"
  say "built in $(elapsed)"
fi

# --- the cluster -------------------------------------------------------------------------------
say "bringing up ${files[*]} (compose up -d --no-build)..."
"${COMPOSE[@]}" up -d --no-build >"$tmp/up.log" 2>&1 || fail "compose up failed"
# podman-compose 1.0.3 exits 0 when a container does not start: count the running ones.
running=$("$DOCKER" ps -q --filter "label=com.docker.compose.project=$project" | wc -l)
if [ "$running" -ne 4 ]; then
  hint=""
  [ "$podman_compose" = no ] || [ "${MPM_HOST_NETWORK:-0}" = 1 ] || hint=" (podman-docker: MPM_HOST_NETWORK=1)"
  fail "$running of 4 containers running after compose up$hint"
fi
say "4 containers up; front at $MPM_PUBLISH"
ctl() { "$MPMCTL" --server "$MPM_PUBLISH" --timeout 10 "$@"; }
for _ in $(seq 120); do ctl health >/dev/null 2>&1 && break; sleep 1; done
ctl health >/dev/null || fail "the front at $MPM_PUBLISH is not SERVING after 120 s"
sleep 3  # every node's first health check at the front

/usr/bin/python3 - "$tmp/short.json" <<'PY'
import json, sys
scene = json.load(open("scenes/default.json"))
scene["time"]["frames"] = 5
json.dump(scene, open(sys.argv[1], "w"))
PY
ids=()
for _ in 1 2 3; do
  out=$(ctl --json submit "$tmp/short.json") || fail "submit through the front failed: $out"
  ids+=("$(sed -n 's/.*"id":"\(s-[a-z0-9-]*\)".*/\1/p' <<<"$out")")
done
say "submitted ${ids[*]}"
nodes=$(for id in "${ids[@]}"; do id=${id#s-}; echo "${id%-*}"; done | sort -u | tr '\n' ' ')
for n in $nodes; do case "$n" in mpmd-0|mpmd-1|mpmd-2) ;; *) fail "session on unknown node '$n'" ;; esac; done
say "nodes: $nodes"
for id in "${ids[@]}"; do
  timeout "$TIMEOUT" "$MPMCTL" --server "$MPM_PUBLISH" watch "$id" >/dev/null || fail "watch $id through the front failed"
  ctl status "$id" | grep -q 'state: COMPLETED' || fail "$id did not complete"
  ctl frames "$id" --out "$tmp/$id" >/dev/null || fail "frames of $id through the front failed"
  [ -s "$tmp/$id/manifest.json" ] || fail "no manifest for $id"
done
listed=$(ctl list)
for id in "${ids[@]}"; do grep -q "$id" <<<"$listed" || fail "the front's list lacks $id"; done
say "3 sessions on $(wc -w <<<"$nodes") node(s) completed, streamed and listed through the front"
