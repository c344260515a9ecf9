# mpm-service image: mpmd (the daemon) and mpmctl (the client) on Debian 12.
#
#   docker build -f docker/Dockerfile -t mpm-service .         (from the repository root)
#   docker run -d --name mpmd -p 50051:50051 -v mpm-data:/data mpm-service
#
# Two stages on debian:bookworm-slim: `build` installs the -dev packages, builds mpmd, mpmctl
# and a subset of the unit tests (MPM_TEST_DIRS) and runs those tests; the runtime stage holds
# only the shared libraries the two binaries need, the binaries and the example scenes. Every
# package comes from Debian's archive (no other network access is needed).
#
# Build arguments:
#   JOBS=2                     parallel compile jobs (ninja -j)
#   MPM_TEST_DIRS="base core geometry export scene session"
#                              tests/<dir> whose unit tests are built and run; "" skips the
#                              tests. The default leaves out surface (slow to compile),
#                              service and cli (real daemons on loopback: docker/smoke-test.sh
#                              covers the image end to end) and python (needs Python packages).
# Podman: build with --format docker (or BUILDAH_FORMAT=docker), otherwise the OCI image
# format drops HEALTHCHECK.

# ---------------------------------------------------------------------------------------------
FROM debian:bookworm-slim AS build

# scripts/deps.sh's build packages, less the benchmark, Python and openssl (service tests) ones.
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      g++ cmake ninja-build pkgconf \
      libeigen3-dev libgtest-dev libgmock-dev libcli11-dev \
      libprotobuf-dev protobuf-compiler libgrpc++-dev protobuf-compiler-grpc grpc-proto \
      libassimp-dev assimp-testmodels zlib1g-dev nlohmann-json3-dev libboost-dev \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
# Only what the build reads, so that editing docker/, scripts/ or the README keeps the cache.
COPY CMakeLists.txt ./
COPY proto proto
COPY server server
COPY client client
COPY tests tests
COPY scenes scenes
# The viewer page's three.js (client/viewer/package-lock.json), embedded into mpmctl: the
# host's client/viewer/node_modules when scripts/deps.sh installed it (no network needed),
# else npm ci here (Debian's nodejs and npm, the npm registry).
RUN if [ ! -f client/viewer/node_modules/three/build/three.module.js ]; then \
      apt-get update -qq \
      && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null \
      && (cd client/viewer && npm ci --omit=dev --no-audit --no-fund --loglevel=error) \
      && rm -rf /var/lib/apt/lists/*; \
    fi

ARG JOBS=2
ARG MPM_TEST_DIRS="base core geometry export scene session"
# MPM_NATIVE stays OFF: the binaries must run on any x86-64 host, not just the build machine.
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DMPM_NATIVE=OFF \
      -DMPM_BUILD_TESTS=ON -DMPM_BUILD_BENCH=OFF >/dev/null \
 && tests=$(for d in $MPM_TEST_DIRS; do \
              ninja -C /build -t targets all | sed -n "s|^\(tests/$d/[A-Za-z0-9_]*_test\): .*|\1|p"; \
            done) \
 && echo "building mpmd mpmctl" $tests \
 && ninja -C /build -j"$JOBS" mpmd mpmctl $tests

# Tests of binaries not built above appear as <name>_NOT_BUILT: excluded, as is the Python suite.
RUN if [ -n "$MPM_TEST_DIRS" ]; then \
      ctest --test-dir /build -E '_NOT_BUILT$' -LE python -j"$JOBS" --output-on-failure --no-tests=error; \
    fi \
 && strip --strip-unneeded /build/server/service/mpmd /build/client/cli/mpmctl

# ---------------------------------------------------------------------------------------------
FROM debian:bookworm-slim AS runtime-files

# The runtime libraries of mpmd and mpmctl (ldd of both: gRPC 1.51, protobuf 3.21, abseil,
# c-ares, re2, OpenSSL 3, assimp 5 with draco and minizip, libgomp, libstdc++) and HAProxy 2.6
# for the cluster's front; no docs or locales, no apt lists left behind.
RUN printf '%s\n' 'path-exclude=/usr/share/doc/*' 'path-exclude=/usr/share/man/*' \
      'path-exclude=/usr/share/info/*' 'path-exclude=/usr/share/locale/*' \
      'path-exclude=/usr/share/lintian/*' >/etc/dpkg/dpkg.cfg.d/90-mpm-nodoc \
 && apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623 libc-ares2 libre2-9 libssl3 \
      libassimp5 libgomp1 libstdc++6 zlib1g \
      haproxy \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log

RUN groupadd --system --gid 10001 mpm \
 && useradd --system --uid 10001 --gid mpm --home-dir /data --no-create-home \
      --shell /usr/sbin/nologin mpm \
 && mkdir -p /data /meshes \
 && chown mpm:mpm /data

COPY --from=build /build/server/service/mpmd /build/client/cli/mpmctl /usr/local/bin/
COPY --from=build /src/scenes/ /opt/mpm/scenes/
COPY docker/entrypoint.sh /usr/local/bin/mpm-entrypoint
# The cluster's front (docker/compose.cluster.yaml, docker/k8s/): HAProxy with its config and
# its grpc.health.v1 check (mpmctl health).
COPY docker/haproxy/mpm-front.cfg /etc/mpm/mpm-front.cfg
COPY docker/haproxy/mpm-health-check /usr/local/bin/mpm-health-check
# Fail the build, not the first start, if a runtime library is missing.
RUN ! ldd /usr/local/bin/mpmd /usr/local/bin/mpmctl | grep 'not found' \
 && mpmd --version && mpmctl --version \
 && MPM_FRONT_BIND=:50051 MPM_NODE1_NAME=a MPM_NODE2_NAME=b MPM_NODE3_NAME=c \
    MPM_NODE1_ADDR=127.0.0.1:1 MPM_NODE2_ADDR=127.0.0.1:2 MPM_NODE3_ADDR=127.0.0.1:3 \
    MPM_CHECK_PATH=/usr/local/bin haproxy -c -q -f /etc/mpm/mpm-front.cfg
# What the base image carries and a server does not need (docs, locales, apt's caches); the
# final stage copies this tree as one layer, so the deleted files really leave the image.
RUN rm -rf /usr/share/doc/* /usr/share/man/* /usr/share/info/* /usr/share/locale/* \
      /usr/share/lintian/* /var/cache/apt/* /var/cache/debconf/*-old /var/lib/apt/lists/* \
      /var/log/*.log

# ---------------------------------------------------------------------------------------------
FROM scratch
COPY --from=runtime-files / /
RUN chown mpm:mpm /data  # COPY may not keep ownership

# scenes/seed*.json name mesh files (bunny.obj, ...) that are not in the image: mount a mesh
# folder at /meshes (read-only); mpmctl submit finds them there ($MPM_MESH_PATH) and embeds
# them. mpmd itself reads mesh files only with --mesh-path /meshes. The other example scenes are
# self-contained. MPM_SERVER is mpmctl's default --server (docker exec CONTAINER mpmctl ...).
ENV MPM_MESH_PATH=/meshes \
    MPMD_PORT=50051 \
    MPMD_DATA_DIR=/data \
    MPM_SERVER=127.0.0.1:50051
WORKDIR /opt/mpm
USER mpm:mpm
VOLUME ["/data"]
EXPOSE 50051

# grpc.health.v1 (not behind --auth-tokens). With TLS, override it: --tls-ca and a certificate
# valid for 127.0.0.1 (see the README). MPMD_PORT follows a --listen with another port.
HEALTHCHECK --interval=10s --timeout=5s --start-period=10s --retries=3 \
  CMD mpmctl --server "127.0.0.1:${MPMD_PORT}" --timeout 3 health || exit 1

# mpmd --listen 0.0.0.0:$MPMD_PORT --data-dir $MPMD_DATA_DIR, plus the flags given to
# `docker run` (sessions and frames survive restarts in the /data volume); `docker run IMAGE
# mpmctl ...` runs the client instead (docker/entrypoint.sh).
ENTRYPOINT ["/usr/local/bin/mpm-entrypoint"]
CMD []
