#!/usr/bin/python3
"""Submit a scene to mpmd, stream its frames and print per-object statistics for each.

    PYTHONPATH=client/python MPM_CLIENT_STUBS=build/client/python/mpm_client_stubs \
        /usr/bin/python3 client/python/examples/quickstart.py [SCENE.json] [--server HOST:PORT]

The scene defaults to scenes/default.json. Per frame and object: particle count, centroid and
height range (from Frame.object, so the scene should store the OBJECT attribute; without it
the statistics are for all particles at once).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import numpy as np  # noqa: E402

import mpm_client  # noqa: E402

DEFAULT_SCENE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..",
                             "scenes", "default.json")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scene", nargs="?", default=DEFAULT_SCENE, help="scene JSON file")
    parser.add_argument("--server", default=os.environ.get("MPM_SERVER", "localhost:50051"))
    parser.add_argument("--token", default=None, help="bearer token (default $MPM_TOKEN)")
    parser.add_argument("--every", type=int, default=1, help="every k-th frame")
    args = parser.parse_args()

    with mpm_client.Client(args.server, token=args.token, timeout=60) as client:
        session = client.submit(args.scene)
        print("session %s: %d particles, objects %s, attributes %s"
              % (session.id, session.particle_count, ", ".join(session.object_names),
                 session.attributes or "none"))
        names = session.object_names
        for frame in session.frames(stride=args.every):
            p = frame.positions
            groups = ([(name, frame.object == i) for i, name in enumerate(names)]
                      if frame.object is not None else [("all", np.ones(len(p), bool))])
            for name, mask in groups:
                q = p[mask]
                if len(q) == 0:
                    print("frame %4d  t=%.4fs  %-16s no particles" % (frame.index, frame.time, name))
                    continue
                c = q.mean(axis=0)
                print("frame %4d  t=%.4fs  %-16s %7d particles  centroid (%.4f, %.4f, %.4f)  "
                      "height %.4f..%.4f" % (frame.index, frame.time, name, len(q), c[0], c[1], c[2],
                                            q[:, 1].min(), q[:, 1].max()))
        state = session.wait()
        print("session %s %s%s" % (session.id, state, ": " + session.error if session.error else ""))
        return 0 if state == "COMPLETED" else 3


if __name__ == "__main__":
    try:
        sys.exit(main())
    except mpm_client.MpmError as e:
        print("quickstart: %s" % e, file=sys.stderr)
        sys.exit(2)
