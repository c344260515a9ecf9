#!/usr/bin/python3
"""What the cluster's front (HAProxy, docker/haproxy/mpm-front.cfg) adds: per unary call
(GetSession) and on a 1M-particle frame's stream (StreamFrames, float32 and uint16), each
through the front and straight to the daemon, in the same run. Prints figures; asserts nothing.

  /usr/bin/python3 tests/bench/cluster_bench.py [--calls 2000] [--reps 5] [--build build]

One mpmd (node-a) and HAProxy on loopback; the config's two other nodes point at closed
ports (they stay down). The frame is frame 0 of scenes/dam-break.json (1,048,576 particles).
"""

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_port(port, seconds=20):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            time.sleep(0.05)
    raise SystemExit("nothing listens on %d" % port)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(REPO, "build"))
    ap.add_argument("--calls", type=int, default=2000)
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(args.build, "client", "python", "mpm_client_stubs"))
    sys.path.insert(0, os.path.join(REPO, "client", "python"))
    import grpc
    import mpm_client
    from mpm.v1 import simulation_pb2 as pb, simulation_pb2_grpc as pbg

    mpmd = os.path.join(args.build, "server", "service", "mpmd")
    mpmctl_dir = os.path.join(args.build, "client", "cli")
    cpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    model = next((l.split(":", 1)[1].strip() for l in cpu.splitlines() if l.startswith("Model name")), "?")
    print("cpu: %s, %d cores" % (model, os.cpu_count()))

    node_port, front_port = free_port(), free_port()
    env = dict(os.environ, OMP_WAIT_POLICY="passive")
    daemon = subprocess.Popen([mpmd, "--listen", "127.0.0.1:%d" % node_port, "--node-id", "node-a",
                               "--log-level", "warning"], env=env)
    front_env = dict(env, MPM_FRONT_BIND="127.0.0.1:%d" % front_port,
                     MPM_NODE1_NAME="node-a", MPM_NODE1_ADDR="127.0.0.1:%d" % node_port,
                     MPM_NODE2_NAME="node-b", MPM_NODE2_ADDR="127.0.0.1:%d" % free_port(),
                     MPM_NODE3_NAME="node-c", MPM_NODE3_ADDR="127.0.0.1:%d" % free_port(),
                     MPM_CHECK_PATH=":".join([os.path.join(REPO, "docker", "haproxy"), mpmctl_dir, "/usr/bin", "/bin"]))
    front = subprocess.Popen(["haproxy", "-db", "-f", os.path.join(REPO, "docker", "haproxy", "mpm-front.cfg")],
                             env=front_env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    try:
        wait_port(node_port)
        wait_port(front_port)
        time.sleep(2.5)  # the front's first health checks
        with open(os.path.join(REPO, "scenes", "dam-break.json")) as f:
            scene = json.load(f)
        scene["time"]["frames"] = 1
        with mpm_client.Client("127.0.0.1:%d" % node_port, timeout=600) as c:
            s = c.submit(scene)
            s.wait(timeout=600)
            session_id = s.id
            particles = s.info.particle_count
        options = [("grpc.max_receive_message_length", -1)]
        routes = {"direct": "127.0.0.1:%d" % node_port, "front": "127.0.0.1:%d" % front_port}
        meta = [("x-mpm-session", session_id)]
        print("session %s: %d particles" % (session_id, particles))
        for name, address in routes.items():
            with grpc.insecure_channel(address, options=options) as ch:
                stub = pbg.SimulationStub(ch)
                req = pb.GetSessionRequest(session_id=session_id)
                for _ in range(50):  # connect and warm up
                    stub.GetSession(req, metadata=meta, timeout=10)
                times = []
                for _ in range(args.calls):
                    t0 = time.perf_counter()
                    stub.GetSession(req, metadata=meta, timeout=10)
                    times.append(time.perf_counter() - t0)
                times.sort()
                print("%-6s GetSession: median %.1f us, p90 %.1f us, p99 %.1f us over %d calls" % (
                    name, 1e6 * statistics.median(times), 1e6 * times[int(0.9 * len(times))],
                    1e6 * times[int(0.99 * len(times))], len(times)))
                for encoding in (pb.FLOAT32, pb.UINT16):
                    rates = []
                    for _ in range(args.reps):
                        request = pb.StreamFramesRequest(
                            session_id=session_id, from_frame=0, to_frame=0,
                            content=pb.FrameContent(particles=True, position_encoding=encoding))
                        t0 = time.perf_counter()
                        n = 0
                        for chunk in stub.StreamFrames(request, metadata=meta, timeout=120):
                            n += len(chunk.data)
                        rates.append(n / (time.perf_counter() - t0))
                    print("%-6s StreamFrames %s: median %.0f MB/s (%d bytes a frame, %d reps)" % (
                        name, pb.PositionEncoding.Name(encoding), statistics.median(rates) / 1e6, n, args.reps))
    finally:
        front.terminate()
        daemon.terminate()
        front.wait()
        daemon.wait()


if __name__ == "__main__":
    main()
