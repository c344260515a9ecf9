"""gRPC errors arrive as MpmError subclasses carrying the code and the daemon's details."""

import grpc
import pytest

import mpm_client
from conftest import box, small_scene


def test_unknown_session_is_not_found(client):
    with pytest.raises(mpm_client.NotFound) as e:
        client.session("no-such-session")
    assert e.value.code == grpc.StatusCode.NOT_FOUND and "no-such-session" in e.value.details
    s = client.submit(small_scene(frames=1, meshing=False, attributes=()))
    s.delete()
    with pytest.raises(mpm_client.NotFound):
        list(s.frames())
    with pytest.raises(mpm_client.NotFound):
        s.resume()


def test_bad_scene_is_invalid_argument_naming_the_fields(client):
    scene = small_scene(objects=[box("a", "snowy")])
    scene["domain"]["resolution"] = 4
    with pytest.raises(mpm_client.InvalidArgument) as e:
        client.submit(scene)
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT
    assert "domain.resolution" in e.value.details
    assert "objects[0].material" in e.value.details and "snowy" in e.value.details


def test_control_of_a_finished_session_is_failed_precondition(client, completed):
    s = client.session(completed)
    for control in (s.pause, s.cancel):
        with pytest.raises(mpm_client.FailedPrecondition) as e:
            control()
        assert e.value.code == grpc.StatusCode.FAILED_PRECONDITION and e.value.details


def test_frame_requests_out_of_range_or_not_stored(client, completed):
    s = client.session(completed)
    with pytest.raises(mpm_client.OutOfRange) as e:
        list(s.frames(from_frame=100))
    assert "from_frame" in e.value.details
    with pytest.raises(mpm_client.OutOfRange):
        s.frame(100)
    plain = client.submit(small_scene(frames=1, meshing=False, attributes=()))
    plain.wait(timeout=60)
    with pytest.raises(mpm_client.InvalidArgument) as e:
        list(plain.frames(attributes=["VELOCITY"]))
    assert "VELOCITY" in e.value.details
    with pytest.raises(mpm_client.InvalidArgument) as e:
        list(plain.frames(meshes=True))
    assert "meshing" in e.value.details
    with pytest.raises(mpm_client.InvalidArgument):
        list(plain.frames(attributes=["COLOUR"]))  # refused here, before any call


def test_unreachable_daemon_is_unavailable():
    from conftest import free_port
    with mpm_client.Client("127.0.0.1:%d" % free_port(), timeout=2) as c:
        with pytest.raises(mpm_client.Unavailable) as e:
            c.session("x")
    assert e.value.code == grpc.StatusCode.UNAVAILABLE
