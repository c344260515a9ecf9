"""Many daemons behind one address: three mpmd (--node-id, --peers, each its own --data-dir,
tokens) behind Debian's HAProxy with docker/haproxy/mpm-front.cfg, all real processes on
loopback, driven through the Python client (which sends x-mpm-session on session calls).

Skips, saying so, when haproxy is not installed (scripts/deps.sh installs it).
"""

import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tests", "python"))
import conftest as common  # noqa: E402  (tests/python's fixtures module: paths, scenes, ports)

import mpm_client  # noqa: E402

HAPROXY = shutil.which("haproxy") or "/usr/sbin/haproxy"
FRONT_CFG = os.path.join(REPO, "docker", "haproxy", "mpm-front.cfg")
NODES = ("node-a", "node-b", "node-c")
# The front's readiness check (docker/haproxy/mpm-front.cfg: inter 1 s, rise 1, fall 2) takes
# a node that came back (or went) in or out of round robin within about 2 s.
READY_CHECK_S = 2.5
TOKEN_A, TOKEN_B = "cluster-token-alice-0123456789", "cluster-token-bob-0123456789"

if not os.access(HAPROXY, os.X_OK):
    pytest.skip("SKIP: haproxy is not installed (scripts/deps.sh installs it)", allow_module_level=True)


def node_of(session_id):
    """The node an id names: s-<node>-<hex>."""
    assert session_id.startswith("s-"), session_id
    return session_id[2:].rsplit("-", 1)[0]


def wait_port(port, proc, seconds=20):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return True
        except OSError:
            time.sleep(0.02)
    return False


def serving(address, seconds=20):
    """Whether grpc.health.v1 at `address` says SERVING within `seconds`."""
    with mpm_client.Client(address, token=TOKEN_A, timeout=2) as c:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            try:
                if c.health() == "SERVING":
                    return True
            except mpm_client.MpmError:
                pass
            time.sleep(0.05)
    return False


class Node:
    """One mpmd with a node id, its peers, a data dir and a fixed port (so it can come back)."""

    def __init__(self, name, port, peers, workdir):
        self.name, self.port, self.peers = name, port, peers
        self.address = "127.0.0.1:%d" % port
        self.data_dir = os.path.join(workdir, name)
        self.log_path = os.path.join(workdir, name + ".log")
        self.tokens = os.path.join(workdir, "tokens")
        self.proc = None

    def start(self):
        log = open(self.log_path, "a")
        self.proc = subprocess.Popen(
            [common.MPMD, "--listen", self.address, "--node-id", self.name, "--peers", self.peers,
             "--data-dir", self.data_dir, "--auth-tokens", self.tokens, "--threads", "1",
             "--max-running", "2", "--frame-memory", "256MiB", "--admission-wait-ms", "20000",
             "--on-shutdown", "finish", "--shutdown-timeout", "8", "--log-level", "warning"],
            stdout=log, stderr=subprocess.STDOUT, env=dict(os.environ, OMP_WAIT_POLICY="passive"))
        log.close()
        assert wait_port(self.port, self.proc), "mpmd %s did not start: %s" % (self.name, self.log())
        assert serving(self.address), "mpmd %s not SERVING: %s" % (self.name, self.log())

    def kill(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()

    def stop(self):
        if self.proc:
            common.terminate(self.proc)

    def log(self):
        with open(self.log_path) as f:
            return f.read()[-3000:]

    def client(self, token=TOKEN_A):
        return mpm_client.Client(self.address, token=token, timeout=10)


class Front:
    """HAProxy with docker/haproxy/mpm-front.cfg on a free port (TLS when cert is given)."""

    def __init__(self, nodes, workdir, cert=None):
        self.port = common.free_port()
        self.address = "127.0.0.1:%d" % self.port
        env = dict(os.environ, MPM_FRONT_BIND=self.address,
                   MPM_CHECK_PATH=":".join([os.path.join(REPO, "docker", "haproxy"),
                                            os.path.dirname(common.MPMCTL), "/usr/bin", "/bin"]))
        for i, n in enumerate(nodes, 1):
            env["MPM_NODE%d_NAME" % i] = n.name
            env["MPM_NODE%d_ADDR" % i] = n.address
        if cert:
            env["MPM_FRONT_CERT"] = cert
        self.log_path = os.path.join(workdir, "haproxy-%d.log" % self.port)
        log = open(self.log_path, "w")
        self.proc = subprocess.Popen([HAPROXY, "-db", "-f", FRONT_CFG], stdout=log,
                                     stderr=subprocess.STDOUT, env=env)
        log.close()
        assert wait_port(self.port, self.proc), "haproxy did not start: " + self.log()

    def log(self):
        with open(self.log_path) as f:
            return f.read()[-3000:]

    def stop(self):
        self.proc.terminate()
        self.proc.wait(10)


def tiny_scene(frames=3, name="tiny"):
    return common.small_scene(frames=frames, resolution=16, meshing=False, attributes=("OBJECT",),
                              name=name, objects=[common.box("drop", "fluid", size=0.2)])


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    work = str(tmp_path_factory.mktemp("cluster"))
    with open(os.path.join(work, "tokens"), "w") as f:
        f.write("%s alice\n%s bob\n" % (TOKEN_A, TOKEN_B))
    ports = [common.free_port() for _ in NODES]
    nodes = []
    for i, name in enumerate(NODES):
        peers = ",".join("%s=127.0.0.1:%d" % (n, p) for j, (n, p) in enumerate(zip(NODES, ports)) if j != i)
        nodes.append(Node(name, ports[i], peers, work))
    for n in nodes:
        n.start()
    front = Front(nodes, work)
    # The front's readiness checks pass once each node answers SERVING (about a second).
    assert serving(front.address), "the front is not SERVING: " + front.log()
    time.sleep(READY_CHECK_S)  # every node's first readiness check done: round robin over all three
    yield {"nodes": {n.name: n for n in nodes}, "front": front, "work": work}
    front.stop()
    for n in nodes:
        n.stop()


def owner(cluster, session_id):
    return cluster["nodes"][node_of(session_id)]


def test_sessions_spread_and_every_call_reaches_the_owner(cluster):
    front = cluster["front"]
    with mpm_client.Client(front.address, token=TOKEN_A, timeout=20) as c:
        created = [c.submit(tiny_scene(name="spread-%d" % i), start_paused=True) for i in range(30)]
        ids = [s.id for s in created]
        counts = {name: sum(node_of(i) == name for i in ids) for name in NODES}
        print("30 sessions through the front: %s" % counts)
        assert all(counts[n] >= 5 for n in NODES), counts
        # Each owner holds its sessions, and only those (checked on each node directly).
        for name, node in cluster["nodes"].items():
            with node.client() as direct:
                mine = {s.id for s in direct.sessions() if node_of(s.id) == name}
                assert mine == {i for i in ids if node_of(i) == name}
        # List through the front: all 30, whichever node answers.
        assert {s.id for s in c.sessions()} >= set(ids)
        for i in ids:
            s = c.session(i)
            assert s.state == "PAUSED" and s.id == i
            s.pause()  # already paused: the owner answers (another node would say UNAVAILABLE)
        # 20 resumed and run to the end, watched through the front; 10 cancelled.
        run, cancel = ids[:20], ids[20:]
        for i in run:
            c.session(i).resume()
            with owner(cluster, i).client() as direct:
                assert direct.session(i).state in ("QUEUED", "BUILDING", "RUNNING", "COMPLETED")
        for i in run:
            assert c.session(i).wait(timeout=120) == "COMPLETED", i
        for i in cancel:
            assert c.session(i).cancel().state == "CANCELLED"
            with owner(cluster, i).client() as direct:
                assert direct.session(i).state == "CANCELLED"
        # Frames through the front: streamed and one by one, every CRC checked by the client.
        for i in run:
            s = c.session(i)
            frames = list(s.frames())
            assert [f.index for f in frames] == [0, 1, 2, 3]
            assert s.frame(2).index == 2
            with owner(cluster, i).client() as direct:
                assert (direct.session(i).frame(2).positions == s.frame(2).positions).all()
        # Delete through the front: gone from its owner.
        for i in ids:
            c.session(i).delete()
            with owner(cluster, i).client() as direct:
                with pytest.raises(mpm_client.NotFound):
                    direct.session(i)


def test_nine_concurrent_streams_through_the_front(cluster):
    front = cluster["front"]
    with mpm_client.Client(front.address, token=TOKEN_A, timeout=20) as c:
        sessions = [c.submit(tiny_scene(frames=12, name="stream-%d" % i)) for i in range(9)]
        assert len({node_of(s.id) for s in sessions}) == 3
        results, errors = {}, []

        def stream(s):
            try:  # live: the stream follows the session as it computes
                results[s.id] = [f.index for f in s.frames()]
            except Exception as e:  # noqa: BLE001  (reported below)
                errors.append("%s: %r" % (s.id, e))

        threads = [threading.Thread(target=stream, args=(s,)) for s in sessions]
        for t in threads:
            t.start()
        for t in threads:
            t.join(120)
        assert not errors, errors
        assert all(results[s.id] == list(range(13)) for s in sessions), results


def test_tokens_keep_owners_apart_on_every_node(cluster):
    front = cluster["front"]
    with mpm_client.Client(front.address, token=TOKEN_A, timeout=20) as alice, \
            mpm_client.Client(front.address, token=TOKEN_B, timeout=20) as bob:
        mine = [alice.submit(tiny_scene(name="alice-%d" % i), start_paused=True) for i in range(6)]
        theirs = [bob.submit(tiny_scene(name="bob-%d" % i), start_paused=True) for i in range(6)]
        assert len({node_of(s.id) for s in mine + theirs}) == 3
        assert {s.id for s in bob.sessions()}.isdisjoint({s.id for s in mine})
        assert {s.id for s in alice.sessions()}.isdisjoint({s.id for s in theirs})
        for s in mine:
            with pytest.raises(mpm_client.NotFound):
                bob.session(s.id)
        with pytest.raises(mpm_client.Unauthenticated):
            with mpm_client.Client(front.address, token="not-a-token-0123456789", timeout=5) as nobody:
                nobody.sessions()
        for s in mine:
            s.delete()
        for s in theirs:
            s.delete()


def test_tls_at_the_front(cluster):
    if shutil.which("openssl") is None:
        pytest.skip("openssl not installed")
    work = cluster["work"]
    key, cert = os.path.join(work, "front.key"), os.path.join(work, "front.crt")
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                    "-keyout", key, "-out", cert, "-subj", "/CN=localhost",
                    "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost"],
                   check=True, capture_output=True, timeout=60)
    pem = os.path.join(work, "front.pem")  # HAProxy's crt: certificate and key in one file
    with open(pem, "w") as out:
        out.write(open(cert).read() + open(key).read())
    tls_front = Front(list(cluster["nodes"].values()), work, cert=pem)
    try:
        with mpm_client.Client(tls_front.address, token=TOKEN_A, tls_ca=cert, timeout=20) as c:
            s = c.submit(tiny_scene(name="tls"))
            assert s.wait(timeout=60) == "COMPLETED"
            assert [f.index for f in s.frames()] == [0, 1, 2, 3]
            assert s.id in {x.id for x in c.sessions()}
            s.delete()
        with mpm_client.Client(tls_front.address, token=TOKEN_A, timeout=3) as plain:
            with pytest.raises(mpm_client.Unavailable):
                plain.sessions()
    finally:
        tls_front.stop()


def test_a_draining_node_gets_no_new_sessions_and_keeps_its_own(cluster):
    front, drainer = cluster["front"], cluster["nodes"][NODES[2]]
    with mpm_client.Client(front.address, token=TOKEN_A, timeout=20) as c:
        long = c.submit(common.long_scene(), start_paused=True)
        while node_of(long.id) != drainer.name:
            long.delete()
            long = c.submit(common.long_scene(), start_paused=True)
        long.resume()
        deadline = time.monotonic() + 30
        while long.refresh().progress.frames_done < 2:
            assert time.monotonic() < deadline, long
            time.sleep(0.1)
        # SIGTERM with --on-shutdown finish: health NOT_SERVING while its session runs on.
        drainer.proc.send_signal(signal.SIGTERM)
        time.sleep(READY_CHECK_S)  # the front takes it out of round robin
        later = [c.submit(tiny_scene(name="while-draining-%d" % i), start_paused=True) for i in range(6)]
        assert all(node_of(s.id) != drainer.name for s in later), [s.id for s in later]
        first = c.session(long.id)
        time.sleep(0.5)
        second = c.session(long.id)  # still reaches its node, which still computes it
        assert first.state == second.state == "RUNNING"
        assert second.info.progress.substeps > first.info.progress.substeps
        assert drainer.proc.wait(30) == 0  # --shutdown-timeout 8: then its session is stopped
        drainer.start()  # a session that shutdown stopped comes back and runs on
        deadline = time.monotonic() + 15
        while True:
            try:
                back = c.session(long.id)
                break
            except mpm_client.Unavailable:
                assert time.monotonic() < deadline, "node %s did not come back" % drainer.name
                time.sleep(0.2)
        assert back.state in ("QUEUED", "BUILDING", "RUNNING"), back
        assert back.frame(1).index == 1  # what it computed before the drain, through the front
        back.cancel()
        for s in later + [back]:
            s.delete()
        time.sleep(READY_CHECK_S)  # back in round robin for the next test


def test_a_dead_node_answers_unavailable_and_comes_back(cluster):
    front = cluster["front"]
    nodes = cluster["nodes"]
    with mpm_client.Client(front.address, token=TOKEN_A, timeout=20) as c:
        before = [c.submit(tiny_scene(name="kill-%d" % i), start_paused=True) for i in range(6)]
        by_node = {n: [s.id for s in before if node_of(s.id) == n] for n in NODES}
        assert all(by_node.values()), by_node
        victim, others = NODES[0], NODES[1:]
        done = [c.submit(tiny_scene(name="kept")) for _ in range(3)]  # completed, frames on disk
        for s in done:
            assert s.wait(timeout=60) == "COMPLETED"
        # A stream on another node runs across the kill.
        survivor = c.submit(tiny_scene(frames=60, name="survivor"))
        while node_of(survivor.id) == victim:
            survivor.cancel()
            survivor = c.submit(tiny_scene(frames=60, name="survivor"))
        streamed, stream_errors = [], []

        def follow():
            try:
                streamed.extend(f.index for f in survivor.frames())
            except Exception as e:  # noqa: BLE001
                stream_errors.append(repr(e))

        t = threading.Thread(target=follow)
        t.start()
        time.sleep(0.3)

        nodes[victim].kill()
        t0 = time.monotonic()
        dead = by_node[victim][0]
        while True:
            try:
                c.session(dead)
                detail = "answered"
            except mpm_client.MpmError as e:
                if isinstance(e, mpm_client.Unavailable) and victim in e.details:
                    print("UNAVAILABLE %.2f s after kill -9: %s" % (time.monotonic() - t0, e.details))
                    break
                detail = str(e)
            assert time.monotonic() - t0 < 5, "no UNAVAILABLE naming %s within 5 s: %s" % (victim, detail)
            time.sleep(0.1)
        for other in others:
            for i in by_node[other]:
                assert c.session(i).state == "PAUSED"
        listed = c.sessions()
        assert {i for o in others for i in by_node[o]} <= {s.id for s in listed}
        later = [c.submit(tiny_scene(name="after-%d" % i), start_paused=True) for i in range(6)]
        assert all(node_of(s.id) in others for s in later), [s.id for s in later]
        t.join(120)
        assert not stream_errors, stream_errors
        assert streamed == list(range(61))

        nodes[victim].start()
        deadline = time.monotonic() + 15
        while True:  # the front's liveness check takes it back within about a second
            try:
                back = c.session(dead)
                break
            except mpm_client.Unavailable:
                assert time.monotonic() < deadline, "node %s did not come back" % victim
                time.sleep(0.2)
        assert back.state == "PAUSED"
        assert back.resume().wait(timeout=60) == "COMPLETED"
        for s in done:
            assert [f.index for f in c.session(s.id).frames()] == [0, 1, 2, 3]
        assert {i for ids in by_node.values() for i in ids} <= {s.id for s in c.sessions()}
        for s in before + later + done + [survivor]:
            c.session(s.id).delete()
