"""Finds and imports the generated gRPC stubs (built by client/python/CMakeLists.txt).

The stubs are generated at build time into <build>/client/python/mpm_client_stubs/, a folder
holding the top-level packages `mpm.v1` (scene_pb2, simulation_pb2, simulation_pb2_grpc) and
`grpc.health.v1` (health_pb2, health_pb2_grpc). The first of these folders that exists is used:

1. $MPM_CLIENT_STUBS;
2. `mpm_client_stubs` beside this package (what `cmake --install --component python` lays out);
3. <checkout>/build/client/python/mpm_client_stubs (a source checkout built into build/).

If `mpm.v1.simulation_pb2` is importable already (the stubs are on sys.path), it is used as is.
The folder is appended to sys.path; its `grpc/health` part is added to the installed grpc
package's __path__, so that the generated health_pb2_grpc's `from grpc.health.v1 import
health_pb2` works.
"""

import importlib
import os
import sys

_HERE = os.path.dirname(os.path.abspath(__file__))
_CANDIDATES = [
    os.environ.get("MPM_CLIENT_STUBS", ""),
    os.path.join(os.path.dirname(_HERE), "mpm_client_stubs"),
    os.path.join(_HERE, "..", "..", "..", "build", "client", "python", "mpm_client_stubs"),
]


def _stub_folder():
    for folder in _CANDIDATES:
        if folder and os.path.isfile(os.path.join(folder, "mpm", "v1", "simulation_pb2.py")):
            return os.path.abspath(folder)
    return None


def _import_stubs():
    import grpc  # noqa: F401  (the real grpc package, whose __path__ we extend)

    try:
        importlib.import_module("mpm.v1.simulation_pb2")
        found = True
    except ImportError:
        found = False
    folder = None
    if not found:
        folder = _stub_folder()
        if folder is None:
            tried = ", ".join(c for c in _CANDIDATES if c)
            raise ImportError(
                "mpm_client: generated stubs not found (looked for mpm/v1/simulation_pb2.py in "
                + tried + "); build them (ninja -C build mpm_client_stubs) and set "
                "MPM_CLIENT_STUBS=<build>/client/python/mpm_client_stubs")
        if folder not in sys.path:
            sys.path.append(folder)
    try:
        importlib.import_module("grpc.health.v1.health_pb2")
    except ImportError:
        folder = folder or _stub_folder()
        extra = os.path.join(folder, "grpc") if folder else None
        if extra and os.path.isdir(extra):
            grpc.__path__.append(extra)
    scene = importlib.import_module("mpm.v1.scene_pb2")
    sim = importlib.import_module("mpm.v1.simulation_pb2")
    sim_grpc = importlib.import_module("mpm.v1.simulation_pb2_grpc")
    try:
        health = importlib.import_module("grpc.health.v1.health_pb2")
        health_grpc = importlib.import_module("grpc.health.v1.health_pb2_grpc")
    except ImportError:
        health = health_grpc = None
    return scene, sim, sim_grpc, health, health_grpc


scene_pb2, simulation_pb2, simulation_pb2_grpc, health_pb2, health_pb2_grpc = _import_stubs()
