"""Two daemons of one service: node ids in session ids, sessions() through a daemon with peers
lists every node's sessions and names the nodes that did not answer (SessionList), a call for
another node's session answers Unavailable naming the node, and the x-mpm-session metadata
the client sends with every session-scoped call (every daemon of these tests requires it)."""

import re

import pytest

import mpm_client
from conftest import Daemon, free_port, small_scene


@pytest.fixture(scope="module")
def nodes(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("cluster"))
    b = Daemon("--node-id", "node-b", log_dir=folder)
    dead = free_port()  # node-c: nobody listens there
    a = Daemon("--node-id", "node-a", "--peer-timeout-ms", "1000", "--peers",
               "node-a=127.0.0.1:1,node-b=%s,node-c=127.0.0.1:%d" % (b.address, dead), log_dir=folder)
    yield a, b
    a.stop()
    b.stop()


def test_sessions_of_every_node_and_the_unreachable_ones(nodes):
    a, b = nodes
    with mpm_client.Client(a.address, token="", timeout=30) as ca, \
            mpm_client.Client(b.address, token="", timeout=30) as cb:
        on_a = ca.submit(small_scene(frames=1, meshing=False), start_paused=True)
        on_b = cb.submit(small_scene(frames=1, meshing=False), start_paused=True)
        assert re.fullmatch("s-node-a-[0-9a-f]{12}", on_a.id), on_a.id
        assert re.fullmatch("s-node-b-[0-9a-f]{12}", on_b.id), on_b.id
        listed = ca.sessions()
        assert isinstance(listed, mpm_client.SessionList)
        assert [s.id for s in listed] == [on_b.id, on_a.id]  # newest first, across nodes
        assert listed.unreachable_nodes == ["node-c"]
        only_b = cb.sessions()  # b has no peers
        assert [s.id for s in only_b] == [on_b.id] and only_b.unreachable_nodes == []
        # b's session asked of a (as a balancer would send it with b down): Unavailable.
        with pytest.raises(mpm_client.Unavailable) as e:
            ca.session(on_b.id)
        assert ("session %s belongs to node node-b, which is not reachable through this front"
                % on_b.id) in e.value.details
        # Every session-scoped call names its session (the daemons refuse them otherwise).
        s = cb.session(on_b.id)
        s.refresh().resume()
        assert s.wait(timeout=60) == "COMPLETED"
        assert [f.index for f in s.frames()] == [0, 1]
        assert s.frame(1).index == 1
        assert [e.kind for e in s.watch()][0] == "SNAPSHOT"
        s.delete()
        on_a.cancel()
        on_a.delete()


def test_session_metadata(nodes):
    _, b = nodes
    with mpm_client.Client(b.address, token="t" * 16) as c:
        assert c._metadata_for(None) == [("authorization", "Bearer " + "t" * 16)]
        assert c._metadata_for("s-node-b-0123456789ab")[1:] == [
            ("x-mpm-session", "s-node-b-0123456789ab")]
        # Not printable ASCII: no metadata value can carry it (the daemon answers NotFound).
        assert c._metadata_for("s-\u00e9") == c._metadata_for(None)
    with mpm_client.Client(b.address, token="", timeout=10) as c:
        with pytest.raises(mpm_client.NotFound):
            c.session("s-\u00e9")
