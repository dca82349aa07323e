//! `pta_walker replay` and `report` on the committed regression bag `tests/data/walk_bag`
//! (recorded by the node itself; regenerate with
//! `rm -rf tests/data/walk_bag && .venv/bin/python tests/python/make_walk_bag.py tests/data/walk_bag`).
//!
//! The regression test: if the walking core changes behaviour, the replayed outputs differ
//! from the recorded ones and `committed_bag_replays_bit_for_bit` names the first differing
//! field. Tampered copies check that replay can fail: a changed output, a changed input.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::records::Record;
use pta_walker::msgs::{from_wire_bytes, to_wire_bytes, FootPressure, WalkState};
use pta_walker::replay::{replay, ReplayOptions, ReplayReport};
use rosbag2_mcap::recover;

const BAG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/walk_bag");
const REGENERATE: &str = "rm -rf tests/data/walk_bag && .venv/bin/python tests/python/make_walk_bag.py tests/data/walk_bag";

fn tmp_dir(name: &str) -> PathBuf {
    let base = std::env::temp_dir().join(format!(
        "pta_walker_replay_test_{}_{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    base
}

fn mcap_file() -> PathBuf {
    Path::new(BAG).join("walk_bag_0.mcap")
}

fn run(path: &Path) -> ReplayReport {
    replay(path, &ReplayOptions::default()).unwrap_or_else(|e| panic!("replay: {e}"))
}

/// Messages per topic, counted independently of the replay code (mcap's own summary).
fn topic_counts(file: &Path) -> BTreeMap<String, u64> {
    let buf = std::fs::read(file).unwrap();
    let summary = mcap::Summary::read(&buf).unwrap().unwrap();
    let stats = summary.stats.unwrap();
    summary
        .channels
        .values()
        .map(|c| {
            (
                c.topic.clone(),
                stats
                    .channel_message_counts
                    .get(&c.id)
                    .copied()
                    .unwrap_or(0),
            )
        })
        .collect()
}

#[test]
fn committed_bag_replays_bit_for_bit() {
    let r = run(Path::new(BAG));
    assert!(
        r.ok(),
        "{}\nIf the walking core was changed on purpose, regenerate the bag: {REGENERATE}",
        r.summary()
    );
    let counts = topic_counts(&mcap_file());
    assert!(r.complete && !r.recovered);
    assert_eq!(r.ticks_in_bag, counts["/joint_trajectory"]);
    assert_eq!(r.ticks_compared, r.ticks_in_bag);
    assert!(r.ticks_compared >= 100, "{}", r.summary());
    assert_eq!(r.compared["/pta_walker/state"], counts["/pta_walker/state"]);
    assert_eq!(r.compared["/pta_walker/zmp"], counts["/pta_walker/zmp"]);
    assert_eq!(
        r.parameter_changes, 1,
        "the bag holds one live parameter change"
    );
    assert!(r.anomalies.is_empty(), "{:?}", r.anomalies);
    assert_eq!(r.recorder_dropped, Some(0));
    assert!(r
        .summary()
        .contains("OK: every output reproduced bit for bit"));
}

/// The bag's records in file order, with one message changed by `edit` (topic, index among
/// that topic's messages, CDR bytes) -> new bytes or None to keep; written as a new bag.
/// (topic, index among the topic's messages, CDR) -> replacement bytes, or None to keep.
type Edit<'a> = dyn FnMut(&str, usize, &[u8]) -> Option<Vec<u8>> + 'a;

fn rewrite(out_dir: &Path, edit: &mut Edit) -> PathBuf {
    let buf = std::fs::read(mcap_file()).unwrap();
    std::fs::create_dir_all(out_dir).unwrap();
    let out = out_dir.join("tampered.mcap");
    let file = std::io::BufWriter::new(std::fs::File::create(&out).unwrap());
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .create(file)
        .unwrap();
    let mut schemas = BTreeMap::new();
    let mut channels = BTreeMap::new();
    let mut topics = BTreeMap::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for rec in mcap::read::ChunkFlattener::new(&buf).unwrap() {
        match rec.unwrap() {
            Record::Schema { header, data } => {
                let id = w.add_schema(&header.name, &header.encoding, &data).unwrap();
                schemas.insert(header.id, id);
            }
            Record::Channel(c) => {
                let id = w
                    .add_channel(
                        schemas[&c.schema_id],
                        &c.topic,
                        &c.message_encoding,
                        &c.metadata,
                    )
                    .unwrap();
                channels.insert(c.id, id);
                topics.insert(c.id, c.topic.clone());
            }
            Record::Message { header, data } => {
                let topic = &topics[&header.channel_id];
                let n = seen.entry(topic.clone()).or_default();
                let data = edit(topic, *n, &data).unwrap_or_else(|| data.into_owned());
                *n += 1;
                let h = mcap::records::MessageHeader {
                    channel_id: channels[&header.channel_id],
                    ..header
                };
                w.write_to_known_channel(&h, &data).unwrap();
            }
            Record::Metadata(m) => w.write_metadata(&m).unwrap(),
            Record::DataEnd(_) => break,
            _ => {}
        }
    }
    w.finish().unwrap();
    drop(w);
    out
}

#[test]
fn a_changed_output_is_reported_with_its_tick_and_field() {
    let dir = tmp_dir("tampered_output");
    let file = rewrite(&dir, &mut |topic, i, data| {
        (topic == "/pta_walker/state" && i == 50).then(|| {
            let mut s: WalkState = from_wire_bytes(data).unwrap();
            s.stability_margin += 1e-12;
            to_wire_bytes(&s).unwrap()
        })
    });
    let r = run(&file);
    assert!(!r.ok());
    assert_eq!(r.mismatched_messages, 1, "{}", r.summary());
    assert_eq!(r.mismatched_ticks, 1);
    let m = &r.mismatches[0];
    assert_eq!(
        (m.tick, m.topic.as_str(), m.field.as_str()),
        (50, "/pta_walker/state", "stability_margin")
    );
    assert_ne!(m.recorded, m.replayed);
    assert!(r
        .summary()
        .contains("FAILED: 1 mismatched message(s) in 1 tick(s)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn changed_inputs_change_the_replayed_outputs_from_their_tick_on() {
    let dir = tmp_dir("tampered_input");
    let mut changed_at = None;
    let file = rewrite(&dir, &mut |topic, i, data| {
        // From the 120th left-sole sample on (a tick takes two; the walker uses the newest),
        // toes <-> heel: another centre of pressure.
        if topic != "/foot_pressure/left" || i < 120 {
            return None;
        }
        let mut p: FootPressure = from_wire_bytes(data).unwrap();
        if p.forces.iter().sum::<f64>() < 1.0 {
            return None; // an unloaded sole: reversing zeros changes nothing
        }
        p.forces.reverse();
        changed_at.get_or_insert(p.header.stamp);
        Some(to_wire_bytes(&p).unwrap())
    });
    assert!(
        changed_at.is_some(),
        "no loaded left-sole sample to tamper with"
    );
    let r = run(&file);
    assert!(!r.ok(), "{}", r.summary());
    let first = &r.mismatches[0];
    // An input is logged at the tick that took it: the first changed one shows at that tick.
    let stamp = changed_at.unwrap();
    let stamp_ns = i64::from(stamp.sec) * 1_000_000_000 + i64::from(stamp.nanosec);
    assert!(
        first.tick_ns >= stamp_ns,
        "mismatch at {} before the changed input (stamped {stamp_ns})",
        first.tick_ns
    );
    assert!(
        first.tick_ns - stamp_ns < 200_000_000,
        "the changed input (stamped {stamp_ns}) shows only at {}: {}",
        first.tick_ns,
        r.summary()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_truncated_bag_replays_up_to_its_last_complete_chunk() {
    let dir = tmp_dir("truncated");
    let bag = dir.join("cut");
    std::fs::create_dir_all(&bag).unwrap();
    let full = std::fs::read(mcap_file()).unwrap();
    let cut = &full[..full.len() * 6 / 10];
    std::fs::write(bag.join("cut_0.mcap"), cut).unwrap();
    let whole = run(Path::new(BAG));
    let r = run(&bag);
    assert!(!r.complete, "{}", r.summary());
    assert!(r.end.contains("truncated"), "{}", r.end);
    assert!(r.ok(), "{}", r.summary());
    assert!(r.ticks_compared > 10 && r.ticks_compared < whole.ticks_compared);
    assert!(r.ticks_skipped <= 1);
    assert!(r.summary().contains("streaming reader"));

    // recover() completes it, keeps the node's metadata; replay still leaves the cut tick out
    let rec = recover(&bag).unwrap();
    assert!(!rec.was_complete);
    let after = run(&bag);
    assert!(after.complete && after.recovered, "{}", after.summary());
    assert!(after.ok(), "{}", after.summary());
    assert_eq!(
        after.ticks_compared + after.ticks_skipped,
        r.ticks_compared + r.ticks_skipped
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn replay_refuses_what_it_cannot_replay_naming_the_file() {
    let dir = tmp_dir("refuse");
    let missing = dir.join("nope");
    let e = replay(&missing, &ReplayOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(&missing.display().to_string()) && e.contains("no such file"),
        "{e}"
    );
    let junk = dir.join("junk.mcap");
    std::fs::write(&junk, b"not an mcap file at all").unwrap();
    let e = replay(&junk, &ReplayOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("junk.mcap") && e.contains("not a readable MCAP file"),
        "{e}"
    );
    // a bag by another recorder: no pta_walker metadata
    let other = rewrite(&dir.join("other"), &mut |_, _, _| None);
    let buf = std::fs::read(&other).unwrap();
    let stripped = dir.join("stripped.mcap");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&stripped).unwrap());
        let mut w = mcap::WriteOptions::new()
            .profile("ros2")
            .create(file)
            .unwrap();
        let mut channel = None;
        for rec in mcap::read::ChunkFlattener::new(&buf).unwrap() {
            match rec.unwrap() {
                Record::Schema { header, data } if channel.is_none() => {
                    let s = w.add_schema(&header.name, &header.encoding, &data).unwrap();
                    channel = Some(w.add_channel(s, "/x", "cdr", &BTreeMap::new()).unwrap());
                }
                Record::Message { header, data } => {
                    let h = mcap::records::MessageHeader {
                        channel_id: channel.unwrap(),
                        ..header
                    };
                    w.write_to_known_channel(&h, &data).unwrap();
                    break;
                }
                _ => {}
            }
        }
        w.finish().unwrap();
    }
    let e = replay(&stripped, &ReplayOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("stripped.mcap") && e.contains("not a bag recorded by pta_walker"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let be = |o: usize| u32::from_be_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    (be(16), be(20))
}

#[test]
fn report_of_the_committed_bag() {
    let out = tmp_dir("report").join("out");
    let r = pta_walker::report::report(Path::new(BAG), &out).unwrap();
    assert_eq!(r.files.len(), pta_walker::report::PLOTS.len() + 2);
    for (name, w, h) in pta_walker::report::PLOTS {
        let p = out.join(name);
        assert_eq!(png_size(&p), (w, h), "{name}");
        assert!(std::fs::metadata(&p).unwrap().len() > 10_000, "{name}");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["complete"], true);
    assert_eq!(s["ticks"], topic_counts(&mcap_file())["/pta_walker/state"]);
    assert!(s["steps_completed"].as_u64().unwrap() >= 1, "{s}");
    assert_eq!(s["parameter_changes"], 1);
    assert_eq!(s["control_rate_hz"], 20.0);
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("| steps completed |"));
    std::fs::remove_dir_all(out.parent().unwrap()).unwrap();
}
