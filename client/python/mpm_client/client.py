"""Client (a channel to mpmd) and Session (one simulation on it).

    with Client("localhost:50051") as client:
        session = client.submit("scenes/default.json")
        for frame in session.frames():
            print(frame.index, frame.positions.mean(axis=0))

Every failed call raises an MpmError subclass (errors.py) with the gRPC code and details.

Every session-scoped call carries its session's id as request metadata (SESSION_METADATA,
"x-mpm-session"), so that a balancer in front of several daemons routes it to the session's
node; CreateSession, ListSessions and health checks carry none.
"""

import datetime
import enum
import os
import time as _time

import grpc

from . import errors
from ._stubs import health_pb2, scene_pb2, simulation_pb2, simulation_pb2_grpc
from .frames import FrameAssembler, decode_frame
from .scene import check_enums, load_scene

_pb = simulation_pb2

# Request metadata of the protocol (server/channel/metadata.h): the session of a session-scoped
# call, and ListSessions' "this daemon's own sessions only".
SESSION_METADATA = "x-mpm-session"
LOCAL_METADATA = "x-mpm-local"


class SessionState(str, enum.Enum):
    """A session's state; compares equal to its name ("RUNNING")."""

    UNSPECIFIED = "SESSION_STATE_UNSPECIFIED"
    QUEUED = "QUEUED"
    BUILDING = "BUILDING"
    RUNNING = "RUNNING"
    PAUSED = "PAUSED"
    COMPLETED = "COMPLETED"
    FAILED = "FAILED"
    CANCELLED = "CANCELLED"

    def __str__(self):
        return self.value

    @property
    def finished(self):
        """COMPLETED, FAILED or CANCELLED: no more frames will come."""
        return self in (SessionState.COMPLETED, SessionState.FAILED, SessionState.CANCELLED)

    @classmethod
    def from_proto(cls, value):
        try:
            return cls(_pb.SessionState.Name(value))
        except ValueError:
            return cls.UNSPECIFIED


class Progress:
    """frames_done (frame 0 included) of frames_total, sim_time (s), substeps,
    substeps_per_second, eta_seconds (while running; 0 otherwise)."""

    __slots__ = ("frames_done", "frames_total", "sim_time", "substeps", "substeps_per_second",
                 "eta_seconds")

    def __init__(self, p):
        self.frames_done = p.frames_done
        self.frames_total = p.frames_total
        self.sim_time = p.sim_time
        self.substeps = p.substeps
        self.substeps_per_second = p.substeps_per_second
        self.eta_seconds = p.eta_seconds

    @property
    def fraction(self):
        """frames_done / frames_total in [0, 1]."""
        return self.frames_done / self.frames_total if self.frames_total else 0.0

    def __repr__(self):
        return "Progress(%d/%d frames, t=%gs)" % (self.frames_done, self.frames_total, self.sim_time)


class ObjectInfo:
    """A session's object: name, material (name), material_model ("fluid", ...), particles."""

    __slots__ = ("name", "material", "material_model", "particles")

    def __init__(self, o):
        self.name, self.material = o.name, o.material
        self.material_model, self.particles = o.material_model, o.particles

    def __repr__(self):
        return "ObjectInfo(%r, %r, %d particles)" % (self.name, self.material, self.particles)


class Event:
    """One WatchSession event: kind ("SNAPSHOT", "STATE_CHANGED", "PROGRESS"), state,
    progress, time (datetime, UTC) and info (the raw mpm.v1.Session)."""

    __slots__ = ("kind", "state", "progress", "time", "info")

    def __init__(self, event):
        self.kind = _pb.SessionEvent.Kind.Name(event.kind)
        self.info = event.session
        self.state = SessionState.from_proto(event.session.state)
        self.progress = Progress(event.session.progress)
        self.time = _timestamp(event.time) if event.HasField("time") else None

    def __repr__(self):
        return "Event(%s, %s, %r)" % (self.kind, self.state, self.progress)


def _timestamp(ts):
    return datetime.datetime.fromtimestamp(ts.seconds + ts.nanos * 1e-9, datetime.timezone.utc)


def _read(path_or_bytes):
    if path_or_bytes is None or isinstance(path_or_bytes, bytes):
        return path_or_bytes
    with open(path_or_bytes, "rb") as f:
        return f.read()


_ATTRIBUTES = {"VELOCITY": scene_pb2.Output.VELOCITY, "MATERIAL": scene_pb2.Output.MATERIAL,
               "OBJECT": scene_pb2.Output.OBJECT}


def _attribute(a):
    if isinstance(a, int):
        return a
    try:
        return _ATTRIBUTES[str(a).upper()]
    except KeyError:
        raise errors.InvalidArgument("attributes: %r is not one of VELOCITY, MATERIAL, OBJECT" % (a,)) from None


def _encoding(e):
    if isinstance(e, int):
        return e
    try:
        return {"FLOAT32": _pb.FLOAT32, "UINT16": _pb.UINT16}[str(e).upper()]
    except KeyError:
        raise errors.InvalidArgument("position_encoding: %r is not FLOAT32 or UINT16" % (e,)) from None


class SessionList(list):
    """Client.sessions()'s answer: a list of Session, plus unreachable_nodes (node ids whose
    daemons did not answer the one asked; empty unless it has peers)."""

    def __init__(self, sessions=()):
        super().__init__(sessions)
        self.unreachable_nodes = []


class Client:
    """A connection to mpmd.

    address: "host:port". token: bearer token (default $MPM_TOKEN; none if unset).
    tls_ca: CA certificate (PEM path or bytes) to verify the daemon: enables TLS;
    tls_cert / tls_key: client certificate and key for mutual TLS.
    timeout: seconds per unary call (None: no deadline); streams have none.
    channel_options: extra grpc channel options, e.g. [("grpc.initial_reconnect_backoff_ms", 100)].
    Use as a context manager, or call close().
    """

    def __init__(self, address="localhost:50051", token=None, tls_ca=None, timeout=None,
                 tls_cert=None, tls_key=None, channel_options=None):
        self.address = address
        self.token = token if token is not None else os.environ.get("MPM_TOKEN") or None
        self.timeout = timeout
        options = [("grpc.max_receive_message_length", -1), ("grpc.max_send_message_length", -1)]
        options += list(channel_options or [])
        if tls_ca is not None or tls_cert is not None:
            if (tls_cert is None) != (tls_key is None):
                raise ValueError("tls_cert and tls_key: give both or neither")
            creds = grpc.ssl_channel_credentials(_read(tls_ca), _read(tls_key), _read(tls_cert))
            self._channel = grpc.secure_channel(address, creds, options=options)
        else:
            self._channel = grpc.insecure_channel(address, options=options)
        self._stub = simulation_pb2_grpc.SimulationStub(self._channel)
        self._metadata = [("authorization", "Bearer " + self.token)] if self.token else []

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __repr__(self):
        return "Client(%r)" % self.address

    def _metadata_for(self, session_id):
        """The token, plus x-mpm-session for a call about `session_id` (None: no session). An id
        that is not printable ASCII cannot be a metadata value: the daemon answers NotFound."""
        if session_id is None or not all(" " <= c <= "~" for c in session_id):
            return self._metadata
        return self._metadata + [(SESSION_METADATA, session_id)]

    # One unary call; gRPC errors become MpmError subclasses. session_id: the session a
    # session-scoped call is about.
    def _call(self, method, request, timeout=None, session_id=None):
        try:
            return getattr(self._stub, method)(request, timeout=timeout or self.timeout,
                                               metadata=self._metadata_for(session_id))
        except grpc.RpcError as e:
            raise errors.from_rpc_error(e) from None

    def _stream(self, method, request, timeout=None, session_id=None):
        return getattr(self._stub, method)(request, timeout=timeout,
                                           metadata=self._metadata_for(session_id))

    def submit(self, scene, start_paused=False, labels=None, mesh_path=None, scene_dir=None):
        """Creates a session running `scene`: a path to a JSON file, a JSON string, a dict or an
        mpm.v1.Scene. Mesh files it references are read here and embedded (scene.py).

        start_paused: create it PAUSED. labels: {key: value} for sessions(labels=...).
        mesh_path: extra folders for relative mesh paths. Returns the Session.
        An enum value outside its enum raises InvalidArgument (a ValueError) before anything
        is sent (scene.check_enums), as `mpmctl submit` refuses it.
        """
        request = _pb.CreateSessionRequest(scene=load_scene(scene, mesh_path, scene_dir),
                                           start_paused=start_paused, labels=labels or {})
        check_enums(request.scene)
        return Session(self, self._call("CreateSession", request))

    def session(self, session_id):
        """The session of this id (NotFound if unknown or another client's)."""
        return Session(self, self._call("GetSession", _pb.GetSessionRequest(session_id=session_id),
                                        session_id=session_id))

    def sessions(self, states=None, labels=None):
        """This client's sessions, newest first; states: names ("RUNNING") to filter on.

        Returns a SessionList (a list of Session). Through a daemon with peers (mpmd --peers)
        it holds the client's sessions on every node, and its unreachable_nodes names the
        nodes that did not answer (their sessions are missing)."""
        request = _pb.ListSessionsRequest(
            states=[_pb.SessionState.Value(str(s)) for s in (states or [])], labels=labels or {},
            page_size=1000)
        out = SessionList()
        while True:
            response = self._call("ListSessions", request)
            out += [Session(self, s) for s in response.sessions]
            out.unreachable_nodes += [n for n in response.unreachable_nodes
                                      if n not in out.unreachable_nodes]
            if not response.next_page_token:
                return out
            request.page_token = response.next_page_token

    def health(self, service=""):
        """The daemon's grpc.health.v1 status name, e.g. "SERVING"."""
        if health_pb2 is None:
            raise errors.Unimplemented("grpc.health.v1 stubs were not generated")
        check = self._channel.unary_unary(
            "/grpc.health.v1.Health/Check",
            request_serializer=health_pb2.HealthCheckRequest.SerializeToString,
            response_deserializer=health_pb2.HealthCheckResponse.FromString)
        try:
            response = check(health_pb2.HealthCheckRequest(service=service),
                             timeout=self.timeout, metadata=self._metadata)
        except grpc.RpcError as e:
            raise errors.from_rpc_error(e) from None
        return health_pb2.HealthCheckResponse.ServingStatus.Name(response.status)


class Session:
    """One session on the daemon, as last seen (refresh() asks again).

    id, state (SessionState, compares equal to "RUNNING" etc.), progress (Progress), error,
    owner, labels, scene_name, particle_count, objects ([ObjectInfo], object-id order),
    attributes (names of the stored particle attributes, e.g. ["VELOCITY", "OBJECT"]),
    meshing, frame_duration (s), domain_extent ((x, y, z)), oldest_frame / newest_frame
    (frames readable now; -1 when none), create_time / start_time / end_time (datetime or
    None), info (the raw mpm.v1.Session).
    """

    def __init__(self, client, info):
        self._client = client
        self.info = info

    def __repr__(self):
        return "Session(%s, %s, %r)" % (self.id, self.state, self.progress)

    # The fields of the last mpm.v1.Session seen.
    id = property(lambda self: self.info.id)
    state = property(lambda self: SessionState.from_proto(self.info.state))
    progress = property(lambda self: Progress(self.info.progress))
    error = property(lambda self: self.info.error)
    warnings = property(lambda self: list(self.info.warnings))  # complete once past BUILDING
    owner = property(lambda self: self.info.owner)
    labels = property(lambda self: dict(self.info.labels))
    scene_name = property(lambda self: self.info.scene_name)
    particle_count = property(lambda self: self.info.particle_count)
    objects = property(lambda self: [ObjectInfo(o) for o in self.info.objects])
    object_names = property(lambda self: [o.name for o in self.info.objects])
    # Colliders in scene order: mpm.v1.ColliderInfo (name, shape, output_mesh).
    colliders = property(lambda self: list(self.info.colliders))
    meshing = property(lambda self: self.info.meshing)
    frame_duration = property(lambda self: self.info.frame_duration)
    oldest_frame = property(lambda self: self.info.oldest_frame)
    newest_frame = property(lambda self: self.info.newest_frame)
    domain_extent = property(lambda self: (self.info.domain_extent.x, self.info.domain_extent.y,
                                           self.info.domain_extent.z))

    @property
    def attributes(self):
        return [scene_pb2.Output.Attribute.Name(a) for a in self.info.attributes]

    @property
    def done(self):
        """True once COMPLETED, FAILED or CANCELLED (as last seen)."""
        return self.state.finished

    def _time(self, field):
        return _timestamp(getattr(self.info, field)) if self.info.HasField(field) else None

    create_time = property(lambda self: self._time("create_time"))
    start_time = property(lambda self: self._time("start_time"))
    end_time = property(lambda self: self._time("end_time"))

    def refresh(self):
        """Asks the daemon for the session's current state; returns self."""
        self.info = self._client._call("GetSession", _pb.GetSessionRequest(session_id=self.id),
                                       session_id=self.id)
        return self

    def _control(self, method):
        self.info = self._client._call(method, _pb.SessionRequest(session_id=self.id),
                                       session_id=self.id)
        return self

    def pause(self):
        """QUEUED, BUILDING or RUNNING -> PAUSED (FailedPrecondition once finished); returns self."""
        return self._control("PauseSession")

    def resume(self):
        """PAUSED -> QUEUED (then BUILDING or RUNNING as a run slot frees); returns self."""
        return self._control("ResumeSession")

    def cancel(self):
        """Stops the session (frames stay readable); FailedPrecondition once finished."""
        return self._control("CancelSession")

    def delete(self):
        """Cancels the session if needed and frees its frames; later calls raise NotFound."""
        self._client._call("DeleteSession", _pb.SessionRequest(session_id=self.id),
                           session_id=self.id)

    def watch(self, timeout=None):
        """Iterates over the session's events (Event): a SNAPSHOT first, then one per state
        change and per frame (PROGRESS; frames produced while an event was on its way come in
        one), until the session finishes: the last frame's PROGRESS, then STATE_CHANGED to the
        end state. Each event updates this Session.
        timeout: seconds for the whole stream (DeadlineExceeded, also a TimeoutError, after)."""
        call = self._client._stream("WatchSession", _pb.WatchSessionRequest(session_id=self.id),
                                    timeout=timeout, session_id=self.id)
        try:
            for event in call:
                self.info = event.session
                yield Event(event)
        except grpc.RpcError as e:
            raise errors.from_rpc_error(e) from None
        finally:
            call.cancel()

    def wait(self, timeout=None, retries=5):
        """Blocks until the session is finished; returns its final state.

        timeout: seconds (None: no limit); past it raises DeadlineExceeded (a TimeoutError).
        A watch stream cut with UNAVAILABLE is reopened (at most `retries` times in a row).
        """
        deadline = None if timeout is None else _time.monotonic() + timeout
        attempts = 0
        while True:
            remaining = None if deadline is None else deadline - _time.monotonic()
            if remaining is not None and remaining <= 0:
                raise errors.DeadlineExceeded("session %s still %s after %gs" % (self.id, self.state, timeout))
            events = self.watch(timeout=remaining)
            try:
                for event in events:
                    attempts = 0
                    if event.state.finished:
                        return event.state
            except errors.DeadlineExceeded:
                raise errors.DeadlineExceeded("session %s still %s after %gs"
                                              % (self.id, self.state, timeout)) from None
            except errors.Unavailable:
                attempts += 1
                if attempts > retries:
                    raise
                _time.sleep(min(0.25 * 2 ** attempts, 4.0))
                continue
            finally:
                events.close()
            # The stream ended without a finished state (e.g. deleted): ask once more.
            self.refresh()
            if self.done:
                return self.state

    def _content(self, particles, meshes, attributes, position_encoding, colliders=False):
        if attributes is None:
            attributes = self.attributes if particles else []
        return _pb.FrameContent(particles=particles, meshes=meshes, colliders=colliders,
                                attributes=[_attribute(a) for a in attributes],
                                position_encoding=_encoding(position_encoding))

    def frames(self, from_frame=0, to_frame=None, stride=1, particles=True, meshes=False,
               attributes=None, position_encoding="FLOAT32", retries=5, backoff=0.25,
               colliders=False):
        """Iterates over frames (Frame) from_frame, from_frame + stride, ... up to to_frame
        (inclusive; None: to the session's end, following live frames while it runs).

        particles: positions plus `attributes` (names; default: every attribute the session
        stores, Session.attributes). meshes: each object's surface (sessions with meshing).
        colliders: each shown collider's surface (Frame.colliders; none is no error).
        position_encoding: "FLOAT32" or "UINT16" (dequantised to float32 here).
        Each frame's CRC-32 is checked (DataLoss on a mismatch). A stream cut with UNAVAILABLE
        is reopened from the next frame not yet yielded, at most `retries` times in a row,
        waiting backoff, 2 backoff, 4 backoff ... (at most 4 s) between tries, so every frame
        is yielded exactly once.
        """
        stride = max(int(stride), 1)
        content = self._content(particles, meshes, attributes, position_encoding, colliders)
        last = self.info.progress.frames_total - 1 if self.info.progress.frames_total else None
        if to_frame is not None:
            last = to_frame if last is None else min(last, to_frame)
        next_frame = from_frame
        attempts = 0
        while True:
            request = _pb.StreamFramesRequest(session_id=self.id, from_frame=next_frame,
                                              stride=stride, content=content)
            if to_frame is not None:
                request.to_frame = to_frame
            call = self._client._stream("StreamFrames", request, session_id=self.id)
            assembler = FrameAssembler()
            try:
                for chunk in call:
                    frame = assembler.add(chunk)
                    if frame is None or frame.index < next_frame:
                        continue
                    next_frame = frame.index + stride
                    attempts = 0
                    yield frame
                return
            except grpc.RpcError as e:
                error = errors.from_rpc_error(e)
            finally:
                call.cancel()
            if not isinstance(error, errors.Unavailable) or attempts >= retries:
                raise error
            if last is not None and next_frame > last:
                return  # everything was yielded; only the stream's end was lost
            attempts += 1
            _time.sleep(min(backoff * 2 ** (attempts - 1), 4.0))

    def frame(self, index, particles=True, meshes=False, attributes=None,
              position_encoding="FLOAT32", colliders=False):
        """One frame in one message (GetFrame); ResourceExhausted when it is too large for one
        message (then use frames()). Checked like frames()."""
        import zlib
        response = self._client._call("GetFrame", _pb.GetFrameRequest(
            session_id=self.id, frame=index,
            content=self._content(particles, meshes, attributes, position_encoding, colliders)),
            session_id=self.id)
        crc = zlib.crc32(response.data) & 0xFFFFFFFF
        if crc != response.crc32 or len(response.data) != response.header.total_bytes:
            raise errors.DataLoss("frame %d: CRC-32 or size mismatch" % index)
        return decode_frame(response.header, response.data)
