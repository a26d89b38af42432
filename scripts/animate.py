#!/usr/bin/env python3
"""A video or GIF of a formation_sim run, for papers and slides (docs/viewer.md).

    scripts/animate.py RESULTS_DIR --out flight.mp4|flight.gif [--controller NAME] [--fps 30]
                       [--camera follow|top|side] [--speed 1] [--start S] [--end S] [--size WxH]

The frames are matplotlib's (mpl_toolkits.mplot3d) of the data flight_view.py puts in the
page, with the viewer's camera presets: every UAV (a cross oriented by its attitude) and its
trail, the desired slots, the scene boxes, the time. MP4 through Debian's ffmpeg
(matplotlib.animation.FFMpegWriter), GIF through Pillow (PillowWriter). One frame every
speed / fps seconds of flight from --start to --end (default: the whole run).
Exit status: 0 written, 2 bad input (one line `animate.py: error: ...`), 1 anything else.
"""
import base64
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flight_view  # noqa: E402  (the one reader of the output folders)
import formation_py  # noqa: E402  (the scripts' one-line usage errors)

COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
          "#bcbd22", "#17becf"]


def arrays(data, controller):
    """(n, uavs, 3) arrays pos, att, ref of one controller, in metres and radians."""
    run, nu = data["runs"][controller], data["uavs"]
    out = {}
    for key in ("pos", "att", "ref"):
        a = np.frombuffer(base64.b64decode(run[key]), dtype=flight_view.TYPES[key]).astype(float)
        out[key] = a.reshape(run["n"], nu, 3) * data["scale"][key]
    return out


def at(a, dt, t):
    """a at time t: the sample at a sample time, linear between two."""
    f = t / dt
    k0 = int(np.clip(np.floor(f), 0, len(a) - 1))
    k1 = min(k0 + 1, len(a) - 1)
    w = float(np.clip(f - k0, 0.0, 1.0)) if k1 > k0 else 0.0
    return a[k0] + (a[k1] - a[k0]) * w, k0


def rotation(phi, theta, psi):
    """Body to world, Z-Y-X Euler angles (as the viewer draws them)."""
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    return np.array([[cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
                     [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
                     [-st, ct * sf, ct * cf]])


def box_faces(b):
    x0, y0, z0 = b["min"]
    x1, y1, z1 = b["max"]
    v = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                  [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]])
    idx = [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [0, 3, 7, 4]]
    return [v[i] for i in idx]


def main(argv=None):
    ap = formation_py.ArgumentParser(prog="animate.py", description=__doc__.splitlines()[0])
    ap.add_argument("results", metavar="RESULTS_DIR")
    ap.add_argument("--out", required=True, help="flight.mp4 (ffmpeg) or flight.gif (Pillow)")
    ap.add_argument("--controller", default=None, help="the controller shown (default: the run's first)")
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--camera", choices=("follow", "top", "side"), default="follow")
    ap.add_argument("--speed", type=float, default=1.0, help="seconds of flight per second of video")
    ap.add_argument("--start", type=float, default=0.0)
    ap.add_argument("--end", type=float, default=None)
    ap.add_argument("--size", default="960x600", help="frame size in pixels, WxH")
    a = ap.parse_args(argv)

    def error(msg, status=2):
        print("animate.py: error: %s" % msg, file=sys.stderr)
        return status

    ext = os.path.splitext(a.out)[1].lower()
    if ext not in (".mp4", ".gif"):
        return error("--out: expected a .mp4 or .gif file, got '%s'" % a.out)
    if not (a.fps > 0 and a.fps <= 240):
        return error("--fps: expected a number in (0, 240], got %g" % a.fps)
    if not a.speed > 0:
        return error("--speed: expected a positive number, got %g" % a.speed)
    try:
        w, h = (int(v) for v in a.size.lower().split("x"))
        if not (16 <= w <= 8192 and 16 <= h <= 8192):
            raise ValueError
    except ValueError:
        return error("--size: expected WxH in pixels (16 to 8192), got '%s'" % a.size)
    if not os.path.isdir(a.results):
        return error("%s: no such folder" % a.results)
    try:
        data = flight_view.load(a.results)
    except flight_view.InputError as e:
        return error(str(e))
    c = a.controller or data["controllers"][0]
    if c not in data["controllers"]:
        return error("--controller: no controller '%s' in this run (%s)" % (c, ", ".join(data["controllers"])))
    dt, arr = data["output_dt"], arrays(data, c)
    last = (data["runs"][c]["n"] - 1) * dt
    end = last if a.end is None else min(a.end, last)
    if not (0 <= a.start < end):
        return error("--start/--end: expected 0 <= start < end <= %g, got %g and %g" % (last, a.start, end))
    frames = int(np.floor((end - a.start) * a.fps / a.speed + 1e-9)) + 1

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib import animation
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    except ImportError as e:
        return error("matplotlib is needed (Debian: python3-matplotlib): %s" % e, 1)
    if ext == ".mp4":
        if not animation.writers.is_available("ffmpeg"):
            return error("an MP4 needs ffmpeg on PATH (Debian: apt-get install ffmpeg); a .gif needs only Pillow", 1)
        writer = animation.FFMpegWriter(fps=a.fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    else:
        try:
            import PIL  # noqa: F401
        except ImportError:
            return error("a GIF needs Pillow (Debian: python3-pil)", 1)
        writer = animation.PillowWriter(fps=a.fps)

    nu = data["uavs"]
    lo, hi = np.array(data["bounds"][0]), np.array(data["bounds"][1])
    span = max(float((hi - lo).max()), 2.0)
    centre = (lo + hi) / 2
    arm = max(0.17, span / 70)
    fig = plt.figure(figsize=(w / 100, h / 100), dpi=100)
    ax = fig.add_subplot(projection="3d")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    for b in data["boxes"]:
        ax.add_collection3d(Poly3DCollection(box_faces(b), facecolor="#9a8f80", edgecolor="#554c40", alpha=0.35))
    elev, azim = {"follow": (25, -55), "top": (89.9, -90), "side": (0, -90)}[a.camera]
    ax.view_init(elev=elev, azim=azim)
    trails = [ax.plot([], [], [], color=COLORS[u % 10], lw=1)[0] for u in range(nu)]
    arms = [[ax.plot([], [], [], color=COLORS[u % 10], lw=2)[0] for _ in range(2)] for u in range(nu)]
    slots = ax.scatter([], [], [], marker="o", facecolors="none", edgecolors="k", s=30)
    title = ax.set_title("")
    fig.tight_layout()

    def draw(i):
        t = a.start + i * a.speed / a.fps
        p, k = at(arr["pos"], dt, t)
        att, _ = at(arr["att"], dt, t)
        ref, _ = at(arr["ref"], dt, t)
        for u in range(nu):
            tr = arr["pos"][: k + 1, u]
            trails[u].set_data_3d(tr[:, 0], tr[:, 1], tr[:, 2])
            R = rotation(*att[u])
            for j, axis in enumerate((np.array([1.2 * arm, 0, 0]), np.array([0, 1.2 * arm, 0]))):
                e = R @ axis
                seg = np.array([p[u] - e, p[u] + e])
                arms[u][j].set_data_3d(seg[:, 0], seg[:, 1], seg[:, 2])
        slots._offsets3d = (ref[:, 0], ref[:, 1], ref[:, 2])
        if a.camera == "follow":
            m, r = p.mean(axis=0), max(span / 3, 6) / 2
            ax.set_xlim(m[0] - r, m[0] + r)
            ax.set_ylim(m[1] - r, m[1] + r)
            ax.set_zlim(m[2] - r, m[2] + r)
        else:
            r = span / 2
            ax.set_xlim(centre[0] - r, centre[0] + r)
            ax.set_ylim(centre[1] - r, centre[1] + r)
            ax.set_zlim(centre[2] - r, centre[2] + r)
        title.set_text("%s: %s, t = %.2f s" % (data["name"], c, t))
        return trails + [x for pair in arms for x in pair] + [slots, title]

    anim = animation.FuncAnimation(fig, draw, frames=frames, blit=False)
    tmp = "%s.tmp-%d%s" % (os.path.splitext(a.out)[0], os.getpid(), ext)
    try:
        anim.save(tmp, writer=writer, dpi=100)
        os.replace(tmp, a.out)
    except (OSError, RuntimeError, ValueError) as e:
        return error("cannot write %s: %s" % (a.out, e), 1)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
        plt.close(fig)
    print("%s: %d frames at %g fps, %dx%d, %s from %g s to %g s (%.2f MB)"
          % (a.out, frames, a.fps, w, h, c, a.start, a.start + (frames - 1) * a.speed / a.fps,
             os.path.getsize(a.out) / 1e6))
    return 0


if __name__ == "__main__":
    sys.exit(main())
