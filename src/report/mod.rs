//! `pta_walker report BAG --out DIR`: plots and a summary of a bag recorded by the node.
//!
//! Reads the bag front to back ([`BagStream`]: a truncated bag reports up to its last complete
//! chunk) and writes into DIR:
//! * `hip_feet.png`: the Cartesian targets of the hip (base_link) and both soles over time, x,
//!   y and z (as the paper's Fig. 8), from `~/state`;
//! * `joints.png`: the joint angles of both legs over time (the first point of every
//!   `joint_trajectory` window);
//! * `zmp.png`: the measured and the model ZMP paths over the support polygons (as Fig. 10):
//!   the sole rectangles from the URDF at every place a foot stood;
//! * `margin.png`: the stability margin (measured and model) over time, touchdowns marked;
//! * `summary.json` and `summary.md`: the figures of the simulator's report that a bag has
//!   (steps, touchdowns, ZMP inside share and minimum margin, sensors live, rejected messages,
//!   control-loop rate and lateness from `/diagnostics`, recorder counters).
//!
//! Definitions (also in `summary.json` under `definitions`):
//! - A tick is one `~/state` message; t is seconds since the first one.
//! - Measured ZMP margin: `stability_margin` of the ticks with `sensors_live` (the node's
//!   signed distance of the centre of pressure to the support polygon, positive inside);
//!   model margin: `model_margin` of every tick.
//! - Touchdown: the end of a single-support phase (the first tick of the next phase). Its time
//!   is the tick at which `swing_contact` came on (after being off, and after
//!   `contact.min_swing_fraction` of the planned swing), else the phase's end. Kind: `early`
//!   (the phase ended before its planned duration: contact cut the swing short), `on_time`
//!   (it ended within a control period of the plan), `late` (it outlasted the plan and ended
//!   with the swing sole loaded to `contact.touchdown_force` in the recorded foot pressure),
//!   `no_contact` (outlasted, unloaded: the descent reached its bound), `timed` (sensors not
//!   live: open loop). steps_completed = touchdowns.
//! - Footprint: a stretch of ticks over which a foot in support kept its target position.

mod data;
mod plot;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use crate::msgs::{from_wire_bytes, DiagnosticArray, FootPressure, JointTrajectory, WalkState};
use crate::replay::{RecordedSetup, ReplayError};
use crate::ros::runtime::{RECORD_METADATA, RECORD_PARAM_CHANGE};
use rosbag2_mcap::{BagRecord, BagStream, StreamEnd};

pub use data::{BagData, Footprint, ReportError, SoleForces, StateSample, TouchdownEvent};
pub use plot::PLOTS;

fn finite_or(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

/// Reads what the report needs.
pub fn read_bag(path: &Path) -> Result<(RecordedSetup, BagData, StreamEnd), ReportError> {
    let mut stream = BagStream::open(path)?;
    let mut setup = None;
    let mut d = BagData::default();
    let mut t0: Option<u64> = None;
    // Messages before the first tick (diagnostics) are timed against the first log time.
    while let Some(rec) = stream.next_record()? {
        match rec {
            BagRecord::Channel { .. } => {}
            BagRecord::Metadata { name, map } => {
                if name == RECORD_METADATA && setup.is_none() {
                    setup = Some(RecordedSetup::from_metadata(&map, path)?);
                } else if name.starts_with(RECORD_PARAM_CHANGE) {
                    d.parameter_changes += 1;
                }
            }
            BagRecord::Message {
                topic,
                log_time,
                data,
                ..
            } => {
                let Some(s) = setup.as_ref() else {
                    return Err(ReplayError::Bag {
                        path: path.to_path_buf(),
                        reason: format!(
                            "a message ({topic}) before the {RECORD_METADATA} metadata record: \
                             not a bag recorded by pta_walker"
                        ),
                    }
                    .into());
                };
                *d.counts.entry(topic.to_string()).or_default() += 1;
                let base = *t0.get_or_insert(log_time);
                let t = (log_time as i128 - base as i128) as f64 * 1e-9;
                let tp = &s.topics;
                let side = if *topic == tp.foot_left {
                    Some(0)
                } else if *topic == tp.foot_right {
                    Some(1)
                } else {
                    None
                };
                if let Some(side) = side {
                    match from_wire_bytes::<FootPressure>(&data) {
                        Ok(m) => {
                            let sum = m.forces.iter().sum::<f64>();
                            let v = &mut d.forces[side];
                            match v.last_mut() {
                                Some(last) if last.0 == t => last.1 = sum,
                                _ => v.push((t, sum)),
                            }
                        }
                        Err(_) => d.undecodable += 1,
                    }
                } else if *topic == tp.state {
                    match from_wire_bytes::<WalkState>(&data) {
                        Ok(m) => d.states.push(state_sample(t, &m)),
                        Err(_) => d.undecodable += 1,
                    }
                } else if *topic == tp.joint_trajectory {
                    match from_wire_bytes::<JointTrajectory>(&data) {
                        Ok(m) => {
                            if d.joint_names.is_empty() {
                                d.joint_names = m.joint_names.clone();
                            }
                            if let Some(p) = m.points.first() {
                                d.joints.push((
                                    t + p.time_from_start.as_secs_f64(),
                                    p.positions.clone(),
                                ));
                            }
                        }
                        Err(_) => d.undecodable += 1,
                    }
                } else if *topic == tp.diagnostics {
                    match from_wire_bytes::<DiagnosticArray>(&data) {
                        Ok(m) => d.diagnostics.push((t, m)),
                        Err(_) => d.undecodable += 1,
                    }
                }
            }
        }
    }
    d.first_ns = t0;
    let end = stream.end().clone();
    let setup = setup.ok_or_else(|| ReplayError::Bag {
        path: path.to_path_buf(),
        reason: format!(
            "no {RECORD_METADATA} metadata record ({}): not a bag recorded by pta_walker",
            end.describe()
        ),
    })?;
    Ok((setup, d, end))
}

fn state_sample(t: f64, m: &WalkState) -> StateSample {
    let p3 = |p: &crate::msgs::Point| [p.x, p.y, p.z];
    StateSample {
        t,
        phase: m.phase,
        support: m.support,
        step: m.step_index,
        time_in_phase: m.time_in_phase,
        phase_duration: m.phase_duration,
        live: m.sensors_live,
        contact: m.swing_contact,
        zmp_measured: [m.zmp_measured.x, m.zmp_measured.y],
        zmp_model: [m.zmp_model.x, m.zmp_model.y],
        margin: m.stability_margin,
        model_margin: m.model_margin,
        hip: p3(&m.hip_target),
        feet: [p3(&m.left_foot_target), p3(&m.right_foot_target)],
    }
}

fn force_at(series: &[(f64, f64)], t: f64) -> Option<f64> {
    let i = series.partition_point(|(ts, _)| *ts <= t + 1e-9);
    i.checked_sub(1).map(|i| series[i].1)
}

/// Touchdowns: the ends of the single-support phases (module docs).
pub fn touchdowns(
    states: &[StateSample],
    forces: &SoleForces,
    period: f64,
    params: &pta_core::Params,
) -> Vec<TouchdownEvent> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < states.len() {
        let s = states[i];
        if s.phase != WalkState::PHASE_SINGLE_SUPPORT {
            i += 1;
            continue;
        }
        let start = i;
        while i < states.len()
            && states[i].phase == WalkState::PHASE_SINGLE_SUPPORT
            && states[i].step == s.step
        {
            i += 1;
        }
        if i == states.len() {
            break; // still swinging when the recording ended
        }
        let swing = match s.support {
            WalkState::SUPPORT_LEFT => 1,
            WalkState::SUPPORT_RIGHT => 0,
            _ => continue,
        };
        let phase = &states[start..i];
        let last = phase[phase.len() - 1];
        let end_t = states[i].t;
        let planned = last.phase_duration;
        let elapsed = last.time_in_phase + (end_t - last.t);
        // Touchdown detection needs the swing sole unloaded first (lift-off), then loaded
        // again after the minimum share of the swing; the tick that detects it may already
        // be the next phase's.
        let min_t = params.contact.min_swing_fraction * planned;
        let edge = phase
            .windows(2)
            .find(|w| !w[0].contact && w[1].contact && w[1].time_in_phase >= min_t)
            .map(|w| w[1]);
        let loaded =
            force_at(&forces[swing], end_t).is_some_and(|f| f >= params.contact.touchdown_force);
        let kind = if !last.live {
            "timed"
        } else if elapsed < planned - 1e-6 {
            "early"
        } else if elapsed > planned + period + 1e-6 {
            if loaded || edge.is_some() {
                "late"
            } else {
                "no_contact"
            }
        } else {
            "on_time"
        };
        let (t, at) = match edge {
            Some(e) => (e.t, e.time_in_phase),
            None => (end_t, elapsed),
        };
        out.push(TouchdownEvent {
            foot: ["left", "right"][swing],
            t_s: t,
            kind,
            step: s.step,
            time_in_swing_s: at,
            planned_swing_s: planned,
        });
    }
    out
}

/// The places the feet stood (module docs), as sole rectangles in odom.
pub fn footprints(states: &[StateSample], setup: &RecordedSetup) -> Vec<Footprint> {
    let mut out = Vec::new();
    for side in 0..2 {
        let sole = setup.model.legs[side].sole;
        let in_support = |s: &StateSample| {
            s.support == WalkState::SUPPORT_BOTH
                || (side == 0 && s.support == WalkState::SUPPORT_LEFT)
                || (side == 1 && s.support == WalkState::SUPPORT_RIGHT)
        };
        let mut last: Option<[f64; 3]> = None;
        for s in states.iter().filter(|s| in_support(s)) {
            let p = s.feet[side];
            let moved = last.is_none_or(|q| {
                (q[0] - p[0]).abs() > 1e-4
                    || (q[1] - p[1]).abs() > 1e-4
                    || (q[2] - p[2]).abs() > 1e-4
            });
            if moved && p.iter().all(|v| v.is_finite()) {
                out.push(Footprint {
                    side,
                    rect: [
                        p[0] + sole.min_x,
                        p[0] + sole.max_x,
                        p[1] + sole.min_y,
                        p[1] + sole.max_y,
                    ],
                });
            }
            last = Some(p);
        }
    }
    out
}

fn diag_value<'a>(arr: &'a DiagnosticArray, status_suffix: &str, key: &str) -> Option<&'a str> {
    arr.status
        .iter()
        .find(|s| s.name.ends_with(status_suffix))?
        .values
        .iter()
        .find(|kv| kv.key == key)
        .map(|kv| kv.value.as_str())
}

fn diag_f64(arr: &DiagnosticArray, status_suffix: &str, key: &str) -> Option<f64> {
    diag_value(arr, status_suffix, key)?.parse().ok()
}

/// Share of `margins` at or above zero and their minimum, over the finite ones.
fn inside_stats(margins: impl Iterator<Item = f64>) -> (Option<f64>, Option<f64>, usize) {
    let m: Vec<f64> = margins.filter(|v| v.is_finite()).collect();
    if m.is_empty() {
        return (None, None, 0);
    }
    let inside = m.iter().filter(|v| **v >= 0.0).count() as f64 / m.len() as f64;
    let min = m.iter().copied().fold(f64::INFINITY, f64::min);
    (Some(inside), Some(min), m.len())
}

/// The summary (`summary.json`).
pub fn summary(
    bag: &Path,
    setup: &RecordedSetup,
    d: &BagData,
    end: &StreamEnd,
    events: &[TouchdownEvent],
) -> Value {
    let st = &d.states;
    let n = st.len();
    let duration = st.last().map_or(0.0, |s| s.t) - st.first().map_or(0.0, |s| s.t);
    let (zin, zmin, zn) = inside_stats(st.iter().filter(|s| s.live).map(|s| s.margin));
    let (min_in, min_min, mn) = inside_stats(st.iter().map(|s| s.model_margin));
    let live = if n > 0 {
        Some(st.iter().filter(|s| s.live).count() as f64 / n as f64)
    } else {
        None
    };
    let last_diag = d.diagnostics.last().map(|(_, a)| a);
    let walker_counter = |key: &str| -> Value {
        last_diag
            .and_then(|a| diag_f64(a, ": walker", key))
            .map_or(Value::Null, |v| json!(v as u64))
    };
    let tp = &setup.topics;
    let undecodable = |topic: &str| -> Value {
        last_diag
            .and_then(|a| diag_f64(a, ": inputs", &format!("{topic}.undecodable")))
            .map_or(Value::Null, |v| json!(v as u64))
    };
    // control loop: windows with ticks
    let loops: Vec<&DiagnosticArray> = d
        .diagnostics
        .iter()
        .map(|(_, a)| a)
        .filter(|a| diag_f64(a, ": control loop", "window_ticks").unwrap_or(0.0) > 0.0)
        .collect();
    let rates: Vec<f64> = loops
        .iter()
        .filter_map(|a| diag_f64(a, ": control loop", "rate_achieved_hz"))
        .collect();
    let max_of = |key: &str| -> Value {
        let v = loops
            .iter()
            .filter_map(|a| diag_f64(a, ": control loop", key))
            .fold(f64::NEG_INFINITY, f64::max);
        finite_or(v)
    };
    let last_loop = |key: &str| -> Value {
        last_diag
            .and_then(|a| diag_f64(a, ": control loop", key))
            .map_or(Value::Null, finite_or)
    };
    let last_count = |key: &str| -> Value {
        last_diag
            .and_then(|a| diag_f64(a, ": control loop", key))
            .map_or(Value::Null, |v| json!(v as u64))
    };
    let recording = |key: &str| -> Value {
        last_diag
            .and_then(|a| diag_f64(a, ": recording", key))
            .map_or(Value::Null, |v| json!(v as u64))
    };
    let mut by_foot = BTreeMap::new();
    by_foot.insert("left", events.iter().filter(|e| e.foot == "left").count());
    by_foot.insert("right", events.iter().filter(|e| e.foot == "right").count());
    let mut kinds: BTreeMap<&str, usize> = BTreeMap::new();
    for e in events {
        *kinds.entry(e.kind).or_default() += 1;
    }
    let plots: BTreeMap<&str, [u32; 2]> = PLOTS.iter().map(|(n, w, h)| (*n, [*w, *h])).collect();
    json!({
        "bag": bag.display().to_string(),
        "complete": *end == StreamEnd::Complete,
        "bag_end": end.describe(),
        "node": setup.node,
        "robot": setup.model.name,
        "urdf_source": setup.urdf_source,
        "use_sim_time": setup.use_sim_time,
        "ticks": n,
        "duration_s": duration,
        "control_rate_hz": setup.params.control.rate_hz,
        "parameter_changes": d.parameter_changes,
        "messages": d.counts,
        "undecodable_messages": d.undecodable,
        "steps_completed": events.len(),
        "max_step_index": st.iter().map(|s| s.step).max(),
        "touchdowns": by_foot,
        "touchdown_kinds": kinds,
        "touchdown_events": events,
        "zmp_inside_fraction": zin,
        "zmp_min_margin_m": zmin.map(finite_or),
        "zmp_samples": zn,
        "model_zmp_inside_fraction": min_in,
        "model_zmp_min_margin_m": min_min.map(finite_or),
        "model_zmp_samples": mn,
        "sensors_live_fraction": live,
        "rejected_messages": {
            "foot_pressure_wrong_length": walker_counter("rejected_wrong_length"),
            "foot_pressure_not_finite": walker_counter("rejected_not_finite"),
            "foot_pressure_negative_force": walker_counter("rejected_negative_force"),
            "cmd_vel": walker_counter("rejected_cmd_vel"),
            "undecodable": {
                tp.foot_left.clone(): undecodable(&tp.foot_left),
                tp.foot_right.clone(): undecodable(&tp.foot_right),
                tp.cmd_vel.clone(): undecodable(&tp.cmd_vel),
            },
        },
        "walker_counters": {
            "early_touchdowns": walker_counter("early_touchdowns"),
            "late_touchdowns": walker_counter("late_touchdowns"),
            "landings_without_contact": walker_counter("landings_without_contact"),
            "clamped_setpoints": walker_counter("clamped_setpoints"),
            "unreachable_setpoints": walker_counter("unreachable_setpoints"),
        },
        "loop": {
            "diagnostics_messages": d.diagnostics.len(),
            "rate_target_hz": last_loop("rate_target_hz"),
            "rate_achieved_hz_mean": if rates.is_empty() { Value::Null } else { json!(rates.iter().sum::<f64>() / rates.len() as f64) },
            "rate_achieved_hz_min": finite_or(rates.iter().copied().fold(f64::INFINITY, f64::min)),
            "lateness_p99_ms_max": max_of("lateness_p99_ms"),
            "lateness_max_ms": max_of("lateness_max_ms"),
            "work_p99_ms_max": max_of("work_p99_ms"),
            "missed_total": last_count("missed_total"),
            "overruns_total": last_count("overruns_total"),
        },
        "recording": {
            "written": recording("written"),
            "dropped_queue_full": recording("dropped_queue_full"),
            "dropped_after_error": recording("dropped_after_error"),
        },
        "plots": plots,
        "definitions": module_definitions(),
    })
}

fn module_definitions() -> &'static str {
    "A tick is one ~/state message; t is seconds since the first message of the bag. \
     Measured ZMP margin: stability_margin of the ticks with sensors_live (signed distance of \
     the centre of pressure to the support polygon, positive inside); model margin: \
     model_margin of every tick. Touchdown: the end of a single-support phase; its time is the \
     tick at which swing_contact came on (after being off, and after \
     contact.min_swing_fraction of the planned swing), else the phase's end. Kind: early (the \
     phase ended before its planned duration), on_time (within a control period of it), late \
     (outlasted the plan, ended with the swing sole loaded to contact.touchdown_force in the \
     recorded foot pressure), no_contact (outlasted, unloaded), timed (sensors not live). \
     steps_completed = touchdowns. Loop figures come from the node's /diagnostics windows \
     (1 s each); rejected-message counters from the last /diagnostics message."
}

fn fmt_opt(v: &Value, scale: f64, unit: &str, digits: usize) -> String {
    match v.as_f64() {
        Some(x) => format!("{:.*}{unit}", digits, x * scale),
        None => "n/a".into(),
    }
}

/// The Markdown summary (`summary.md`).
pub fn summary_markdown(s: &Value) -> String {
    let mut md = String::from("# pta_walker recording report\n\n");
    md += &format!(
        "Bag `{}` ({}), node `{}`, robot `{}`.\n\n",
        s["bag"].as_str().unwrap_or(""),
        s["bag_end"].as_str().unwrap_or(""),
        s["node"].as_str().unwrap_or(""),
        s["robot"].as_str().unwrap_or("")
    );
    md += "| figure | value |\n|---|---|\n";
    let row = |md: &mut String, k: &str, v: String| *md += &format!("| {k} | {v} |\n");
    row(&mut md, "duration", fmt_opt(&s["duration_s"], 1.0, " s", 2));
    row(&mut md, "ticks", s["ticks"].to_string());
    row(&mut md, "steps completed", s["steps_completed"].to_string());
    row(
        &mut md,
        "touchdowns (left / right)",
        format!("{} / {}", s["touchdowns"]["left"], s["touchdowns"]["right"]),
    );
    row(&mut md, "touchdown kinds", s["touchdown_kinds"].to_string());
    row(
        &mut md,
        "measured ZMP inside support",
        format!(
            "{} of {} live ticks, min margin {}",
            fmt_opt(&s["zmp_inside_fraction"], 100.0, " %", 1),
            s["zmp_samples"],
            fmt_opt(&s["zmp_min_margin_m"], 1000.0, " mm", 1)
        ),
    );
    row(
        &mut md,
        "model ZMP inside support",
        format!(
            "{}, min margin {}",
            fmt_opt(&s["model_zmp_inside_fraction"], 100.0, " %", 1),
            fmt_opt(&s["model_zmp_min_margin_m"], 1000.0, " mm", 1)
        ),
    );
    row(
        &mut md,
        "sensors live",
        fmt_opt(&s["sensors_live_fraction"], 100.0, " % of ticks", 1),
    );
    row(
        &mut md,
        "rejected messages",
        s["rejected_messages"].to_string().replace('|', "\\|"),
    );
    let l = &s["loop"];
    row(
        &mut md,
        "control loop rate",
        format!(
            "mean {}, min {} (target {})",
            fmt_opt(&l["rate_achieved_hz_mean"], 1.0, " Hz", 1),
            fmt_opt(&l["rate_achieved_hz_min"], 1.0, " Hz", 1),
            fmt_opt(&l["rate_target_hz"], 1.0, " Hz", 1)
        ),
    );
    row(
        &mut md,
        "tick lateness",
        format!(
            "p99 up to {}, max {}; {} missed, {} overruns",
            fmt_opt(&l["lateness_p99_ms_max"], 1.0, " ms", 3),
            fmt_opt(&l["lateness_max_ms"], 1.0, " ms", 3),
            l["missed_total"],
            l["overruns_total"]
        ),
    );
    row(
        &mut md,
        "recorder",
        format!(
            "{} written, {} dropped (queue full), {} dropped (after an error)",
            s["recording"]["written"],
            s["recording"]["dropped_queue_full"],
            s["recording"]["dropped_after_error"]
        ),
    );
    row(
        &mut md,
        "parameter changes",
        s["parameter_changes"].to_string(),
    );
    md += "\n## Touchdowns\n\n| foot | t (s) | kind | into swing (s) | planned (s) |\n|---|---|---|---|---|\n";
    if let Some(evs) = s["touchdown_events"].as_array() {
        for e in evs {
            md += &format!(
                "| {} | {} | {} | {} | {} |\n",
                e["foot"].as_str().unwrap_or(""),
                fmt_opt(&e["t_s"], 1.0, "", 3),
                e["kind"].as_str().unwrap_or(""),
                fmt_opt(&e["time_in_swing_s"], 1.0, "", 3),
                fmt_opt(&e["planned_swing_s"], 1.0, "", 3)
            );
        }
    }
    md += "\n## Plots\n\n";
    for (name, _, _) in PLOTS {
        md += &format!("![{name}]({name})\n\n");
    }
    md += &format!(
        "## Definitions\n\n{}\n",
        s["definitions"].as_str().unwrap_or("")
    );
    md
}

/// What [`report`] wrote.
#[derive(Debug, Clone)]
pub struct ReportOutput {
    pub files: Vec<PathBuf>,
    pub summary: Value,
}

/// Writes the plots and the summaries of the bag at `bag` into `out` (created if missing).
pub fn report(bag: &Path, out: &Path) -> Result<ReportOutput, ReportError> {
    let (setup, data, end) = read_bag(bag)?;
    if data.states.is_empty() {
        return Err(ReportError::Empty {
            path: bag.to_path_buf(),
            reason: format!(
                "no {} messages to report on ({})",
                setup.topics.state,
                end.describe()
            ),
        });
    }
    std::fs::create_dir_all(out).map_err(|e| ReportError::Output {
        path: out.to_path_buf(),
        reason: format!("cannot create the output directory: {e}"),
    })?;
    let events = touchdowns(
        &data.states,
        &data.forces,
        setup.params.control_period(),
        &setup.params,
    );
    let prints = footprints(&data.states, &setup);
    let mut files = plot::draw_all(out, &setup, &data, &events, &prints)?;
    let s = summary(bag, &setup, &data, &end, &events);
    let write = |name: &str, text: String| -> Result<PathBuf, ReportError> {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| ReportError::Output {
            path: p.clone(),
            reason: format!("cannot write: {e}"),
        })?;
        Ok(p)
    };
    let json_text = serde_json::to_string_pretty(&s).map_err(|e| ReportError::Output {
        path: out.join("summary.json"),
        reason: e.to_string(),
    })?;
    files.push(write("summary.json", json_text + "\n")?);
    files.push(write("summary.md", summary_markdown(&s))?);
    Ok(ReportOutput { files, summary: s })
}
