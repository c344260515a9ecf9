#!/usr/bin/env bash
# Container smoke test: builds the image, starts mpmd in it, submits a short copy of
# scenes/default.json from the host's mpmctl and from mpmctl inside the container, checks every
# file the manifests list (size and CRC-32), that a rerun of `mpmctl frames` finds them all
# there, that mpmd runs as non-root (PID 1, uid != 0), that `docker stop` (SIGTERM) shuts it
# down cleanly (exit code 0, "mpmd stopped") and that after `docker start` the session and its
# frames come back from the /data volume (--data-dir). Stops and removes everything it started
# (trap on EXIT); exits non-zero with a message on any failure.
#
#   docker/smoke-test.sh
#   DOCKER=../shared/tools/podman-docker docker/smoke-test.sh
#
# Environment:
#   DOCKER=docker                  the docker command (podman-docker works)
#   IMAGE=mpm-service:smoke        tag to build and test
#   SKIP_BUILD=1                   test IMAGE as it is, without building it
#   BUILD_ARGS="..."               extra `docker build` arguments, e.g. --build-arg JOBS=4
#   MPMCTL=build/client/cli/mpmctl the host's mpmctl (relative to the repository root)
#   PYTHON=/usr/bin/python3        checks manifests (json, zlib)
#   SMOKE_FRAMES=10                frames of the shortened default scene
#   SMOKE_TIMEOUT=300              seconds each submission may take
set -euo pipefail
cd "$(dirname "$0")/.."

DOCKER=${DOCKER:-docker}
IMAGE=${IMAGE:-mpm-service:smoke}
MPMCTL=${MPMCTL:-build/client/cli/mpmctl}
PYTHON=${PYTHON:-/usr/bin/python3}
FRAMES=${SMOKE_FRAMES:-10}
SUBMIT_TIMEOUT=${SMOKE_TIMEOUT:-300}

started=$(date +%s)
say() { echo "smoke-test: $*"; }
fail() { echo "smoke-test: FAIL: $*" >&2; exit 1; }
elapsed() { echo "$(( $(date +%s) - started )) s"; }

command -v "$DOCKER" >/dev/null || fail "no docker command '$DOCKER' (set DOCKER)"
[ -x "$MPMCTL" ] || fail "no host mpmctl at $MPMCTL (build it: cmake --build build --target mpmctl, or set MPMCTL)"
[ -x "$PYTHON" ] || fail "no python3 at $PYTHON (set PYTHON)"
"$PYTHON" -c 'import json, zlib' || fail "$PYTHON lacks json/zlib"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/mpm-smoke.XXXXXX")
name=mpm-smoke-$$
container_started=no
cleanup() {
  local rc=$?
  if [ "$container_started" = yes ]; then
    if [ "$rc" -ne 0 ]; then
      echo "smoke-test: --- last lines of the container's log ---" >&2
      "$DOCKER" logs "$name" 2>&1 | tail -n 40 >&2 || true
    fi
    "$DOCKER" rm -f -v "$name" >/dev/null 2>&1 || true
  fi
  rm -rf "$tmp"
  if [ "$rc" -eq 0 ]; then say "PASS in $(elapsed)"; else echo "smoke-test: failed after $(elapsed)" >&2; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- image ---------------------------------------------------------------------------------
if [ "${SKIP_BUILD:-0}" != 1 ]; then
  say "building $IMAGE (docker/Dockerfile; log in the output on failure)..."
  DOCKER=$DOCKER docker/build-image.sh "$IMAGE" smoke-test || fail "docker build failed"
  say "built in $(elapsed)"
fi
user=$("$DOCKER" image inspect --format '{{.Config.User}}' "$IMAGE") || fail "no image $IMAGE"
case "${user%%:*}" in ""|0|root) fail "the image runs as root (User '$user')" ;; esac
healthcheck=$("$DOCKER" image inspect --format '{{json .Config.Healthcheck}}' "$IMAGE")
case "$healthcheck" in *"mpmctl"*health*) ;; *) fail "the image has no mpmctl health check ($healthcheck; podman: --format docker)" ;; esac
size=$("$DOCKER" image inspect --format '{{.Size}}' "$IMAGE")
say "image $IMAGE: user $user, $(( size / 1000000 )) MB"

# --- start the daemon ------------------------------------------------------------------------
port=$("$PYTHON" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
# Container port = host port (MPMD_PORT), so this works with bridge and host networking alike.
"$DOCKER" run -d --name "$name" -p "127.0.0.1:$port:$port" -e "MPMD_PORT=$port" \
  --health-interval 2s --health-start-period 5s "$IMAGE" >"$tmp/run.log" 2>&1 ||
  { cat "$tmp/run.log" >&2; fail "docker run failed"; }
container_started=yes
say "started container $name on 127.0.0.1:$port"

health_status() {
  "$DOCKER" inspect --format '{{.State.Health.Status}}' "$name" 2>/dev/null ||
    "$DOCKER" inspect --format '{{.State.Healthcheck.Status}}' "$name" 2>/dev/null || echo unknown
}
wait_healthy() {
  local deadline=$(( $(date +%s) + 90 )) status=starting
  while :; do
    [ "$("$DOCKER" inspect --format '{{.State.Running}}' "$name")" = true ] || fail "the container exited during start-up"
    # Podman runs health checks from systemd timers, which a container host may lack: run one.
    "$DOCKER" healthcheck run "$name" >/dev/null 2>&1 || true
    status=$(health_status)
    [ "$status" = healthy ] && return 0
    [ "$(date +%s)" -lt "$deadline" ] || fail "not healthy after 90 s (health status: $status)"
    sleep 1
  done
}
stop_cleanly() {  # docker stop = SIGTERM; mpmd must log it, shut down and exit 0
  "$DOCKER" stop -t 30 "$name" >/dev/null 2>"$tmp/stop.log" || { cat "$tmp/stop.log" >&2; fail "docker stop failed"; }
  local code
  code=$("$DOCKER" inspect --format '{{.State.ExitCode}}' "$name")
  [ "$code" = 0 ] || fail "mpmd exited with $code after docker stop (SIGTERM), expected 0"
  "$DOCKER" logs "$name" >"$tmp/mpmd.log" 2>&1 || fail "docker logs failed"
  [ "$(grep -c 'received SIGTERM' "$tmp/mpmd.log")" -ge "$1" ] || fail "mpmd did not log 'received SIGTERM' after docker stop"
  [ "$(grep -c 'mpmd stopped' "$tmp/mpmd.log")" -ge "$1" ] || fail "no 'mpmd stopped' in the log after docker stop"
}
wait_healthy
say "container healthy ($(elapsed) since the start)"
"$MPMCTL" --server "127.0.0.1:$port" health >/dev/null || fail "host mpmctl health through the published port failed"

uid=$("$DOCKER" exec "$name" sh -c 'grep "^Uid:" /proc/1/status' | awk '{print $2}')
pid1=$("$DOCKER" exec "$name" cat /proc/1/comm)
[ "$pid1" = mpmd ] || fail "PID 1 in the container is '$pid1', not mpmd"
if [ -z "$uid" ] || [ "$uid" = 0 ]; then fail "mpmd runs as uid '$uid' (root)"; fi
say "mpmd is PID 1, uid $uid"

# --- the viewer ------------------------------------------------------------------------------
# mpmctl view inside the container serves the page and the three.js it embeds (bash's /dev/tcp
# as the HTTP client: the image has no curl).
vport=$("$PYTHON" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"$DOCKER" exec -d "$name" mpmctl --server "127.0.0.1:$port" view --listen "127.0.0.1:$vport" >/dev/null ||
  fail "docker exec mpmctl view failed"
fetch() {  # fetch PATH: the first bytes of the viewer's answer
  "$DOCKER" exec "$name" bash -c "exec 3<>/dev/tcp/127.0.0.1/$vport && printf 'GET $1 HTTP/1.0\\r\\n\\r\\n' >&3 && head -c 400 <&3" 2>/dev/null
}
for _ in $(seq 50); do fetch /stats | grep -q '200 OK' && break; sleep 0.2; done
for path in / /viewer.js /three.module.js /OrbitControls.js; do
  fetch "$path" | grep -q '200 OK' || fail "the viewer in the container does not serve $path"
done
say "the viewer serves its page and three.js (mpmctl view in the container)"

# --- submissions -----------------------------------------------------------------------------
"$PYTHON" - "$tmp/smoke.json" "$FRAMES" <<'EOF'
import json, sys
scene = json.load(open("scenes/default.json"))
scene["time"]["frames"] = int(sys.argv[2])
json.dump(scene, open(sys.argv[1], "w"), indent=1)
EOF

cat >"$tmp/check.py" <<'EOF'
# check.py FRAMES DIR...: each DIR's manifest.json lists FRAMES + 1 frames, every file is there
# with its size and CRC-32, and all DIRs hold the same files.
import json, os, sys, zlib
frames = int(sys.argv[1])
listings = []
for out in sys.argv[2:]:
    m = json.load(open(os.path.join(out, "manifest.json")))
    problems = []
    # frames simulated plus the initial frame 0
    if m["frame_count"] != frames + 1 or len(m["frames"]) != frames + 1:
        problems.append(f"{len(m['frames'])} of frame_count {m['frame_count']} frames, expected {frames + 1}")
    listing = {}
    for f in m["frames"]:
        kinds = [x["kind"] for x in f["files"]]
        if kinds.count("particles") != 1 or kinds.count("mesh") != len(m["objects"]):
            problems.append(f"frame {f['index']}: files {kinds}, expected particles + {len(m['objects'])} meshes")
        for x in f["files"]:
            p = os.path.join(out, x["path"])
            if not os.path.isfile(p):
                problems.append(f"{x['path']}: missing"); continue
            data = open(p, "rb").read()
            crc = zlib.crc32(data) & 0xffffffff
            if len(data) != x["bytes"] or crc != x["crc32"]:
                problems.append(f"{x['path']}: {len(data)} bytes crc32 {crc}, manifest {x['bytes']} / {x['crc32']}")
            listing[x["path"]] = (x["bytes"], x["crc32"])
    if problems:
        sys.exit(f"{out}:\n  " + "\n  ".join(problems[:20]))
    n = sum(len(f["files"]) for f in m["frames"])
    print(f"smoke-test:   {os.path.basename(out)}: {len(m['frames'])} frames, {n} files "
          f"({sum(b for b, _ in listing.values())} bytes), sizes and CRC-32s match the manifest")
    listings.append(listing)
names = [os.path.basename(d) for d in sys.argv[2:]]
for name, listing in zip(names[1:], listings[1:]):
    if listing != listings[0]:
        diff = sorted(p for p in set(listing) | set(listings[0]) if listing.get(p) != listings[0].get(p))
        sys.exit(f"{names[0]} and {name} differ in {len(diff)} files, e.g. {diff[:5]}")
print(f"smoke-test:   {' and '.join(names)} hold identical files")
EOF

say "host mpmctl: submit ($FRAMES frames) --watch --out ..."
rc=0
timeout "$SUBMIT_TIMEOUT" "$MPMCTL" --server "127.0.0.1:$port" --json submit "$tmp/smoke.json" --watch \
  --out "$tmp/host-out" >"$tmp/host-submit.log" 2>&1 || rc=$?
[ "$rc" -eq 0 ] || { tail -n 20 "$tmp/host-submit.log" >&2; fail "host mpmctl submit failed (exit code $rc; 124: timed out)"; }
session=$("$PYTHON" -c '
import json, sys
for line in open(sys.argv[1]):
    try: o = json.loads(line)
    except ValueError: continue
    if isinstance(o, dict) and o.get("id"): print(o["id"]); break' "$tmp/host-submit.log")
[ -n "$session" ] || { tail -n 20 "$tmp/host-submit.log" >&2; fail "no session id in mpmctl submit --json's output"; }

say "container mpmctl: submit ($FRAMES frames) --watch --out ..."
"$DOCKER" exec -i "$name" sh -c 'cat > /tmp/smoke.json' <"$tmp/smoke.json" || fail "could not copy the scene into the container"
timeout "$SUBMIT_TIMEOUT" "$DOCKER" exec "$name" mpmctl --server "127.0.0.1:$port" --quiet submit /tmp/smoke.json \
  --watch --out /tmp/smoke-out >"$tmp/ctr-submit.log" 2>&1 || rc=$?
[ "$rc" -eq 0 ] || { tail -n 20 "$tmp/ctr-submit.log" >&2; fail "mpmctl submit inside the container failed (exit code $rc; 124: timed out)"; }
"$DOCKER" cp "$name:/tmp/smoke-out" "$tmp/ctr-out" || fail "docker cp of the container's output failed"

# Every file in each manifest: there, with its size and CRC-32; both runs give the same files
# (the engine is deterministic).
"$PYTHON" "$tmp/check.py" "$FRAMES" "$tmp/host-out" "$tmp/ctr-out" || fail "output check failed"

rerun=$("$MPMCTL" --server "127.0.0.1:$port" --json frames "$session" --out "$tmp/host-out") ||
  fail "mpmctl frames rerun failed"
"$PYTHON" -c '
import json, sys
r = json.loads(sys.argv[1].strip().splitlines()[-1])
if r["written"] != 0 or r["already_present"] != int(sys.argv[2]) or r["missing"] != 0:
    sys.exit(f"mpmctl frames rerun: {r}, expected 0 written, {sys.argv[2]} already there")' "$rerun" "$((FRAMES + 1))" ||
  fail "the rerun of mpmctl frames did not find every frame already there"
say "mpmctl frames $session rerun: 0 frames written, $((FRAMES + 1)) already there"

sessions=$("$DOCKER" exec "$name" sh -c 'ls /data/sessions 2>/dev/null | wc -l')
[ "$sessions" -ge 2 ] || fail "--data-dir /data holds $sessions sessions, expected 2"
say "/data/sessions holds $sessions sessions"

# --- SIGTERM, and a restart on the same volume -----------------------------------------------
stop_cleanly 1
say "docker stop: mpmd received SIGTERM, logged 'mpmd stopped', exit code 0"
"$DOCKER" start "$name" >/dev/null 2>"$tmp/start.log" || { cat "$tmp/start.log" >&2; fail "docker start failed"; }
wait_healthy
rerun=$("$MPMCTL" --server "127.0.0.1:$port" --json frames "$session" --out "$tmp/host-out2") ||
  fail "mpmctl frames after the restart failed: the session did not survive in /data"
"$PYTHON" -c '
import json, sys
r = json.loads(sys.argv[1].strip().splitlines()[-1])
if r["written"] != int(sys.argv[2]) or r["missing"] != 0:
    sys.exit(f"mpmctl frames after the restart: {r}, expected {sys.argv[2]} written")' "$rerun" "$((FRAMES + 1))" ||
  fail "the frames did not survive the restart"
"$PYTHON" "$tmp/check.py" "$FRAMES" "$tmp/host-out2" "$tmp/host-out" || fail "output check after the restart failed"
say "after docker stop + start: session $session and its $((FRAMES + 1)) frames served again from /data"
stop_cleanly 2
say "second docker stop: clean too"
