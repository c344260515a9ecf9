"""Fixtures of the Python client tests: a real mpmd on a free loopback port, clients, small
scenes built as dicts, and mpmctl.

Environment (set by tests/python/CMakeLists.txt for ctest; defaults for a checkout built into
build/): MPMD, MPMCTL (binaries), MPM_CLIENT_STUBS (the generated stubs' folder).
"""

import os
import signal
import socket
import subprocess
import sys
import time

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "client", "python"))

import mpm_client  # noqa: E402

MPMD = os.environ.get("MPMD") or os.path.join(REPO, "build", "server", "service", "mpmd")
MPMCTL = os.environ.get("MPMCTL") or os.path.join(REPO, "build", "client", "cli", "mpmctl")
MESH_DIR = os.environ.get("MPM_MESH_DIR") or os.path.join(REPO, "..", "shared", "meshes")
EXAMPLES = os.path.join(REPO, "client", "python", "examples")


def free_port():
    """A loopback port nobody listens on now (bind to port 0, read it, close)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Daemon:
    """An mpmd process on 127.0.0.1:<free port>; stop() sends SIGTERM (then SIGKILL)."""

    def __init__(self, *extra, log_dir=None, tls_ca=None):
        self.tls_ca = tls_ca  # the CA that verifies a TLS daemon (health checks while starting)
        if not os.access(MPMD, os.X_OK):
            pytest.skip("mpmd not built (%s); set MPMD" % MPMD)
        for _ in range(3):  # another process may take the port between probe and bind
            self.port = free_port()
            self.address = "127.0.0.1:%d" % self.port
            self.log = open(os.path.join(log_dir or "/tmp", "mpmd-%d.log" % self.port), "w+")
            env = dict(os.environ, OMP_WAIT_POLICY="passive")
            env.pop("MPM_MESH_PATH", None)
            # --admission-wait-ms: a refused scene is submit's error even on a loaded machine.
            # --require-session-metadata: every session-scoped call of the client must name its
            # session in x-mpm-session (for a balancer), or the daemon refuses it.
            self.proc = subprocess.Popen(
                [MPMD, "--listen", self.address, "--threads", "1", "--max-running", "2",
                 "--frame-memory", "256MiB", "--admission-wait-ms", "20000",
                 "--require-session-metadata", "--log-level", "warning", *extra],
                stdout=self.log, stderr=subprocess.STDOUT, env=env)
            if self._wait_ready():
                return
            self.stop()
        raise RuntimeError("mpmd did not start: " + self.output())

    def _wait_ready(self, seconds=20):
        deadline = time.monotonic() + seconds
        # First the port (a channel that failed to connect would back off for a second or more).
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                return False
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
                break
            except OSError:
                time.sleep(0.02)
        with mpm_client.Client(self.address, token="", timeout=1, tls_ca=self.tls_ca) as c:
            while time.monotonic() < deadline:
                if self.proc.poll() is not None:
                    return False
                try:
                    if c.health() == "SERVING":
                        return True
                except mpm_client.MpmError:
                    time.sleep(0.05)
        return False

    def output(self):
        self.log.flush()
        self.log.seek(0)
        return self.log.read()

    def stop(self):
        terminate(self.proc)
        self.log.close()


def terminate(proc, seconds=15):
    """SIGTERM to a running process, SIGKILL if it has not exited within `seconds`."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(seconds)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.fixture(scope="session")
def daemon(tmp_path_factory):
    d = Daemon(log_dir=str(tmp_path_factory.mktemp("mpmd")))
    yield d
    d.stop()


@pytest.fixture
def client(daemon):
    with mpm_client.Client(daemon.address, token="", timeout=30) as c:
        yield c


def box(name="box", material="fluid", size=0.25, at=(0.5, 0.4, 0.5), velocity=(0, 0, 0), ppc=None):
    obj = {"name": name, "material": material,
           "box": {"size": {"x": size, "y": size, "z": size}},
           "transform": {"translation": dict(zip("xyz", at))},
           "velocity": dict(zip("xyz", velocity))}
    if ppc:
        obj["sampling"] = {"particles_per_cell": ppc}
    return obj


def small_scene(frames=6, resolution=24, objects=None, meshing=True,
                attributes=("VELOCITY", "MATERIAL", "OBJECT"), name="test", fixed_dt=False):
    """A dict scene: a 1 m domain of resolution^3 cells, boxes of particles, `frames` frames."""
    scene = {
        "name": name,
        "domain": {"extent": {"x": 1, "y": 1, "z": 1}, "resolution": resolution},
        "time": {"frames": frames, **({"fixed": {"dt": 1e-4}} if fixed_dt else {"cfl": {}})},
        "objects": objects or [box("fluid_box", "fluid", at=(0.35, 0.4, 0.5)),
                               box("jelly", "elastic", size=0.2, at=(0.7, 0.5, 0.5), velocity=(0, -1, 0))],
        "output": {"attributes": list(attributes), "meshing": meshing},
    }
    if meshing:
        scene["output"]["mesh_resolution"] = 32
    return scene


def long_scene(frames=5000):
    """A scene that runs for many seconds (fixed dt 1e-4: 84 substeps a frame), to pause or cancel."""
    return small_scene(frames=frames, meshing=False, attributes=(), fixed_dt=True, name="long")


def run_mpmctl(*args, timeout=60):
    if not os.access(MPMCTL, os.X_OK):
        pytest.skip("mpmctl not built (%s); set MPMCTL" % MPMCTL)
    return subprocess.run([MPMCTL, *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="session")
def completed(daemon):
    """One completed session of small_scene() (meshing, all attributes) shared by read-only tests."""
    with mpm_client.Client(daemon.address, token="", timeout=30) as c:
        s = c.submit(small_scene(frames=6))
        assert s.wait(timeout=60) == "COMPLETED", s.error
        yield s.id
