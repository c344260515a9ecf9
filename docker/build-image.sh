#!/usr/bin/env bash
# Builds an image from docker/Dockerfile for the smoke tests (docker/smoke-test.sh,
# docker/cluster-smoke-test.sh): `$DOCKER build -f docker/Dockerfile -t IMAGE $BUILD_ARGS .` from
# the repository root, its output in a temporary log. On failure prints the log's last 60 lines
# and exits 1; on success prints the build stage's test summary (ctest), each line after PREFIX.
#
#   docker/build-image.sh IMAGE [PREFIX]
#   DOCKER=../shared/tools/podman-docker BUILD_ARGS="--build-arg MPM_TEST_DIRS=" docker/build-image.sh mpm-service:latest
#
# Environment: DOCKER=docker, BUILD_ARGS (extra `docker build` arguments, word-split).
# Podman: BUILDAH_FORMAT=docker is set, so that the image keeps its HEALTHCHECK.
set -euo pipefail
cd "$(dirname "$0")/.."
image=${1:?usage: docker/build-image.sh IMAGE [PREFIX]}
prefix=${2:-build-image}
log=$(mktemp "${TMPDIR:-/tmp}/mpm-image-build.XXXXXX")
trap 'rm -f "$log"' EXIT
export BUILDAH_FORMAT=docker
# shellcheck disable=SC2086
if ! "${DOCKER:-docker}" build -f docker/Dockerfile -t "$image" ${BUILD_ARGS:-} . >"$log" 2>&1; then
  tail -n 60 "$log" >&2
  exit 1
fi
grep -E '^([0-9]+% tests passed|Total Test time)' "$log" | sed "s/^/$prefix:   build stage: /" || true
