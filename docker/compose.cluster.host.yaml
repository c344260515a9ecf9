# Host networking for docker/compose.cluster.yaml: every container shares the host's network, so
# each daemon and the front need their own port on 127.0.0.1 (there are no service names to
# resolve and no compose network). For engines without a working bridge network, e.g. podman
# here (podman-docker); docker/cluster-smoke-test.sh adds this file with MPM_HOST_NETWORK=1:
#
#   MPM_NODE_HOST=127.0.0.1 MPM_NODE0_PORT=50061 MPM_NODE1_PORT=50062 MPM_NODE2_PORT=50063 \
#   MPM_FRONT_PORT=50051 docker compose -p mpm-cluster -f docker/compose.cluster.yaml \
#     -f docker/compose.cluster.host.yaml up -d
#
# The front's `ports` entry of the base file stays (a merge cannot drop it): with host networking
# the engine discards it with a warning, and the front binds 127.0.0.1:$MPM_FRONT_PORT itself.
# podman-compose 1.0.3 gives every container its project network as well, which podman refuses
# beside host networking: run it with --podman-path docker/podman-host-network (the smoke test
# does).
services:
  mpmd-0:
    network_mode: host
  mpmd-1:
    network_mode: host
  mpmd-2:
    network_mode: host
  front:
    network_mode: host
    environment:
      MPM_FRONT_BIND: "127.0.0.1:${MPM_FRONT_PORT:-50051}"
