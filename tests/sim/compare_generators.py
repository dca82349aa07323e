#!/usr/bin/env python3
"""The paper's comparison (Tables 2 and 3) in the simulator: PTA and the four comparison
systems (`gait.generator`) on the same robot, scenarios and metrics, each run closed loop with
the real node through tests/sim/run_scenario, one simulation at a time.

  .venv/bin/python tests/sim/compare_generators.py sweep --out target/comparison/sweep
  .venv/bin/python tests/sim/compare_generators.py run --out docs/comparison/reports
  .venv/bin/python tests/sim/compare_generators.py table docs/comparison/reports

`sweep`: the flat-ground tuning of every baseline (SWEEP below: a few settings each, `flat`
scenario, 20 steps); one line per run, DIR/sweep.json, the README's sweep table, and the
choice: among the settings that cross (the simulator's ground truth), the lowest median
touchdown velocity of the sole (the paper's m7 velocity), ties by the lower mean F_R; if none
crosses, the most true steps. `run`: every generator with its chosen settings (TUNED, the
sweep's choices) on SCENARIOS, reports GEN-SCENARIO.json (trimmed to what the tables and a
reader need, see `trim`; the full reports and node logs under --work), then the table. A walk
the node refuses at start-up (its parameter check) is a result too: the report holds the
refusal. `table`: the table from such reports, as the README shows it between its COMPARISON
markers (tests/sim/test_sim_compare.py checks that). `fig12`: the paper's Fig. 12 (PTA and
Park on paper-exp2) from the traces of `run --traces`.

Definitions (reports' touchdown events, tests/sim/ptasim/report.py):
- m7 velocity: the sole's downward speed over the last physics step (1 ms) before a touchdown's
  first contact (`touchdown_velocity_mps`).
- F_R: the sole's largest normal force within the first 20 ms after that contact
  (`impact_force_n`, contact_state.impact_transient_s), before the node's weight transfer loads
  the foot: the impact itself. The paper's Table 2 F_R is the impact model's (its Eq. 7), its
  Table 3 F_R a force-sensing-resistor reading at the left foot's impacts (mean of 20).
- peak force: the largest normal force within 100 ms (`peak_force_n`), the weight starting to
  come onto the foot included (the README results table's figure).
- Means and medians over every touchdown the simulator counted before the run ended (for a run
  that fell: before the fall). "x PTA": the figure over PTA's on the same scenario.
MuJoCo contact solref (0.005 s, 1.0): the newtons depend on it; compare the ratios.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
RUN_SCENARIO = HERE / "run_scenario"

GENERATORS = ["pta", "ohishi_ipm", "kajita_preview", "park_gcipm", "vanderpol"]
NAMES = {"pta": "PTA", "ohishi_ipm": "IPM Ohishi", "kajita_preview": "IPM Kajita (preview)",
         "park_gcipm": "IPM Park (GCIPM)", "vanderpol": "Van der Pol oscillator"}
SCENARIOS = ["flat", "paper-exp1", "paper-exp2"]

# The flat-ground sweep: per baseline, the settings of the parameter its model leaves open
# (PTA's are the defaults the project tuned before: one run, the reference).
SWEEP: dict[str, list[dict]] = {
    "pta": [{}],
    "ohishi_ipm": [{"gait.pendulum_height": h} for h in (0.2, 0.3)],
    "kajita_preview": [{"gait.preview_horizon": p} for p in (0.8, 1.6)],
    "park_gcipm": [{"gait.pendulum_height": h} for h in (0.136, 0.2, 0.3)],
    "vanderpol": [{"gait.vanderpol_mu": m} for m in (1.0, 3.0)]
    + [{"gait.vanderpol_mu": m, "gait.pendulum_offset_y": y, "command.max_lateral_step": 0.0}
       for m, y in ((3.0, -0.01), (6.0, -0.01), (3.0, -0.02), (2.0, -0.01), (3.0, -0.005))],
}

# The sweep's choices (README "Comparison systems": the sweep's lines and why).
TUNED: dict[str, dict] = {
    "pta": {},
    "ohishi_ipm": {"gait.pendulum_height": 0.3},
    "kajita_preview": {"gait.preview_horizon": 1.6},
    "park_gcipm": {"gait.pendulum_height": 0.3},
    "vanderpol": {"gait.vanderpol_mu": 3.0, "gait.pendulum_offset_y": -0.01,
                  "command.max_lateral_step": 0.0},
}

# The paper's figures (real robot; Table 2: experiment 1, Table 3: experiment 2, left foot).
PAPER = {
    "paper-exp1": {"pta": (3.17, 0.11), "ohishi_ipm": (9.51, 0.821),
                   "kajita_preview": (10.44, 0.902), "park_gcipm": (8.82, 0.711),
                   "vanderpol": (13.71, 1.05)},
    "paper-exp2": {"pta": (None, 0.201), "park_gcipm": (None, 0.717)},
}

BEGIN = "<!-- COMPARISON_BEGIN (tests/sim/compare_generators.py) -->"
END = "<!-- COMPARISON_END -->"


def node_args(generator: str, settings: dict) -> list[str]:
    out = ["-p", f"gait.generator:={generator}"]
    for k, v in settings.items():
        out += ["-p", f"{k}:={v}"]
    return out


def run_one(scenario: str, generator: str, settings: dict, report: Path,
            binary: str | None, trace: Path | None = None) -> dict | None:
    cmd = [str(RUN_SCENARIO), scenario, "--report", str(report)]
    if trace is not None:
        cmd += ["--trace", str(trace)]
    cmd += [f"--node-arg={a}" for a in node_args(generator, settings)]
    if binary:
        cmd += ["--binary", binary]
    if report.exists():
        report.unlink()
    w = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - w
    comparison = {"generator": generator, "settings": settings,
                  "command": " ".join(["tests/sim/run_scenario", *cmd[1:]]).replace(
                      f"{ROOT}/", ""),
                  "wall_s": round(wall, 1)}
    if not report.exists():
        err = (p.stderr.strip().splitlines()[-1:] or ["no report"])[0]
        print(f"  {generator} {scenario}: run failed (exit {p.returncode}): {err}",
              file=sys.stderr, flush=True)
        if p.returncode != 3 or "is not possible" not in err:
            return None
        # The node refused the walk at start-up (its parameter check): a result, kept.
        return {"scenario": scenario, "refused": err.split(" (overrides in effect")[0],
                "comparison": comparison}
    rep = json.loads(report.read_text())
    rep["comparison"] = comparison
    return rep


def figures(rep: dict) -> dict:
    """The comparison's figures of one report (see the module's definitions)."""
    if "refused" in rep:
        return {"ending": "refused", "steps": 0, "required": None, "fall_time_s": None,
                "touchdowns": 0, "v_median": None, "v_max": None, "fr_mean": None,
                "fr_left_mean": None, "peak_mean": None}
    ev = rep["touchdown_events"]
    v = [x for x in rep["touchdown_velocity_mps"] if x is not None]
    fr = [e["impact_force_n"] for e in ev if e.get("impact_force_n") is not None]
    fr_left = [e["impact_force_n"] for e in ev
               if e["foot"] == "left" and e.get("impact_force_n") is not None]
    peak = [e["peak_force_n"] for e in ev if e["peak_force_n"] is not None]
    truth = rep["truth"]
    return {
        "ending": truth["ending"],
        "steps": truth["steps"],
        "required": rep["command"]["steps"],
        "fall_time_s": rep["fall_time_s"],
        "touchdowns": len(v),
        "v_median": statistics.median(v) if v else None,
        "v_max": max(v) if v else None,
        "fr_mean": statistics.mean(fr) if fr else None,
        "fr_left_mean": statistics.mean(fr_left) if fr_left else None,
        "peak_mean": statistics.mean(peak) if peak else None,
    }


def trim(rep: dict) -> dict:
    """What the committed reports keep: the figures' sources and the run's identity (the full
    report has every sample-level list; a run regenerates it)."""
    keep = ("scenario", "steps_completed", "touchdowns", "fell", "fall_time_s", "fall_reason",
            "touchdown_velocity_mps", "touchdown_peak_force_ratio", "touchdown_events",
            "zmp_inside_fraction_single_support", "zmp_min_margin_single_support_m",
            "contact_settings", "contact_state_settings", "node_parameters", "command",
            "sim_time_s", "comparison", "definitions")
    if "refused" in rep:
        return rep
    out = {k: rep[k] for k in keep if k in rep}
    t = rep["truth"]
    out["truth"] = {k: t[k] for k in ("ending", "steps", "peak_tilt_rad", "forward_progress_m",
                                      "lateral_drift_m", "yaw_drift_rad") if k in t}
    return out


def _f(x, fmt: str) -> str:
    return "-" if x is None else format(x, fmt)


def _ratio(x, ref) -> str:
    if x is None or ref is None or ref == 0:
        return "-"
    return f"{x / ref:.2f}"


def _paper(scenario: str, generator: str) -> str:
    p = PAPER.get(scenario, {})
    if generator not in p:
        return "-"
    v, fr = p[generator]
    ref = p.get("pta")
    parts = []
    if v is not None:
        parts.append(f"{v:g} cm/s (x{v / ref[0]:.2f})")
    if fr is not None:
        parts.append(f"{fr:g} N (x{fr / ref[1]:.2f})")
    return ", ".join(parts)


HEADER = [
    "| scenario | generator | ending (true steps) | m7 velocity, median (max) | x PTA |"
    " F_R, mean (left foot) | x PTA | peak force, mean | x PTA | paper: m7 velocity, F_R (x PTA) |",
    "|---|---|---|---|---|---|---|---|---|---|",
]


def rows(reports: dict[tuple[str, str], dict]) -> list[str]:
    out = []
    for s in SCENARIOS:
        ref = figures(reports[(s, "pta")]) if (s, "pta") in reports else {}
        for g in GENERATORS:
            if (s, g) not in reports:
                continue
            f = figures(reports[(s, g)])
            if f["ending"] == "refused":
                why = reports[(s, g)]["refused"].split("is not possible: ", 1)[-1]
                ending = f"refused by the node's start-up check: {why}"
            elif f["ending"] == "fell":
                ending = f"**fell** at {f['fall_time_s']:.1f} s ({f['steps']}/{f['required']})"
            else:
                ending = f"{f['ending']} ({f['steps']}/{f['required']})"
            vel = (f"{f['v_median'] * 100:.2f} cm/s ({f['v_max'] * 100:.2f})"
                   if f["v_median"] is not None else "-")
            fr = (f"{f['fr_mean']:.2f} N ({_f(f['fr_left_mean'], '.2f')})"
                  if f["fr_mean"] is not None else "-")
            out.append(
                f"| `{s}` | {NAMES[g]} | {ending} | {vel} | {_ratio(f['v_median'], ref.get('v_median'))} | "
                f"{fr} | {_ratio(f['fr_mean'], ref.get('fr_mean'))} | {_f(f['peak_mean'], '.2f')}{' N' if f['peak_mean'] is not None else ''} | "
                f"{_ratio(f['peak_mean'], ref.get('peak_mean'))} | {_paper(s, g)} |")
    return out


def table(reports: dict[tuple[str, str], dict]) -> str:
    return "\n".join([BEGIN, *HEADER, *rows(reports), END])


def readme_section(text: str) -> str | None:
    """The marked section of a README text (markers included), or None."""
    i, j = text.find(BEGIN), text.find(END)
    if i < 0 or j < i:
        return None
    return text[i:j + len(END)]


def load_dir(d: Path) -> dict[tuple[str, str], dict]:
    reports = {}
    for s in SCENARIOS:
        for g in GENERATORS:
            p = d / f"{g}-{s}.json"
            if p.exists():
                reports[(s, g)] = json.loads(p.read_text())
    return reports


def sweep_line(g: str, settings: dict, rep: dict | None) -> str:
    label = ", ".join(f"{k}={v}" for k, v in settings.items()) or "defaults"
    if rep is None or "refused" in rep:
        return f"{g:15s} {label:32s} " + ("refused" if rep else "run failed")
    f = figures(rep)
    return (f"{g:15s} {label:32s} {f['ending']:8s} {f['steps']:2d}/{f['required']} steps"
            f"  v median {_f(f['v_median'] and f['v_median'] * 100, '5.2f')} cm/s"
            f"  F_R {_f(f['fr_mean'], '5.2f')} N  peak {_f(f['peak_mean'], '5.2f')} N")


def sweep_table(summary: dict) -> str:
    """The sweep's runs (a sweep.json) as the README's table."""
    out = ["| generator | setting | ending (true steps) | m7 velocity, median | F_R, mean | chosen |",
           "|---|---|---|---|---|---|"]
    for g in GENERATORS:
        if g not in summary:
            continue
        for run in summary[g]["runs"]:
            label = ", ".join(f"`{k.split('.', 1)[1]}` {v}" for k, v in run["settings"].items())
            f = run["figures"]
            chosen = "**yes**" if run["settings"] == summary[g]["choice"] else ""
            if f is None or f["ending"] == "refused":
                out.append(f"| {NAMES[g]} | {label or 'defaults'} | refused by the node's "
                           f"start-up check | - | - | {chosen} |")
                continue
            v = _f(f["v_median"] and f["v_median"] * 100, ".2f")
            out.append(f"| {NAMES[g]} | {label or 'defaults'} | {f['ending']} "
                       f"({f['steps']}/{f['required']}) | {v} cm/s | {_f(f['fr_mean'], '.2f')} N "
                       f"| {chosen} |")
    return "\n".join(out)


def choose(results: list[tuple[dict, dict | None]]) -> dict | None:
    """The sweep's choice: a setting that crosses, with the lowest median touchdown velocity
    (ties: lower mean F_R); when none crosses, the one with the most true steps (then the same
    order). None when no setting ran (all refused by the node)."""
    ran = [(s, figures(r)) for s, r in results if r is not None and "refused" not in r]
    if not ran:
        return None
    return min(ran, key=lambda x: (x[1]["ending"] != "crossed", -x[1]["steps"],
                                   x[1]["v_median"] if x[1]["v_median"] is not None else 1e9,
                                   x[1]["fr_mean"] or 0.0))[0]


FIG12 = ("pta", "park_gcipm")


def fig12(traces: Path, out: Path) -> int:
    """The measured ZMP over the footprints on paper-exp2, PTA above Park (the paper's Fig. 12
    a and b), one PNG."""
    import numpy as np
    from PIL import Image
    from ptasim import plots
    parts = []
    for g in FIG12:
        p = traces / f"{g}-paper-exp2.npz"
        if not p.exists():
            print(f"compare_generators.py: no trace {p} (run `run --traces {traces}`)",
                  file=sys.stderr)
            return 2
        png = traces / f"{g}-paper-exp2.zmp.png"
        with np.load(p, allow_pickle=False) as z:
            tr = {k: z[k] for k in z.files}
        plots.zmp_figure(tr, png, title=f"{NAMES[g]}, paper-exp2 (simulation): "
                                         "measured ZMP over the footprints")
        parts.append(Image.open(png).convert("RGB"))
    w = max(im.width for im in parts)
    canvas = Image.new("RGB", (w, sum(im.height for im in parts)), "white")
    y = 0
    for im in parts:
        canvas.paste(im, (0, y))
        y += im.height
    out.parent.mkdir(parents=True, exist_ok=True)
    canvas.save(out, optimize=True)
    print(f"wrote {out}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("sweep", "run"):
        sp = sub.add_parser(name)
        sp.add_argument("--out", required=True)
        sp.add_argument("--generators", nargs="+", choices=GENERATORS, default=GENERATORS)
        sp.add_argument("--binary")
    sub.choices["sweep"].add_argument("--reuse", action="store_true",
                                      help="keep the reports in DIR made with the same settings")
    sub.choices["run"].add_argument("--work", default=str(ROOT / "target" / "comparison" / "runs"),
                                    help="full reports and node logs (default target/comparison/runs)")
    sub.choices["run"].add_argument("--reuse", action="store_true",
                                    help="keep the reports in --out made with the same settings")
    sub.choices["run"].add_argument("--scenarios", nargs="+", choices=SCENARIOS,
                                    default=SCENARIOS)
    sub.choices["run"].add_argument(
        "--traces", help="also write DIR/GEN-paper-exp2.npz of PTA and Park (for `fig12`)")
    fp = sub.add_parser("fig12", help="the paper's Fig. 12 from the traces of `run --traces`")
    fp.add_argument("traces")
    fp.add_argument("--out", required=True, help="PNG to write (PTA above, Park below)")
    tp = sub.add_parser("table")
    tp.add_argument("dir")
    args = ap.parse_args(argv)
    if args.cmd == "table":
        reports = load_dir(Path(args.dir))
        if not reports:
            print(f"compare_generators.py: no GENERATOR-SCENARIO.json reports in {args.dir}",
                  file=sys.stderr)
            return 2
        print(table(reports))
        return 0
    if args.cmd == "fig12":
        return fig12(Path(args.traces), Path(args.out))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.cmd == "sweep":
        summary = {}
        for g in args.generators:
            results = []
            for i, settings in enumerate(SWEEP[g]):
                p = out / f"sweep-{g}-{i}.json"
                old = json.loads(p.read_text()) if args.reuse and p.exists() else None
                if old is not None and old.get("comparison", {}).get("settings") == settings:
                    rep = old
                else:
                    rep = run_one("flat", g, settings, p, args.binary)
                    if rep is not None:
                        p.write_text(json.dumps(trim(rep), indent=1) + "\n")
                results.append((settings, rep))
                print(sweep_line(g, settings, rep), flush=True)
            best = choose(results)
            print(f"{g:15s} choice: {best if best is not None else 'none ran'}", flush=True)
            summary[g] = {"runs": [{"settings": s, "figures": figures(r) if r else None,
                                    "refused": r.get("refused") if r else None}
                                   for s, r in results], "choice": best}
        sp = out / "sweep.json"
        merged = json.loads(sp.read_text()) if sp.exists() else {}
        merged.update(summary)
        sp.write_text(json.dumps(merged, indent=1) + "\n")
        print(sweep_table(merged))
        return 0
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    for s in args.scenarios:
        for g in args.generators:
            p = out / f"{g}-{s}.json"
            old = json.loads(p.read_text()) if args.reuse and p.exists() else None
            if old is not None and old.get("comparison", {}).get("settings") == TUNED[g]:
                print(f"  {g} {s}: kept", flush=True)
                continue
            trace = None
            if args.traces and ((s == "paper-exp2" and g in FIG12)
                                or (s == "flat" and g == "vanderpol")):
                Path(args.traces).mkdir(parents=True, exist_ok=True)
                trace = Path(args.traces) / f"{g}-{s}.npz"
            rep = run_one(s, g, TUNED[g], work / f"{g}-{s}.json", args.binary, trace)
            if rep is None:
                return 3
            p.write_text(json.dumps(trim(rep), indent=1) + "\n")
            print(f"  {g} {s}: {figures(rep)['ending']}, {rep['comparison']['wall_s']} s",
                  flush=True)
    print(table(load_dir(out)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
