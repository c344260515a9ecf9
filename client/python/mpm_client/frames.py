"""Frames: assembled from StreamFrames' chunks, checked, and unpacked into numpy arrays.

A frame travels as a FrameHeader, data chunks of at most 1 MiB and a FrameEnd with the CRC-32
(zlib) of all its data bytes (proto/mpm/v1/simulation.proto). FrameAssembler collects one
frame's bytes into one buffer, checks sizes and the CRC-32 (DataLoss on a mismatch) and
returns a Frame whose arrays are numpy views of that buffer (numpy.frombuffer, no copy and no
per-element loop): row p of every particle array is the same particle in every frame.
"""

import zlib

import numpy as np

from . import errors, export
from ._stubs import simulation_pb2
from .mesh import Mesh

_Section = simulation_pb2.Section
_DTYPES = {_Section.FLOAT32: np.dtype("<f4"), _Section.UINT16: np.dtype("<u2"),
           _Section.UINT32: np.dtype("<u4")}


class Frame:
    """One frame of a session.

    index: frame number (0 = the initial state). time: sim seconds.
    positions: (N, 3) float32, scene units (m); None when particles were not requested.
    velocities: (N, 3) float32 (m/s), material: (N,) uint16 (index into the scene's material
    table), object: (N,) uint16 (index into object_names / Session.objects); each None when not
    requested or not stored by the session.
    meshes: {object name: Mesh}, empty when meshes were not requested.
    colliders: {collider name: Mesh}, the surface of each collider with output_mesh at the
    frame's time (world coordinates, m), in scene order; empty when not requested.
    object_names, object_materials: the session's objects and their material names, in
    object-id order; collider_names: the colliders in `colliders`, in order. header: the raw
    mpm.v1.FrameHeader.
    """

    __slots__ = ("index", "time", "particle_count", "positions", "velocities", "material",
                 "object", "meshes", "colliders", "object_names", "object_materials",
                 "collider_names", "header")

    def __init__(self, index=0, time=0.0):
        self.index = index
        self.time = time
        self.particle_count = 0
        self.positions = None
        self.velocities = None
        self.material = None
        self.object = None
        self.meshes = {}
        self.colliders = {}
        self.object_names = []
        self.object_materials = []
        self.collider_names = []
        self.header = None

    def __repr__(self):
        return "Frame(index=%d, time=%g, particles=%d, meshes=%d, colliders=%d)" % (
            self.index, self.time, self.particle_count, len(self.meshes), len(self.colliders))

    def write_ply(self, path):
        """Writes the particles as binary PLY, byte for byte what mpmctl writes (export.py)."""
        export.write_ply(path, self)

    def write_obj(self, path, object_name):
        """Writes one object's mesh of this frame as OBJ (export.encode_obj)."""
        export.write_obj(path, self.meshes[object_name], object_name,
                         self._material_of(object_name))

    def _material_of(self, name):
        try:
            return self.object_materials[self.object_names.index(name)]
        except (ValueError, IndexError):
            return None


def _view(buffer, section):
    dtype = _DTYPES.get(section.dtype)
    if dtype is None:
        raise errors.DataLoss("frame section %s: unknown dtype %d" % (section.kind, section.dtype))
    count = section.count * max(section.components, 1)
    if count * dtype.itemsize != section.length:
        raise errors.DataLoss("frame section %s: %d bytes for %d x %d values"
                              % (_Section.Kind.Name(section.kind), section.length, section.count,
                                 section.components))
    array = np.frombuffer(buffer, dtype=dtype, count=count, offset=section.offset)
    if section.components > 1:
        array = array.reshape(section.count, section.components)
    return array


_MESH_KINDS = (_Section.MESH_VERTICES, _Section.MESH_NORMALS, _Section.MESH_TRIANGLES)
_COLLIDER_KINDS = (_Section.COLLIDER_VERTICES, _Section.COLLIDER_NORMALS,
                   _Section.COLLIDER_TRIANGLES)


def _add_mesh_section(header, buffer, s, kinds, names, meshes, what):
    """Section `s` of one of `kinds` (vertices, normals, triangles) into meshes[names[s.object]]."""
    if not 0 <= s.object < len(names):
        raise errors.DataLoss("frame %d: %s section of unknown %s %d"
                              % (header.index, what, "object" if what == "mesh" else what, s.object))
    mesh = meshes.setdefault(names[s.object], Mesh())
    array = _view(buffer, s)
    if s.components <= 1:  # an empty section may say 0 components
        array = array.reshape(-1, 3)
    if s.kind == kinds[0]:
        mesh.vertices = array
    elif s.kind == kinds[1]:
        mesh.normals = array
    else:
        mesh.faces = array


def decode_frame(header, buffer):
    """Unpacks a verified frame's bytes (`buffer`, bytes or bytearray) into a Frame.

    UINT16 positions are dequantised as the C++ client does: float32(q * quantization_scale).
    """
    frame = Frame(header.index, header.time)
    frame.header = header
    frame.particle_count = header.particle_count
    frame.object_names = list(header.object_names)
    frame.object_materials = list(header.object_materials)
    frame.collider_names = list(header.collider_names)
    names = frame.object_names
    for s in header.sections:
        if s.offset + s.length > len(buffer):
            raise errors.DataLoss("frame %d: section past the data" % header.index)
        if s.kind == _Section.POSITIONS:
            q = _view(buffer, s)
            if s.dtype == _Section.UINT16:
                scale = np.array([header.quantization_scale.x, header.quantization_scale.y,
                                  header.quantization_scale.z])
                q = (q * scale).astype(np.float32)
            frame.positions = q
        elif s.kind == _Section.VELOCITIES:
            frame.velocities = _view(buffer, s)
        elif s.kind == _Section.MATERIAL:
            frame.material = _view(buffer, s)
        elif s.kind == _Section.OBJECT:
            frame.object = _view(buffer, s)
        elif s.kind in _MESH_KINDS:
            _add_mesh_section(header, buffer, s, _MESH_KINDS, names, frame.meshes, "mesh")
        elif s.kind in _COLLIDER_KINDS:
            _add_mesh_section(header, buffer, s, _COLLIDER_KINDS, frame.collider_names,
                              frame.colliders, "collider")
        # other kinds: a newer daemon's section, skipped
    return frame


class FrameAssembler:
    """Feeds FrameChunk messages; add() returns a Frame when one is complete and verified."""

    def __init__(self):
        self._header = None
        self._buffer = None
        self._filled = 0

    @property
    def in_frame(self):
        """True between a header and its end (a frame cut short by a broken stream)."""
        return self._header is not None

    def add(self, chunk):
        kind = chunk.WhichOneof("chunk")
        if kind == "header":
            if self._header is not None:
                raise errors.Internal("frame header before the previous frame's end")
            self._header = chunk.header
            self._buffer = bytearray(chunk.header.total_bytes)
            self._filled = 0
            return None
        if kind == "data":
            if self._header is None:
                raise errors.Internal("frame data before a header")
            data = chunk.data
            end = self._filled + len(data)
            if end > len(self._buffer):
                raise errors.DataLoss("frame %d: more data than announced" % self._header.index)
            self._buffer[self._filled:end] = data
            self._filled = end
            return None
        if kind == "end":
            if self._header is None:
                raise errors.Internal("frame end before a header")
            header, buffer, filled = self._header, self._buffer, self._filled
            self._header = self._buffer = None
            end = chunk.end
            if filled != end.total_bytes or filled != header.total_bytes:
                raise errors.DataLoss("frame %d: got %d bytes of %d"
                                      % (header.index, filled, end.total_bytes))
            crc = zlib.crc32(buffer) & 0xFFFFFFFF
            if crc != end.crc32:
                raise errors.DataLoss("frame %d: CRC-32 mismatch (computed %08x, FrameEnd says %08x)"
                                      % (header.index, crc, end.crc32))
            return decode_frame(header, buffer)
        raise errors.Internal("empty frame chunk")
