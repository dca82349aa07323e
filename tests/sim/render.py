#!/usr/bin/env python3
"""Render a recorded run (trace .npz from run_open_loop.py --trace) headless.

  render.py run.npz --strip strip.png [--gif run.gif] [--mp4 run.mp4] [--plots DIR]

--strip: N frames (default 6) evenly spaced over the run, side by side, time-stamped.
--from / --to S: only that part of the run (sim time, s) for the strip and the animation
(close-ups of a touchdown or a fall).
--gif / --mp4: an animation with a camera following the robot from its right side (x runs
left to right). MP4 needs imageio's ffmpeg plugin (imageio-ffmpeg); without it the MP4 is
skipped with a message and the exit status stays 0 if the other outputs were written.
--plots DIR: zmp.png (measured ZMP over the support polygons, Fig. 10/12), timeseries.png and
trajectories.png (hip, CoM and soles in x, y, z over time and in the sagittal plane, Fig. 8/11).

Uses MUJOCO_GL=egl unless MUJOCO_GL is set; if EGL fails, retries with osmesa.
Exit status: 0 ok, 2 bad input, 3 no renderer could be created.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))


class BadInput(Exception):
    pass


def _load_trace(path):
    import numpy as np
    try:
        with np.load(path, allow_pickle=False) as z:
            tr = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise BadInput(f"{path}: not a readable trace: {exc}") from None
    missing = [k for k in ("qpos", "sensor_t", "terrain", "scenario") if k not in tr]
    if missing:
        raise BadInput(f"{path}: not a trace from run_open_loop.py --trace (missing {missing})")
    return tr


def _camera(mujoco, kind, body, distance):
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = body
    cam.distance = distance
    cam.azimuth, cam.elevation = {"side": (90.0, -12.0), "front": (180.0, -12.0),
                                  "oblique": (125.0, -20.0)}[kind]
    return cam


def render(tr, args):
    import mujoco
    import numpy as np
    from PIL import Image, ImageDraw

    from ptasim import model

    terrain = json.loads(str(tr["terrain"]))
    fixed = float(tr["fixed_base_height"]) if "fixed_base_height" in tr else float("nan")
    sm = model.build(terrain, None, fixed_base_height=None if np.isnan(fixed) else fixed)
    m = sm.model
    d = mujoco.MjData(m)
    qpos = tr["qpos"]
    st = tr["sensor_t"]
    if len(qpos) == 0:
        raise BadInput("the trace holds no frames")
    if qpos.shape[1] != m.nq:
        raise BadInput(f"trace qpos has {qpos.shape[1]} values, the model {m.nq}")
    W, H = args.width, args.height
    renderer = mujoco.Renderer(m, H, W)
    opt = mujoco.MjvOption()
    opt.geomgroup[0] = 0            # hide the robot's collision boxes (visuals are group 1)
    opt.sitegroup[3] = 1 if args.sites else 0
    cam = _camera(mujoco, args.view, sm.base_body, args.distance)
    fall_t = float(tr["fall_time"]) if "fall_time" in tr else float("nan")

    def frame(i, label=True):
        d.qpos[:] = qpos[i]
        mujoco.mj_forward(m, d)
        renderer.update_scene(d, cam, scene_option=opt)
        img = Image.fromarray(renderer.render())
        if label:
            dr = ImageDraw.Draw(img)
            txt = f"t = {st[i]:.2f} s"
            if np.isfinite(fall_t) and st[i] >= fall_t:
                txt += "  FALLEN"
            dr.rectangle([4, 4, 8 + 7 * len(txt), 20], fill=(255, 255, 255))
            dr.text((8, 6), txt, fill=(0, 0, 0))
        return img

    sel = np.nonzero((st >= args.t_from - 1e-9) & (st <= args.t_to + 1e-9))[0]
    if len(sel) == 0:
        raise BadInput(f"no frames between {args.t_from} and {args.t_to} s "
                       f"(the trace covers {st[0]:.2f} .. {st[-1]:.2f} s)")
    lo, hi = int(sel[0]), int(sel[-1])
    written = []
    if args.strip:
        idx = np.linspace(lo, hi, args.frames).round().astype(int)
        imgs = [frame(i) for i in idx]
        strip = Image.new("RGB", (W * len(imgs), H), (255, 255, 255))
        for k, im in enumerate(imgs):
            strip.paste(im, (k * W, 0))
        dr = ImageDraw.Draw(strip)
        dr.text((8, H - 16), f"scenario {tr['scenario']}", fill=(0, 0, 0))
        strip.save(args.strip)
        written.append(args.strip)
    if args.gif or args.mp4:
        dt = float(np.median(np.diff(st))) if len(st) > 1 else 0.01
        step = max(1, int(round(args.speed / (args.fps * dt))))
        idx = list(range(lo, hi + 1, step))
        if len(idx) > args.max_frames:
            idx = list(np.linspace(lo, hi, args.max_frames).round().astype(int))
        frames = [frame(i) for i in idx]
        if args.gif:
            frames[0].save(args.gif, save_all=True, append_images=frames[1:],
                           duration=int(1000 / args.fps), loop=0, optimize=False)
            written.append(args.gif)
        if args.mp4:
            try:
                import imageio.v2 as imageio
                with imageio.get_writer(args.mp4, fps=args.fps, codec="libx264") as w:
                    for f in frames:
                        w.append_data(np.asarray(f))
                written.append(args.mp4)
            except Exception as exc:  # no ffmpeg backend in the environment
                print(f"note: MP4 skipped ({type(exc).__name__}: {exc}); the GIF has the same frames",
                      file=sys.stderr)
    renderer.close()
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trace", help="trace .npz written by run_open_loop.py --trace")
    ap.add_argument("--strip", help="PNG strip to write")
    ap.add_argument("--frames", type=int, default=6, help="frames in the strip (default 6)")
    ap.add_argument("--gif", help="GIF to write")
    ap.add_argument("--mp4", help="MP4 to write (needs imageio-ffmpeg)")
    ap.add_argument("--plots", help="directory for zmp.png, timeseries.png and trajectories.png")
    ap.add_argument("--view", choices=["side", "front", "oblique"], default="side")
    ap.add_argument("--distance", type=float, default=0.75, help="camera distance, m")
    ap.add_argument("--width", type=int, default=480)
    ap.add_argument("--height", type=int, default=360)
    ap.add_argument("--fps", type=float, default=10.0, help="animation frames per second")
    ap.add_argument("--speed", type=float, default=2.0, help="animation speed-up over sim time")
    ap.add_argument("--max-frames", type=int, default=300)
    ap.add_argument("--sites", action="store_true", help="show sole and sensor sites")
    ap.add_argument("--from", dest="t_from", type=float, default=float("-inf"), metavar="S",
                    help="strip/animation from this sim time on")
    ap.add_argument("--to", dest="t_to", type=float, default=float("inf"), metavar="S",
                    help="strip/animation up to this sim time")
    args = ap.parse_args(argv)
    if not (args.strip or args.gif or args.mp4 or args.plots):
        ap.error("nothing to do: give --strip, --gif, --mp4 and/or --plots")
    if args.frames < 1 or args.fps <= 0 or args.speed <= 0 or args.max_frames < 1:
        ap.error("--frames, --fps, --speed and --max-frames must be positive")
    try:
        tr = _load_trace(args.trace)
    except BadInput as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    written = []
    if args.plots:
        from ptasim import plots
        out = Path(args.plots)
        out.mkdir(parents=True, exist_ok=True)
        plots.zmp_figure(tr, out / "zmp.png")
        plots.timeseries_figure(tr, out / "timeseries.png")
        plots.trajectories_figure(tr, out / "trajectories.png")
        written += [str(out / n) for n in ("zmp.png", "timeseries.png", "trajectories.png")]
    if args.strip or args.gif or args.mp4:
        os.environ.setdefault("MUJOCO_GL", "egl")
        try:
            written += render(tr, args)
        except BadInput as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except Exception as exc:
            if os.environ.get("MUJOCO_GL") == "egl" and not os.environ.get("_PTASIM_RENDER_RETRY"):
                print(f"note: EGL rendering failed ({exc}); retrying with osmesa", file=sys.stderr)
                env = dict(os.environ, MUJOCO_GL="osmesa", PYOPENGL_PLATFORM="osmesa",
                           _PTASIM_RENDER_RETRY="1")
                argv2 = list(argv if argv is not None else sys.argv[1:])
                # re-run only the rendering part in a fresh process (GL backends cannot switch)
                if args.plots:
                    i = argv2.index("--plots")
                    del argv2[i:i + 2]
                r = subprocess.run([sys.executable, __file__, *argv2], env=env, timeout=1200)
                return 0 if r.returncode == 0 else 3
            print(f"error: cannot render: {exc}", file=sys.stderr)
            return 3
    for w in written:
        print(f"wrote {w}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
