#!/usr/bin/python3
"""Plot a session's particle frames (PNG, coloured by material) and each object's height over
time, with matplotlib's Agg backend (no display needed).

    /usr/bin/python3 client/python/examples/plot_frames.py SCENE.json --out plots/
    /usr/bin/python3 client/python/examples/plot_frames.py --session ID --out plots/

Writes plots/frame_XXXX.png every --every frames (3D scatter of the particles in the domain,
one colour per material; per object when the session stores no MATERIAL) and plots/heights.png
(each object's centroid height and min..max band over time; needs the OBJECT attribute).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mpm_client  # noqa: E402

MAX_POINTS = 20000  # points drawn per image (a random subset above that)


def plot_frame(frame, session, path, rng):
    p = frame.positions
    if frame.object is not None:  # colour by material name: objects of one material share it
        names = sorted(set(frame.object_materials))
        lut = np.array([names.index(m) for m in frame.object_materials], np.uint16)
        labels = lut[frame.object]
    elif frame.material is not None:  # only ids: one colour per id
        labels, names = frame.material, None
    else:
        labels, names = np.zeros(len(p), np.uint16), ["particles"]
    if len(p) > MAX_POINTS:
        keep = rng.choice(len(p), MAX_POINTS, replace=False)
        p, labels = p[keep], labels[keep]
    fig = plt.figure(figsize=(6, 6), dpi=100)
    ax = fig.add_subplot(projection="3d")
    cmap = plt.get_cmap("tab10")
    for k in np.unique(labels):
        q = p[labels == k]
        label = "material %d" % k if names is None else names[k]
        # Scene y is up: plot (x, z, y) so that matplotlib's vertical axis is the height.
        ax.scatter(q[:, 0], q[:, 2], q[:, 1], s=1, color=cmap(int(k) % 10), label=label, depthshade=False)
    ex, ey, ez = session.domain_extent
    ax.set_xlim(0, ex)
    ax.set_ylim(0, ez)
    ax.set_zlim(0, ey)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_zlabel("y (m)")
    ax.set_title("%s  frame %d  t = %.3f s" % (session.scene_name[:40], frame.index, frame.time))
    ax.legend(loc="upper right", markerscale=8, fontsize=8)
    fig.savefig(path)
    plt.close(fig)


def plot_heights(times, heights, names, path):
    fig, ax = plt.subplots(figsize=(7, 4), dpi=100)
    t = np.array(times)
    for i, name in enumerate(names):
        h = np.array([row[i] for row in heights])  # (frames, 3): mean, min, max
        line, = ax.plot(t, h[:, 0], label=name)
        ax.fill_between(t, h[:, 1], h[:, 2], color=line.get_color(), alpha=0.15)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("height y (m)")
    ax.set_title("centroid height (band: min..max) per object")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("scene", nargs="?", help="scene JSON file to submit")
    parser.add_argument("--session", help="plot an existing session instead")
    parser.add_argument("--server", default=os.environ.get("MPM_SERVER", "localhost:50051"))
    parser.add_argument("--token", default=None, help="bearer token (default $MPM_TOKEN)")
    parser.add_argument("--out", default="plots", help="output folder")
    parser.add_argument("--every", type=int, default=10, help="a PNG every k-th frame")
    args = parser.parse_args()
    if bool(args.scene) == bool(args.session):
        parser.error("give a scene file or --session ID")
    os.makedirs(args.out, exist_ok=True)

    with mpm_client.Client(args.server, token=args.token, timeout=60) as client:
        session = client.submit(args.scene) if args.scene else client.session(args.session)
        wanted = [a for a in ("MATERIAL", "OBJECT") if a in session.attributes]
        names = session.object_names
        rng = np.random.default_rng(0)
        times, heights, written = [], [], []
        for frame in session.frames(attributes=wanted):
            if frame.object is not None:
                row = []
                for i in range(len(names)):
                    y = frame.positions[frame.object == i, 1]
                    row.append((y.mean(), y.min(), y.max()) if len(y) else (np.nan,) * 3)
                times.append(frame.time)
                heights.append(row)
            if frame.index % max(args.every, 1) == 0:
                path = os.path.join(args.out, "frame_%04d.png" % frame.index)
                plot_frame(frame, session, path, rng)
                written.append(path)
        if heights:
            path = os.path.join(args.out, "heights.png")
            plot_heights(times, heights, names, path)
            written.append(path)
        else:
            print("plot_frames: the session stores no OBJECT attribute: no heights.png", file=sys.stderr)
        for path in written:
            print(path)
        return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except mpm_client.MpmError as e:
        print("plot_frames: %s" % e, file=sys.stderr)
        sys.exit(2)
