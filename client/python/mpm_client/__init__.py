"""mpm_client: the Python client of mpmd (gRPC service mpm.v1.Simulation).

    from mpm_client import Client
    with Client("localhost:50051") as client:
        session = client.submit("scenes/default.json")       # path, JSON string or dict
        for frame in session.frames():                       # Frame: numpy arrays
            print(frame.index, frame.positions.shape)
        session.wait()

The generated stubs are found through $MPM_CLIENT_STUBS or beside the package (_stubs.py).
"""

from .errors import (MpmError, Cancelled, Unknown, InvalidArgument, DeadlineExceeded, NotFound,
                     AlreadyExists, PermissionDenied, ResourceExhausted, FailedPrecondition, Aborted,
                     OutOfRange, Unimplemented, Internal, Unavailable, DataLoss, Unauthenticated)
from .client import Client, Session, SessionList, SessionState, Progress, ObjectInfo, Event
from .frames import Frame
from .mesh import Mesh
from .scene import check_enums, load_scene, resolve_mesh_path
from .export import (write_ply, read_ply, encode_ply, write_obj, read_obj, encode_obj,
                     frame_file_name, particles_file_name)
from ._stubs import scene_pb2, simulation_pb2
from ._version import __version__

__all__ = [
    "Client", "Session", "SessionList", "SessionState", "Progress", "ObjectInfo", "Event",
    "Frame", "Mesh",
    "check_enums", "load_scene", "resolve_mesh_path", "write_ply", "read_ply", "encode_ply",
    "write_obj", "read_obj", "encode_obj", "frame_file_name", "particles_file_name", "scene_pb2",
    "simulation_pb2", "MpmError", "Cancelled", "Unknown", "InvalidArgument", "DeadlineExceeded",
    "NotFound", "AlreadyExists", "PermissionDenied", "ResourceExhausted", "FailedPrecondition",
    "Aborted", "OutOfRange", "Unimplemented", "Internal", "Unavailable", "DataLoss",
    "Unauthenticated",
]
