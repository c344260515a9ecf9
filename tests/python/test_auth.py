"""A daemon with --auth-tokens: no or unknown token -> Unauthenticated; each client sees only
its own sessions (another's -> NotFound)."""

import grpc
import pytest

import mpm_client
from conftest import Daemon, small_scene

ALICE = "alice-token-0123456789"
BOB = "bob-token-abcdefghijkl"


@pytest.fixture(scope="module")
def auth_daemon(tmp_path_factory):
    folder = tmp_path_factory.mktemp("auth")
    tokens = folder / "tokens"
    tokens.write_text("# token client-name\n%s alice\n%s bob\n" % (ALICE, BOB))
    d = Daemon("--auth-tokens", str(tokens), log_dir=str(folder))
    yield d
    d.stop()


def test_tokens_shorter_than_16_characters_are_refused(tmp_path):
    import subprocess
    from conftest import MPMD
    tokens = tmp_path / "tokens"
    tokens.write_text("short alice\n")
    r = subprocess.run([MPMD, "--listen", "127.0.0.1:0", "--auth-tokens", str(tokens)],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode != 0 and "16" in r.stderr


def test_missing_or_unknown_token_is_unauthenticated(auth_daemon, monkeypatch):
    monkeypatch.delenv("MPM_TOKEN", raising=False)
    for token in (None, "not-a-known-token-at-all"):
        with mpm_client.Client(auth_daemon.address, token=token, timeout=10) as c:
            with pytest.raises(mpm_client.Unauthenticated) as e:
                c.submit(small_scene(frames=1, meshing=False))
            assert e.value.code == grpc.StatusCode.UNAUTHENTICATED and e.value.details
            with pytest.raises(mpm_client.Unauthenticated):
                c.sessions()


def test_sessions_belong_to_their_client(auth_daemon, monkeypatch):
    with mpm_client.Client(auth_daemon.address, token=ALICE, timeout=10) as alice, \
            mpm_client.Client(auth_daemon.address, token=BOB, timeout=10) as bob:
        s = alice.submit(small_scene(frames=1, meshing=False, attributes=()))
        assert s.owner == "alice"
        assert s.wait(timeout=60) == "COMPLETED"
        assert len(list(s.frames())) == 2
        with pytest.raises(mpm_client.NotFound):
            bob.session(s.id)
        with pytest.raises(mpm_client.NotFound):
            list(mpm_client.Session(bob, s.info).frames())
        with pytest.raises(mpm_client.NotFound):
            mpm_client.Session(bob, s.info).delete()
        assert s.id not in [x.id for x in bob.sessions()]
        assert s.id in [x.id for x in alice.sessions()]
        # The token may come from $MPM_TOKEN.
        monkeypatch.setenv("MPM_TOKEN", ALICE)
        with mpm_client.Client(auth_daemon.address, timeout=10) as env_client:
            assert env_client.session(s.id).owner == "alice"
