"""TLS: Client(tls_ca=...) verifies the daemon's certificate (a self-signed one made here)."""

import shutil
import subprocess

import pytest

import mpm_client
from conftest import Daemon, small_scene


@pytest.fixture(scope="module")
def tls_daemon(tmp_path_factory):
    if shutil.which("openssl") is None:
        pytest.skip("openssl not installed")
    d = tmp_path_factory.mktemp("tls")
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                    "-keyout", str(d / "key.pem"), "-out", str(d / "cert.pem"), "-subj", "/CN=localhost",
                    "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost"],
                   check=True, capture_output=True, timeout=60)
    daemon = Daemon("--tls-cert", str(d / "cert.pem"), "--tls-key", str(d / "key.pem"),
                    log_dir=str(d), tls_ca=str(d / "cert.pem"))
    yield daemon, d / "cert.pem"
    daemon.stop()


def test_tls_with_the_right_ca(tls_daemon):
    daemon, ca = tls_daemon
    with mpm_client.Client(daemon.address, tls_ca=str(ca), timeout=10) as c:
        assert c.health() == "SERVING"
        s = c.submit(small_scene(frames=1, meshing=False, attributes=()))
        assert s.wait(timeout=60) == "COMPLETED"
        assert len(list(s.frames())) == 2
    with mpm_client.Client(daemon.address, tls_ca=ca.read_bytes(), timeout=10) as c:  # PEM bytes
        assert c.health() == "SERVING"


def test_plaintext_client_cannot_talk_to_a_tls_daemon(tls_daemon):
    daemon, _ = tls_daemon
    with mpm_client.Client(daemon.address, timeout=3) as c:
        with pytest.raises(mpm_client.Unavailable):
            c.session("x")
