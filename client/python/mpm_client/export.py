"""Files: particle PLY exactly as mpmctl writes them, OBJ meshes, and mpmctl's file names.

write_ply writes the layout of server/export/particle_ply.h byte for byte:

    ply
    format binary_little_endian 1.0
    element vertex <N>
    property float x / y / z
    [property float vx / vy / vz]     when velocities are given
    [property ushort material]        when material ids are given
    [property ushort object]          when object ids are given
    end_header
    N packed little-endian records: x y z [vx vy vz] [material] [object]

so a frame fetched with the same attributes as `mpmctl frames` gives the same file.
read_ply reads these files back (numpy views of the body, no per-element loop).
"""

import os
import tempfile

import numpy as np

from . import errors
from .mesh import Mesh


def frame_number_width(frame_count):
    """Digits of a run's frame numbers: max(4, digits(frame_count - 1)) (export_names.h)."""
    largest = max(frame_count - 1, 0)
    return max(4, len(str(largest)))


def sanitize_file_component(name):
    """Bytes outside [A-Za-z0-9._-] become '_' (cut to 200 bytes); "object" for ""."""
    if not name:
        return "object"
    raw = name.encode("utf-8")[:200]
    keep = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-"
    return "".join(chr(b) if b in keep else "_" for b in raw)


def frame_file_name(frame, frame_count, obj, extension):
    """"frame_<frame zero-padded>_<object>.<extension>", e.g. frame_0042_bunny.obj."""
    width = frame_number_width(frame_count)
    sign = "-" if frame < 0 else ""
    name = "frame_%s%0*d_%s" % (sign, width, abs(frame), sanitize_file_component(obj))
    extension = extension[1:] if extension.startswith(".") else extension
    return name + ("." + sanitize_file_component(extension) if extension else "")


def particles_file_name(frame, frame_count):
    """"frame_<frame zero-padded>_particles.ply"."""
    return frame_file_name(frame, frame_count, "particles", "ply")


def _atomic_write(path, pieces):
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            for piece in pieces:
                f.write(piece)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def ply_header(count, velocities=False, material=False, obj=False):
    """The exact header text of a particle PLY of `count` particles (bytes)."""
    lines = ["ply", "format binary_little_endian 1.0", "element vertex %d" % count,
             "property float x", "property float y", "property float z"]
    if velocities:
        lines += ["property float vx", "property float vy", "property float vz"]
    if material:
        lines.append("property ushort material")
    if obj:
        lines.append("property ushort object")
    lines.append("end_header")
    return ("\n".join(lines) + "\n").encode("ascii")


def _record_dtype(velocities, material, obj):
    fields = [("position", "<f4", (3,))]
    if velocities:
        fields.append(("velocity", "<f4", (3,)))
    if material:
        fields.append(("material", "<u2"))
    if obj:
        fields.append(("object", "<u2"))
    return np.dtype(fields)  # packed: no padding between fields


def encode_ply(positions, velocities=None, material=None, object=None):  # noqa: A002
    """The particle PLY file's bytes (see the module docstring)."""
    positions = np.asarray(positions, dtype="<f4").reshape(-1, 3)
    n = len(positions)

    def check(name, array, shape):
        if array is None:
            return None
        array = np.asarray(array)
        if array.size != int(np.prod(shape)):
            raise errors.InvalidArgument("particle %s: %d values for %d particles"
                                         % (name, array.size, n))
        return array.reshape(shape)

    velocities = check("velocities", velocities, (n, 3))
    material = check("material ids", material, (n,))
    object = check("object ids", object, (n,))  # noqa: A001
    dtype = _record_dtype(velocities is not None, material is not None, object is not None)
    records = np.empty(n, dtype=dtype)
    records["position"] = positions
    if velocities is not None:
        records["velocity"] = velocities
    if material is not None:
        records["material"] = material
    if object is not None:
        records["object"] = object
    header = ply_header(n, velocities is not None, material is not None, object is not None)
    return header + records.tobytes()


def write_ply(path, frame=None, positions=None, velocities=None, material=None, object=None):  # noqa: A002
    """Writes a binary little-endian particle PLY atomically; byte for byte mpmctl's file.

    Give a Frame (its positions and whichever of velocities, material, object it holds) or
    the arrays: positions (N, 3), velocities (N, 3), material (N,), object (N,).
    """
    if frame is not None:
        if frame.positions is None:
            raise errors.InvalidArgument("frame %d has no particles (request particles=True)" % frame.index)
        positions, velocities = frame.positions, frame.velocities
        material, object = frame.material, frame.object  # noqa: A001
    if positions is None:
        raise TypeError("write_ply: give a frame or positions")
    _atomic_write(path, [encode_ply(positions, velocities, material, object)])


class PlyParticles:
    """A particle PLY read back: positions (N, 3) float32, velocities, material, object or None."""

    __slots__ = ("positions", "velocities", "material", "object")

    def __init__(self, positions, velocities, material, obj):
        self.positions, self.velocities, self.material, self.object = positions, velocities, material, obj


def read_ply(path):
    """Reads a particle PLY written by mpmctl or write_ply (comments allowed before end_header).

    Raises InvalidArgument for another layout, DataLoss when the size does not match.
    """
    with open(path, "rb") as f:
        data = f.read()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        raise errors.InvalidArgument("%s: not a particle PLY file" % path)
    header_bytes = end + len(b"end_header\n")
    lines = [l for l in data[:end].decode("ascii").split("\n") if l and not l.startswith("comment")]
    if lines[1] != "format binary_little_endian 1.0" or not lines[2].startswith("element vertex "):
        raise errors.InvalidArgument("%s: unsupported PLY header" % path)
    n = int(lines[2].split()[2])
    props = lines[3:]
    velocities = "property float vx" in props
    material = "property ushort material" in props
    obj = "property ushort object" in props
    if props != ply_header(n, velocities, material, obj).decode("ascii").split("\n")[3:-2]:
        raise errors.InvalidArgument("%s: unsupported properties %s" % (path, props))
    dtype = _record_dtype(velocities, material, obj)
    if len(data) - header_bytes != n * dtype.itemsize:
        raise errors.DataLoss("%s: %d body bytes for %d particles of %d bytes"
                              % (path, len(data) - header_bytes, n, dtype.itemsize))
    records = np.frombuffer(data, dtype=dtype, count=n, offset=header_bytes)
    return PlyParticles(records["position"],
                        records["velocity"] if velocities else None,
                        records["material"] if material else None,
                        records["object"] if obj else None)


def _clean_name(name, fallback):
    name = name or fallback
    out = "".join("_" if ord(c) <= 0x20 or ord(c) == 0x7F else c for c in name[:1000])
    return out or "object"


def encode_obj(mesh, object_name="object", material=None):
    """A mesh as Wavefront OBJ text (bytes) in the style of mpmctl's files (mesh_export.h).

    `v` and `vn` lines with 9 significant digits (they read back as the same float32), then
    `g <object>`, `usemtl <material>` and `f a//a b//b c//c` faces (1-based, counter-clockwise
    from outside). No .mtl file. Whitespace in names becomes '_'. The layout of mpmctl's writer
    (server/export/obj_writer.h) but not byte-identical to it: that one writes the shortest
    text of each float and leaves out vertices no triangle uses; the same mesh.
    """
    obj = _clean_name(object_name, "object")
    mat = _clean_name(material, obj)
    vertices = np.asarray(mesh.vertices, dtype=np.float32).reshape(-1, 3)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
    normals = mesh.normals
    if len(faces) == 0:
        return ("# mpm-service: object without a surface in this frame\ng %s\nusemtl %s\n"
                % (obj, mat)).encode("utf-8")
    if normals is None or len(normals) != len(vertices):
        normals = vertex_normals(vertices, faces)
    normals = np.asarray(normals, dtype=np.float32).reshape(-1, 3)
    out = ["# mpm-service mesh: %d vertices, %d triangles\n" % (len(vertices), len(faces))]
    # One formatting call per array (numpy's savetxt-like join), not a Python loop per value.
    out.append(_rows("v", vertices))
    out.append(_rows("vn", normals))
    out.append("g %s\nusemtl %s\n" % (obj, mat))
    f = faces + 1
    out.append("".join("f %d//%d %d//%d %d//%d\n" % (a, a, b, b, c, c) for a, b, c in f.tolist()))
    return "".join(out).encode("utf-8")


def _rows(tag, array):
    if len(array) == 0:
        return ""
    fmt = tag + " %.9g %.9g %.9g\n"
    return "".join(fmt % tuple(row) for row in array.astype(np.float64).tolist())


def vertex_normals(vertices, faces):
    """Area-weighted unit vertex normals (+z where undefined), float32 (V, 3)."""
    v = np.asarray(vertices, dtype=np.float32)
    f = np.asarray(faces, dtype=np.int64)
    n = np.zeros_like(v)
    if len(f):
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        cross = np.cross(b - a, c - a)
        for k in range(3):
            np.add.at(n, f[:, k], cross)
    length = np.linalg.norm(n, axis=1)
    ok = (length > 0) & np.isfinite(length)
    n[ok] /= length[ok, None]
    n[~ok] = (0, 0, 1)
    return n


def write_obj(path, mesh, object_name="object", material=None):
    """Writes encode_obj(mesh, object_name, material) to `path` atomically."""
    _atomic_write(path, [encode_obj(mesh, object_name, material)])


def read_obj(path):
    """Reads an OBJ's `v`, `vn` and triangle `f` lines into a Mesh (for tests and tools)."""
    vs, ns, fs = [], [], []
    with open(path, "r", encoding="utf-8") as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vs.append([float(x) for x in parts[1:4]])
            elif parts[0] == "vn":
                ns.append([float(x) for x in parts[1:4]])
            elif parts[0] == "f":
                fs.append([int(p.split("/")[0]) - 1 for p in parts[1:4]])
    return Mesh(np.array(vs, np.float32).reshape(-1, 3), np.array(fs, np.uint32).reshape(-1, 3),
                np.array(ns, np.float32).reshape(-1, 3))
