"""Exceptions: one class per gRPC status code, all derived from MpmError.

Every error the client raises for a failed call is an MpmError carrying the call's gRPC code
(`.code`, a grpc.StatusCode) and the daemon's message (`.details`): e.g. a bad scene raises
InvalidArgument whose details list every problem with its field path
("domain.resolution: 4 is below 8"). Errors found on this side use the same classes: a scene
file that does not parse is InvalidArgument, a mesh file that is not found NotFound, a frame
whose CRC-32 does not match DataLoss.
"""

import grpc


class MpmError(Exception):
    """A failed call: `.code` (grpc.StatusCode) and `.details` (the message, a str)."""

    code = grpc.StatusCode.UNKNOWN

    def __init__(self, details="", code=None):
        if code is not None:
            self.code = code
        self.details = details
        super().__init__(details)

    def __str__(self):
        return "%s: %s" % (self.code.name, self.details)


class Cancelled(MpmError):
    code = grpc.StatusCode.CANCELLED


class Unknown(MpmError):
    code = grpc.StatusCode.UNKNOWN


class InvalidArgument(MpmError, ValueError):
    """A bad request or scene; details name each bad field. Also a ValueError."""
    code = grpc.StatusCode.INVALID_ARGUMENT


class DeadlineExceeded(MpmError, TimeoutError):
    """A call's deadline passed (or Session.wait's timeout); also a TimeoutError."""
    code = grpc.StatusCode.DEADLINE_EXCEEDED


class NotFound(MpmError):
    """Unknown session (or one of another client), or a mesh file not found."""
    code = grpc.StatusCode.NOT_FOUND


class AlreadyExists(MpmError):
    code = grpc.StatusCode.ALREADY_EXISTS


class PermissionDenied(MpmError):
    code = grpc.StatusCode.PERMISSION_DENIED


class ResourceExhausted(MpmError):
    """A daemon limit (sessions, particles, message size)."""
    code = grpc.StatusCode.RESOURCE_EXHAUSTED


class FailedPrecondition(MpmError):
    """The session's state does not allow it (e.g. pausing a finished session)."""
    code = grpc.StatusCode.FAILED_PRECONDITION


class Aborted(MpmError):
    code = grpc.StatusCode.ABORTED


class OutOfRange(MpmError):
    """A frame no longer kept by the daemon, or past the session's end."""
    code = grpc.StatusCode.OUT_OF_RANGE


class Unimplemented(MpmError):
    code = grpc.StatusCode.UNIMPLEMENTED


class Internal(MpmError):
    code = grpc.StatusCode.INTERNAL


class Unavailable(MpmError):
    """The daemon cannot be reached or is shutting down."""
    code = grpc.StatusCode.UNAVAILABLE


class DataLoss(MpmError):
    """A frame arrived damaged (size or CRC-32 mismatch)."""
    code = grpc.StatusCode.DATA_LOSS


class Unauthenticated(MpmError):
    """No token, or one the daemon does not know."""
    code = grpc.StatusCode.UNAUTHENTICATED


_BY_CODE = {cls.code: cls for cls in (
    Cancelled, Unknown, InvalidArgument, DeadlineExceeded, NotFound, AlreadyExists,
    PermissionDenied, ResourceExhausted, FailedPrecondition, Aborted, OutOfRange, Unimplemented,
    Internal, Unavailable, DataLoss, Unauthenticated)}


def error_for(code, details):
    """The MpmError subclass instance for a grpc.StatusCode."""
    cls = _BY_CODE.get(code, MpmError)
    return cls(details, code=code)


def from_rpc_error(error):
    """Converts a grpc.RpcError (a failed call) into the matching MpmError."""
    try:
        code, details = error.code(), error.details()
    except Exception:  # an RpcError without a status (should not happen with real calls)
        code, details = grpc.StatusCode.UNKNOWN, str(error)
    return error_for(code, details or "")
