# Three mpmd behind one HAProxy front: clients dial the front (127.0.0.1:50051 on the host,
# MPM_PUBLISH to change) and see one service. Each daemon has its node id (session ids carry
# it: s-mpmd-1-...), its own data volume, and its peers (ListSessions on any node merges them).
# The front routes a session's calls on their x-mpm-session metadata to its node and new
# sessions round robin to the nodes whose grpc.health.v1 says SERVING
# (docker/haproxy/mpm-front.cfg; README "Many daemons").
#
#   docker compose -f docker/compose.cluster.yaml up -d --build
#   mpmctl --server 127.0.0.1:50051 submit scenes/default.json --watch --out out/default
#   mpmctl --server 127.0.0.1:50051 list           # every node's sessions
#   docker compose -f docker/compose.cluster.yaml down   (-v also deletes the volumes)
#
# Addresses: on a compose network each daemon is its service name on port 50051. Where the
# containers share the host's network (podman-docker here) add -f docker/compose.cluster.host.yaml
# and give each its own port and 127.0.0.1: MPM_NODE_HOST=127.0.0.1 MPM_NODE0_PORT=...
# MPM_NODE1_PORT=... MPM_NODE2_PORT=... MPM_FRONT_PORT=... (docker/cluster-smoke-test.sh does
# with MPM_HOST_NETWORK=1; that file says what podman-compose needs as well).
#
# Tokens and TLS: give every node the same --auth-tokens file (the front forwards the
# authorization header; ListSessions forwards it to peers); TLS at the front: set
# MPM_FRONT_CERT=/run/mpm/front.pem (certificate + key) in the front's environment and mount it.
name: mpm-cluster

x-node: &node
  image: mpm-service:latest
  healthcheck:
    test: ["CMD-SHELL", "mpmctl --server 127.0.0.1:$${MPMD_PORT} --timeout 3 health"]
    interval: 10s
    timeout: 5s
    retries: 3
    start_period: 10s
  stop_grace_period: 30s
  restart: unless-stopped

services:
  mpmd-0:
    <<: *node
    build:
      context: ..
      dockerfile: docker/Dockerfile
    environment:
      MPMD_PORT: "${MPM_NODE0_PORT:-50051}"
    command: ["--node-id", "mpmd-0", "--peers",
              "mpmd-1=${MPM_NODE_HOST:-mpmd-1}:${MPM_NODE1_PORT:-50051},mpmd-2=${MPM_NODE_HOST:-mpmd-2}:${MPM_NODE2_PORT:-50051}"]
    volumes: [mpm-data-0:/data]
  mpmd-1:
    <<: *node
    depends_on: [mpmd-0]   # the image is built once, by mpmd-0
    environment:
      MPMD_PORT: "${MPM_NODE1_PORT:-50051}"
    command: ["--node-id", "mpmd-1", "--peers",
              "mpmd-0=${MPM_NODE_HOST:-mpmd-0}:${MPM_NODE0_PORT:-50051},mpmd-2=${MPM_NODE_HOST:-mpmd-2}:${MPM_NODE2_PORT:-50051}"]
    volumes: [mpm-data-1:/data]
  mpmd-2:
    <<: *node
    depends_on: [mpmd-0]
    environment:
      MPMD_PORT: "${MPM_NODE2_PORT:-50051}"
    command: ["--node-id", "mpmd-2", "--peers",
              "mpmd-0=${MPM_NODE_HOST:-mpmd-0}:${MPM_NODE0_PORT:-50051},mpmd-1=${MPM_NODE_HOST:-mpmd-1}:${MPM_NODE1_PORT:-50051}"]
    volumes: [mpm-data-2:/data]

  front:
    image: mpm-service:latest
    depends_on: [mpmd-0, mpmd-1, mpmd-2]
    entrypoint: ["haproxy", "-db", "-f", "/etc/mpm/mpm-front.cfg"]
    tmpfs: [/data]   # the image's VOLUME, unused by the front: no anonymous volume left behind
    environment:
      MPM_FRONT_BIND: "0.0.0.0:${MPM_FRONT_PORT:-50051}"
      MPM_NODE1_NAME: mpmd-0
      MPM_NODE1_ADDR: "${MPM_NODE_HOST:-mpmd-0}:${MPM_NODE0_PORT:-50051}"
      MPM_NODE2_NAME: mpmd-1
      MPM_NODE2_ADDR: "${MPM_NODE_HOST:-mpmd-1}:${MPM_NODE1_PORT:-50051}"
      MPM_NODE3_NAME: mpmd-2
      MPM_NODE3_ADDR: "${MPM_NODE_HOST:-mpmd-2}:${MPM_NODE2_PORT:-50051}"
      MPM_CHECK_PATH: "/usr/local/bin:/usr/bin:/bin"
    ports:
      - "${MPM_PUBLISH:-127.0.0.1:50051}:${MPM_FRONT_PORT:-50051}"
    healthcheck:
      test: ["CMD-SHELL", "mpmctl --server 127.0.0.1:${MPM_FRONT_PORT:-50051} --timeout 3 health"]
      interval: 10s
      timeout: 5s
      retries: 3
    restart: unless-stopped

volumes:
  mpm-data-0:
  mpm-data-1:
  mpm-data-2:
