#!/usr/bin/env bash
# Cluster smoke test: brings up docker/compose.cluster.yaml (three mpmd and the HAProxy front),
# runs a short session through the front from the host's mpmctl, checks that the front lists it,
# that its id names one of the three nodes and that its frames stream through the front, then
# takes the cluster down with its volumes (trap on EXIT). Exits non-zero on any failure.
#
#   docker/cluster-smoke-test.sh
#   DOCKER=../shared/tools/podman-docker MPM_HOST_NETWORK=1 docker/cluster-smoke-test.sh
#
# Environment:
#   DOCKER=docker                  the docker command; compose runs as "$DOCKER compose"
#   COMPOSE="$DOCKER compose"      or another compose command
#   MPM_HOST_NETWORK=1             the containers share the host's network (podman-docker):
#                                  each daemon and the front get a free port on 127.0.0.1
#   MPM_PUBLISH=127.0.0.1:50071    the front's host address (compose.cluster.yaml's MPM_PUBLISH)
#   MPMCTL=build/client/cli/mpmctl the host's mpmctl
#   SMOKE_TIMEOUT=300              seconds the session may take
set -euo pipefail
cd "$(dirname "$0")/.."

read -r -a COMPOSE <<<"${COMPOSE:-${DOCKER:-docker} compose}"
free_port() { /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
if [ "${MPM_HOST_NETWORK:-0}" = 1 ]; then
  export MPM_NODE_HOST=127.0.0.1 MPM_NODE0_PORT=$(free_port) MPM_NODE1_PORT=$(free_port)
  export MPM_NODE2_PORT=$(free_port) MPM_FRONT_PORT=$(free_port)
  export MPM_PUBLISH=127.0.0.1:$MPM_FRONT_PORT
fi
export MPM_PUBLISH=${MPM_PUBLISH:-127.0.0.1:50071}
MPMCTL=${MPMCTL:-build/client/cli/mpmctl}
TIMEOUT=${SMOKE_TIMEOUT:-300}
export BUILDAH_FORMAT=docker
file=docker/compose.cluster.yaml
say() { echo "cluster-smoke-test: $*"; }
fail() { echo "cluster-smoke-test: FAIL: $*" >&2; exit 1; }
[ -x "$MPMCTL" ] || fail "no host mpmctl at $MPMCTL (set MPMCTL)"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/mpm-cluster-smoke.XXXXXX")
cleanup() {
  local rc=$?
  [ "$rc" -eq 0 ] || "${COMPOSE[@]}" -f "$file" logs --tail 30 >&2 2>&1 || true
  "${COMPOSE[@]}" -f "$file" down -v >/dev/null 2>&1 || true
  rm -rf "$tmp"
  if [ "$rc" -eq 0 ]; then say PASS; else echo "cluster-smoke-test: failed" >&2; fi
}
trap cleanup EXIT

say "bringing up $file (builds the image when needed)..."
"${COMPOSE[@]}" -f "$file" up -d --build >"$tmp/up.log" 2>&1 || { tail -n 40 "$tmp/up.log" >&2; fail "compose up failed"; }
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
for i in 1 2 3; do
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
