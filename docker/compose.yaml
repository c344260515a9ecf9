# mpmd in a container, a one-shot client that submits scenes/default.json once the daemon is
# healthy and streams its frames and meshes into docker/out/, and the live viewer on
# http://127.0.0.1:8080/ (MPM_VIEWER_PUBLISH to change).
#
#   mkdir -p docker/out
#   MPM_UID=$(id -u) MPM_GID=$(id -g) docker compose -f docker/compose.yaml up --build
#   docker compose -f docker/compose.yaml run --rm submit --server mpmd:50051 health
#   docker compose -f docker/compose.yaml down        (add -v to delete the data volume too)
#
# MPM_PUBLISH: the host address of the daemon's port (default 127.0.0.1:50051);
# MPM_SERVER_ADDR: the address the client dials (default mpmd:50051, the service's name);
# MPM_UID/MPM_GID: the client's user (default the image's, 10001, which must be able to write
# ./out).
# Podman: podman-compose -f docker/compose.yaml up (with BUILDAH_FORMAT=docker so that the
# image keeps its HEALTHCHECK). podman-compose 1.0.3 (Debian 12) ignores
# `condition: service_healthy` and only orders the start.
name: mpm

services:
  mpmd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: mpm-service:latest
    # The image runs mpmd --listen 0.0.0.0:50051 --data-dir /data; flags given here are added,
    # e.g. tokens and TLS (files mounted read-only below):
    # command: ["--auth-tokens", "/run/mpm/tokens", "--tls-cert", "/run/mpm/server.pem",
    #           "--tls-key", "/run/mpm/server.key", "--on-shutdown", "finish"]
    ports:
      - "${MPM_PUBLISH:-127.0.0.1:50051}:50051"   # MPM_PUBLISH=50051 for every interface
    volumes:
      - mpm-data:/data
      # - ./secrets:/run/mpm:ro
      # - /path/to/meshes:/meshes:ro              # for scenes/seed*.json ($MPM_MESH_PATH)
    healthcheck:
      test: ["CMD-SHELL", "mpmctl --server 127.0.0.1:50051 --timeout 3 health"]
      interval: 10s
      timeout: 5s
      retries: 3
      start_period: 10s
    stop_grace_period: 30s   # SIGTERM, then up to --shutdown-timeout for --on-shutdown finish
    restart: unless-stopped

  submit:
    image: mpm-service:latest
    depends_on:
      mpmd:
        condition: service_healthy
    entrypoint: ["mpmctl"]
    command: ["--server", "${MPM_SERVER_ADDR:-mpmd:50051}", "submit", "scenes/default.json", "--watch", "--out", "/out"]
    # The host user, so that the files in ./out are yours (create ./out first).
    user: "${MPM_UID:-10001}:${MPM_GID:-10001}"
    volumes:
      - ./out:/out
    restart: "no"

  # The live viewer (mpmctl view): open http://127.0.0.1:8080/ on the host. Behind TLS and
  # tokens, add the connection flags to its command as for any mpmctl command.
  viewer:
    image: mpm-service:latest
    depends_on:
      mpmd:
        condition: service_healthy
    entrypoint: ["mpmctl"]
    command: ["--server", "${MPM_SERVER_ADDR:-mpmd:50051}", "view", "--listen", "0.0.0.0:8080"]
    ports:
      - "${MPM_VIEWER_PUBLISH:-127.0.0.1:8080}:8080"
    restart: unless-stopped

volumes:
  mpm-data:
