#!/usr/bin/env python3
"""Print the key figures of one or more run reports (run_open_loop.py / run_scenario) as text:

  summarize.py out/flat.json out/paper-exp1.json [--events]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys


def _fmt(x, scale=1.0, nd=1):
    return "-" if x is None else f"{x * scale:.{nd}f}"


def summary_lines(rep: dict, events: bool = False) -> list[str]:
    v = [x for x in rep["touchdown_velocity_mps"] if x is not None]
    r = [x for x in rep["touchdown_peak_force_ratio"] if x is not None]
    tr = rep["tracking_error"]
    out = [f"== {rep['scenario']} ({rep.get('driver', '?')}): "
           f"steps {rep['steps_completed']}"
           + (f"/{rep['plan_summary']['steps']} planned" if "plan_summary" in rep else "")
           + (f"; FELL at {rep['fall_time_s']:.2f} s ({rep['fall_reason']})" if rep["fell"]
              else "; no fall")
           + f"; sim {rep['sim_time_s']:.1f} s in {rep['wall_time_s']:.1f} s wall"]
    if v:
        out.append(f"   touchdown vz cm/s: median {statistics.median(v) * 100:.2f}, "
                   f"min {min(v) * 100:.2f}, max {max(v) * 100:.2f}; peak force / weight: "
                   f"median {statistics.median(r):.2f}, max {max(r):.2f} "
                   f"(solref {rep['contact_settings']['solref']})")
    out.append(f"   ZMP from sensors: inside {_fmt(rep['zmp_inside_fraction'], 100)} % "
               f"(single support {_fmt(rep.get('zmp_inside_fraction_single_support'), 100)} %), "
               f"min margin {_fmt(rep['zmp_min_margin_m'], 1000)} mm "
               f"(single support {_fmt(rep.get('zmp_min_margin_single_support_m'), 1000)} mm)")
    out.append(f"   true contact CoP:  inside {_fmt(rep['contact_cop_inside_fraction'], 100)} % "
               f"(single support {_fmt(rep.get('contact_cop_inside_fraction_single_support'), 100)} %), "
               f"min margin {_fmt(rep['contact_cop_min_margin_m'], 1000)} mm "
               f"(single support {_fmt(rep.get('contact_cop_min_margin_single_support_m'), 1000)} mm)")
    out.append(f"   tracking rms {_fmt(tr['rms_rad'], 1, 4)} rad, max {_fmt(tr['max_abs_rad'], 1, 4)} rad; "
               f"max joint speed {_fmt(rep.get('max_joint_speed_radps'), 1, 2)} rad/s "
               f"({rep.get('max_joint_speed_joint')}); sensor CoP clipped "
               + ", ".join(f"{k} {v * 100:.0f} %" for k, v in rep["sensor_cop_clipped_fraction"].items())
               + (f"; first non-foot ground contact {rep['first_nonfoot_ground_contact_s']:.2f} s"
                  if rep.get("first_nonfoot_ground_contact_s") is not None else ""))
    if "node" in rep:
        n = rep["node"]
        out.append(f"   node: ticks answered {n.get('ticks_answered')}, states {n.get('states_received')}, "
                   f"touchdowns detected {n.get('touchdowns_detected')}, sensors_live "
                   f"{_fmt(n.get('sensors_live_fraction'), 100)} %")
    if events:
        for e in rep["touchdown_events"]:
            out.append(f"     {e['foot']:5s} t {e['t_contact_s']:7.3f} vz {-e['vz_mps'] * 100:5.2f} cm/s "
                       f"|v| {e['speed_mps'] * 100:5.2f} cm/s peak {e['peak_force_n']:5.1f} N "
                       f"at x {e['sole_xy_m'][0]:.3f} y {e['sole_xy_m'][1]:.3f} z {e['sole_z_m'] * 1000:.1f} mm"
                       + (f", apex {e['apex_z_m'] * 1000:.1f} mm" if e.get("apex_z_m") is not None else ""))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reports", nargs="+")
    ap.add_argument("--events", action="store_true", help="one line per touchdown")
    args = ap.parse_args(argv)
    rc = 0
    for p in args.reports:
        try:
            rep = json.load(open(p))
            print("\n".join(summary_lines(rep, args.events)))
        except (OSError, json.JSONDecodeError, KeyError) as exc:
            print(f"error: {p}: {exc}", file=sys.stderr)
            rc = 2
    return rc


if __name__ == "__main__":
    sys.exit(main())
