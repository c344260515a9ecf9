"""frames() survives a stream cut with UNAVAILABLE: a TCP proxy between client and daemon
resets every connection once a set number of bytes came back; the client reconnects, resumes
from the next frame not yet yielded, and yields each frame exactly once."""

import socket
import struct
import threading

import numpy as np
import pytest

import mpm_client
from conftest import box, small_scene


class CuttingProxy:
    """Forwards 127.0.0.1:<port> to `target`; after arm(n1, n2, ...), resets all connections
    once n1 more bytes went from the daemon to the client, then again after n2 more, ..."""

    def __init__(self, target_port):
        self.target_port = target_port
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(16)
        self.port = self.listener.getsockname()[1]
        self.lock = threading.Lock()
        self.budget = None  # bytes until the next cut; None: never
        self.later = []  # budgets of the cuts after that
        self.cuts = 0
        self.connections = []
        self.closed = False
        threading.Thread(target=self._accept, daemon=True).start()

    def arm(self, *budgets):
        with self.lock:
            self.budget, self.later = budgets[0], list(budgets[1:])

    def _accept(self):
        while not self.closed:
            try:
                down, _ = self.listener.accept()
            except OSError:
                return
            up = socket.create_connection(("127.0.0.1", self.target_port))
            with self.lock:
                self.connections.append((down, up))
            threading.Thread(target=self._pump, args=(down, up, False), daemon=True).start()
            threading.Thread(target=self._pump, args=(up, down, True), daemon=True).start()

    def _pump(self, src, dst, from_daemon):
        try:
            while True:
                data = src.recv(65536)
                if not data:
                    break
                if from_daemon:
                    with self.lock:
                        cut = self.budget is not None and len(data) >= self.budget
                        if self.budget is not None and not cut:
                            self.budget -= len(data)
                    if cut:
                        self._reset_all()
                        return
                dst.sendall(data)
        except OSError:
            pass
        for s in (src, dst):
            try:
                s.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass

    def _reset_all(self):
        with self.lock:
            self.budget = self.later.pop(0) if self.later else None
            self.cuts += 1
            connections, self.connections = self.connections, []
        for pair in connections:
            for s in pair:
                try:  # RST instead of FIN: the client sees the connection break
                    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
                    s.shutdown(socket.SHUT_RDWR)  # wakes the pump blocked in recv()
                except OSError:
                    pass
                s.close()

    def close(self):
        self.closed = True
        try:
            self.listener.shutdown(socket.SHUT_RDWR)  # wakes accept(); the port stops listening
        except OSError:
            pass
        self.listener.close()
        self._reset_all()


@pytest.fixture
def proxy(daemon):
    p = CuttingProxy(daemon.port)
    yield p
    p.close()


def test_stream_cut_twice_resumes_without_gaps_or_repeats(daemon, client, proxy):
    # About 24k particles x 28 bytes: ~700 kB a frame, so a cut lands inside a frame.
    scene = small_scene(frames=7, resolution=32, meshing=False,
                        objects=[box("big", "elastic", size=0.3, at=(0.5, 0.4, 0.5), ppc=27)])
    s = client.submit(scene)
    assert s.wait(timeout=60) == "COMPLETED"
    reference = {f.index: f for f in s.frames()}
    frame_bytes = reference[0].header.total_bytes
    assert frame_bytes > 300_000

    with mpm_client.Client("127.0.0.1:%d" % proxy.port, token="", timeout=30) as via:
        session = via.session(s.id)
        seen = []
        # Cut inside frame 2, then again 1.5 frames after the reconnection.
        proxy.arm(int(2.5 * frame_bytes), int(1.5 * frame_bytes))
        for f in session.frames(backoff=0.05):
            seen.append(f.index)
            assert f.positions.tobytes() == reference[f.index].positions.tobytes()
            assert np.array_equal(f.object, reference[f.index].object)
    assert proxy.cuts == 2
    assert seen == list(range(8))


def test_retries_are_bounded(daemon, client, proxy, completed):
    with mpm_client.Client("127.0.0.1:%d" % proxy.port, token="", timeout=30) as via:
        session = via.session(completed)
        proxy.close()  # nobody listens any more: every reconnect fails
        with pytest.raises(mpm_client.Unavailable):
            list(session.frames(retries=2, backoff=0.01))
