//! Bags written by `record::BagWriter` / `record::Recorder`, read back with the mcap crate.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use common::cdr::Cdr;
use mcap::records::Record;
use rosbag2_mcap::{
    offered_qos_profiles_yaml, recover, BagOptions, BagWriter, Compression, QosProfile,
    RecordError, Recorder, TopicId, TopicSpec,
};

fn tmp_dir(name: &str) -> PathBuf {
    let base = std::env::temp_dir().join(format!(
        "pta_walker_record_test_{}_{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    base
}

struct Msg {
    topic: &'static str,
    log: u64,
    publish: u64,
    data: Vec<u8>,
}

fn sample_messages() -> Vec<Msg> {
    let point = |i: u64| Cdr::new().point(i as f64, -0.5, 0.25).finish();
    let pressure = |i: u64| {
        Cdr::new()
            .header(100 + i as i32, 5, "l_sole")
            .f64_seq(&[1.0, 2.0, i as f64])
            .finish()
    };
    let clock = |i: u64| Cdr::new().i32(i as i32).u32(7).finish();
    let mut v = Vec::new();
    for i in 0..5u64 {
        let t = 1_700_000_000_000_000_000 + i * 10_000_000;
        v.push(Msg {
            topic: "/test/point",
            log: t,
            publish: t - 1,
            data: point(i),
        });
        v.push(Msg {
            topic: "/foot_pressure/left",
            log: t + 1,
            publish: t,
            data: pressure(i),
        });
        if i % 2 == 0 {
            v.push(Msg {
                topic: "/clock",
                log: t + 2,
                publish: t + 2,
                data: clock(i),
            });
        }
    }
    v
}

fn specs() -> Vec<TopicSpec> {
    vec![
        TopicSpec::new(
            "/test/point",
            "geometry_msgs/msg/Point",
            QosProfile::reliable(10),
        ),
        TopicSpec::new(
            "/foot_pressure/left",
            "pta_walker_msgs/msg/FootPressure",
            QosProfile::best_effort(5),
        ),
        TopicSpec::new(
            "/clock",
            "rosgraph_msgs/msg/Clock",
            QosProfile::best_effort(1),
        ),
    ]
}

/// A writer at `dir` with one topic `/p` of geometry_msgs/Point (reliable, depth 10).
fn point_writer(dir: &Path, options: BagOptions) -> (BagWriter, TopicId) {
    let mut w = BagWriter::create(dir, options).unwrap();
    let id = w
        .add_topic(TopicSpec::new(
            "/p",
            "geometry_msgs/msg/Point",
            QosProfile::reliable(10),
        ))
        .unwrap();
    (w, id)
}

fn write_bag(dir: &Path, options: BagOptions) -> rosbag2_mcap::BagSummary {
    let mut w = BagWriter::create(dir, options).unwrap();
    for s in specs() {
        w.add_topic(s).unwrap();
    }
    for m in sample_messages() {
        let id = w.topic_id(m.topic).unwrap();
        w.write(id, m.log, m.publish, &m.data).unwrap();
    }
    w.finish().unwrap()
}

fn check_complete_bag(dir: &Path, compression: &str) {
    let name = dir.file_name().unwrap().to_str().unwrap();
    let path = dir.join(format!("{name}_0.mcap"));
    let buf = std::fs::read(&path).unwrap();
    let reg = pta_walker::msgs::type_registry();

    // Header: profile ros2.
    let first = mcap::read::LinearReader::new(&buf).unwrap().next().unwrap();
    match first.unwrap() {
        Record::Header(h) => assert_eq!(h.profile, "ros2"),
        other => panic!("first record is {other:?}"),
    }

    let summary = mcap::Summary::read(&buf).unwrap().expect("summary");
    // Schemas: one per type, ros2msg, full text.
    let mut schemas: Vec<_> = summary.schemas.values().collect();
    schemas.sort_by(|a, b| a.name.cmp(&b.name));
    let names: Vec<&str> = schemas.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "geometry_msgs/msg/Point",
            "pta_walker_msgs/msg/FootPressure",
            "rosgraph_msgs/msg/Clock"
        ]
    );
    for s in &schemas {
        assert_eq!(s.encoding, "ros2msg");
        assert_eq!(
            std::str::from_utf8(&s.data).unwrap(),
            reg.ros2msg_text(&s.name).unwrap()
        );
    }
    // Channels: cdr + metadata keys.
    assert_eq!(summary.channels.len(), 3);
    for spec in specs() {
        let c = summary
            .channels
            .values()
            .find(|c| c.topic == spec.name)
            .unwrap();
        assert_eq!(c.message_encoding, "cdr");
        assert_eq!(c.schema.as_ref().unwrap().name, spec.type_name);
        let keys: Vec<&str> = c.metadata.keys().map(String::as_str).collect();
        assert_eq!(keys, ["offered_qos_profiles", "topic_type_hash"]);
        assert_eq!(
            c.metadata["offered_qos_profiles"],
            offered_qos_profiles_yaml(&spec.offered_qos)
        );
        assert_eq!(
            c.metadata["topic_type_hash"],
            reg.type_hash(&spec.type_name).unwrap()
        );
    }
    // Statistics.
    let stats = summary.stats.as_ref().unwrap();
    let expected = sample_messages();
    assert_eq!(stats.message_count, expected.len() as u64);
    assert_eq!(stats.schema_count, 3);
    assert_eq!(stats.channel_count, 3);
    assert_eq!(stats.metadata_count, 1);
    assert_eq!(
        stats.message_start_time,
        expected.iter().map(|m| m.log).min().unwrap()
    );
    assert_eq!(
        stats.message_end_time,
        expected.iter().map(|m| m.log).max().unwrap()
    );
    let mut per_topic: BTreeMap<String, u64> = BTreeMap::new();
    for (id, n) in &stats.channel_message_counts {
        per_topic.insert(summary.channels[id].topic.clone(), *n);
    }
    assert_eq!(per_topic["/test/point"], 5);
    assert_eq!(per_topic["/foot_pressure/left"], 5);
    assert_eq!(per_topic["/clock"], 3);
    // Chunks, compressed as asked, with message indexes.
    assert!(!summary.chunk_indexes.is_empty());
    for ci in &summary.chunk_indexes {
        assert_eq!(ci.compression, compression);
        if ci.message_index_offsets.is_empty() {
            // A chunk with only schema and channel records (small chunk sizes).
            assert_eq!((ci.message_start_time, ci.message_end_time), (0, 0));
        } else {
            let idx = summary.read_message_indexes(&buf, ci).unwrap();
            assert!(!idx.is_empty());
        }
    }
    // Messages, in order, bytes equal.
    let got: Vec<_> = mcap::MessageStream::new(&buf)
        .unwrap()
        .map(|m| m.unwrap())
        .collect();
    assert_eq!(got.len(), expected.len());
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(g.channel.topic, e.topic);
        assert_eq!(g.log_time, e.log);
        assert_eq!(g.publish_time, e.publish);
        assert_eq!(&g.data[..], &e.data[..]);
    }
    // rosbag2 Metadata record.
    assert_eq!(summary.metadata_indexes.len(), 1);
    let md = mcap::read::metadata(&buf, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(md.name, "rosbag2");
    let yaml = &md.metadata["serialized_metadata"];
    let v = yaml_rust2::YamlLoader::load_from_str(yaml)
        .unwrap()
        .remove(0);
    assert_eq!(v["version"].as_i64().map(|i| i as u64), Some(9));
    assert_eq!(v["storage_identifier"].as_str(), Some("mcap"));
    assert_eq!(
        v["message_count"].as_i64().map(|i| i as u64),
        Some(expected.len() as u64)
    );
    assert_eq!(v["topics_with_message_count"].as_vec().unwrap().len(), 3);
    // metadata.yaml.
    let file = yaml_rust2::YamlLoader::load_from_str(
        &std::fs::read_to_string(dir.join("metadata.yaml")).unwrap(),
    )
    .unwrap()
    .remove(0);
    let info = &file["rosbag2_bagfile_information"];
    assert_eq!(info, &v);
    let t0 = &info["topics_with_message_count"][0];
    assert_eq!(t0["topic_metadata"]["name"].as_str(), Some("/test/point"));
    assert_eq!(t0["message_count"].as_i64().map(|i| i as u64), Some(5));
    assert_eq!(
        t0["topic_metadata"]["offered_qos_profiles"][0]["reliability"].as_str(),
        Some("reliable")
    );
    assert_eq!(
        info["relative_file_paths"][0].as_str(),
        Some(format!("{name}_0.mcap").as_str())
    );
    assert_eq!(
        info["duration"]["nanoseconds"].as_i64().map(|i| i as u64),
        Some(stats.message_end_time - stats.message_start_time)
    );
}

#[test]
fn bag_reads_back_with_schemas_channels_and_messages() {
    for (c, name) in [
        (Compression::Zstd, "zstd"),
        (Compression::Lz4, "lz4"),
        (Compression::None, ""),
    ] {
        let base = tmp_dir(&format!("roundtrip_{name}"));
        let dir = base.join("walk");
        let summary = write_bag(
            &dir,
            BagOptions {
                compression: c,
                ..pta_walker::msgs::bag_options()
            },
        );
        assert_eq!(summary.info.message_count, 13);
        check_complete_bag(&dir, name);
        std::fs::remove_dir_all(&base).unwrap();
    }
}

#[test]
fn small_chunks_split_the_data() {
    let base = tmp_dir("small_chunks");
    let dir = base.join("b");
    write_bag(
        &dir,
        BagOptions {
            chunk_size: 64,
            ..pta_walker::msgs::bag_options()
        },
    );
    let buf = std::fs::read(dir.join("b_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&buf).unwrap().unwrap();
    assert!(summary.chunk_indexes.len() > 3);
    check_complete_bag(&dir, "zstd");
    std::fs::remove_dir_all(&base).unwrap();
}

/// Messages the streaming reader finds in a file that was never finished.
fn stream_unfinished(buf: &[u8]) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let Ok(stream) =
        mcap::MessageStream::new_with_options(buf, mcap::read::Options::IgnoreEndMagic.into())
    else {
        return out;
    };
    for m in stream {
        match m {
            Ok(m) => out.push((m.channel.topic.clone(), m.data.to_vec())),
            Err(_) => break,
        }
    }
    out
}

#[test]
fn flush_is_time_based_with_an_injected_clock() {
    let base = tmp_dir("flush_clock");
    let dir = base.join("b");
    let (mut w, id) = point_writer(&dir, pta_walker::msgs::bag_options());
    let data = Cdr::new().point(1.0, 2.0, 3.0).finish();
    w.write(id, 10, 10, &data).unwrap();
    let path = w.mcap_path().to_path_buf();
    // Not yet due: nothing readable (the chunk is still in memory).
    assert!(!w.flush_if_due(Instant::now()).unwrap());
    assert!(stream_unfinished(&std::fs::read(&path).unwrap()).is_empty());
    // A second later it is due, and a copy of the unfinished file has the message.
    assert!(w
        .flush_if_due(Instant::now() + Duration::from_millis(1001))
        .unwrap());
    let copy = std::fs::read(&path).unwrap();
    assert_eq!(
        stream_unfinished(&copy),
        vec![("/p".to_string(), data.clone())]
    );
    // Nothing new written: not due again.
    assert!(!w
        .flush_if_due(Instant::now() + Duration::from_secs(5))
        .unwrap());
    w.finish().unwrap();
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn recorder_flushes_within_a_second_of_wall_time_without_finish() {
    let base = tmp_dir("flush_wall");
    let dir = base.join("b");
    let (w, id) = point_writer(&dir, pta_walker::msgs::bag_options());
    let path = w.mcap_path().to_path_buf();
    let rec = Recorder::spawn(w, 16).unwrap();
    let data = Cdr::new().point(4.0, 5.0, 6.0).finish();
    assert!(rec.record(id, 1, 1, data.clone()));
    // Poll (no fixed sleep as assertion): the message must appear within the flush interval
    // plus slack; the recorder thread wakes up by itself, no further message needed.
    let start = Instant::now();
    let mut seen = Vec::new();
    while start.elapsed() < Duration::from_secs(5) {
        seen = stream_unfinished(&std::fs::read(&path).unwrap());
        if !seen.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(seen, vec![("/p".to_string(), data)]);
    let summary = rec.finish().unwrap();
    assert_eq!(summary.info.message_count, 1);
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn recorder_drops_and_counts_instead_of_blocking() {
    let base = tmp_dir("drops");
    let dir = base.join("b");
    let (w, id) = point_writer(&dir, pta_walker::msgs::bag_options());
    let rec = Recorder::spawn(w, 4).unwrap();
    let data = Cdr::new().point(0.0, 0.0, 0.0).finish();
    let n = 20_000u64;
    let mut ok = 0u64;
    for i in 0..n {
        if rec.record(id, i, i, data.clone()) {
            ok += 1;
        }
    }
    let stats = rec.stats();
    assert_eq!(stats.accepted, ok);
    assert_eq!(stats.accepted + stats.dropped_queue_full, n);
    assert!(stats.dropped_queue_full > 0, "{stats:?}");
    let summary = rec.finish().unwrap();
    assert_eq!(summary.info.message_count, ok);
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn unwritable_paths_are_errors_naming_the_path() {
    let base = tmp_dir("unwritable");
    let file = base.join("a_file");
    std::fs::write(&file, b"x").unwrap();
    let dir = file.join("bag");
    let err = BagWriter::create(&dir, pta_walker::msgs::bag_options()).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, RecordError::Io { .. }), "{err:?}");
    assert!(text.contains(&*file.to_string_lossy()), "{text}");
    assert!(text.contains("os error"), "{text}");

    let err = BagWriter::create(
        "/proc/pta_walker_no_such/bag",
        pta_walker::msgs::bag_options(),
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("/proc/pta_walker_no_such"),
        "{err}"
    );

    // An existing bag directory is refused, as `ros2 bag record` does.
    let existing = base.join("exists");
    std::fs::create_dir(&existing).unwrap();
    assert!(matches!(
        BagWriter::create(&existing, pta_walker::msgs::bag_options()),
        Err(RecordError::AlreadyExists(_))
    ));
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn unknown_types_and_duplicate_topics_are_errors() {
    let base = tmp_dir("bad_topics");
    let mut w = BagWriter::create(base.join("b"), pta_walker::msgs::bag_options()).unwrap();
    let err = w
        .add_topic(TopicSpec::new(
            "/x",
            "nope_msgs/msg/Nope",
            QosProfile::reliable(1),
        ))
        .unwrap_err();
    assert!(matches!(err, RecordError::UnknownType(_)), "{err:?}");
    let spec = TopicSpec::new("/p", "geometry_msgs/msg/Point", QosProfile::reliable(1));
    w.add_topic(spec.clone()).unwrap();
    assert!(matches!(
        w.add_topic(spec),
        Err(RecordError::DuplicateTopic(_))
    ));
    w.finish().unwrap();
    std::fs::remove_dir_all(&base).unwrap();
}

/// A killed writer: the file as it was after the last flush, plus a partial chunk.
#[test]
fn recover_a_killed_recording() {
    let base = tmp_dir("recover");
    let dir = base.join("killed");
    let mut w = BagWriter::create(&dir, pta_walker::msgs::bag_options()).unwrap();
    for s in specs() {
        w.add_topic(s).unwrap();
    }
    let msgs = sample_messages();
    for m in &msgs[..6] {
        let id = w.topic_id(m.topic).unwrap();
        w.write(id, m.log, m.publish, &m.data).unwrap();
    }
    w.flush().unwrap();
    let path = w.mcap_path().to_path_buf();
    let mut at_flush = std::fs::read(&path).unwrap();
    for m in &msgs[6..] {
        let id = w.topic_id(m.topic).unwrap();
        w.write(id, m.log, m.publish, &m.data).unwrap();
    }
    w.flush().unwrap();
    let full = std::fs::read(&path).unwrap();
    drop(w); // (writes a summary on drop; we replace the file below)
             // Simulate the kill: the first flush, then half of the second chunk.
    let extra = (full.len() - at_flush.len()) / 2;
    at_flush.extend_from_slice(&full[at_flush.len()..at_flush.len() + extra]);
    std::fs::write(&path, &at_flush).unwrap();
    assert_eq!(stream_unfinished(&at_flush).len(), 6);

    let report = recover(&dir).unwrap();
    assert!(!report.was_complete);
    assert!(report.bytes_discarded > 0);
    assert_eq!(report.summary.info.message_count, 6);
    let buf = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&buf).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, 6);
    assert_eq!(summary.channels.len(), 3);
    assert!(dir.join("metadata.yaml").exists());
    assert!(report.truncated_copy.unwrap().exists());
    // Recovering a complete bag changes nothing.
    let again = recover(&dir).unwrap();
    assert!(again.was_complete);
    assert_eq!(std::fs::read(&path).unwrap(), buf);
    std::fs::remove_dir_all(&base).unwrap();
}

/// A full disk: a 64 KiB tmpfs (needs root and mount, as CI has: fails without them).
#[test]
fn full_disk_is_an_error_not_a_panic() {
    struct Mount(PathBuf);
    impl Drop for Mount {
        fn drop(&mut self) {
            let _ = std::process::Command::new("umount").arg(&self.0).status();
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
    let mnt = tmp_dir("fulldisk");
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mnt)
        .output();
    let _guard = Mount(mnt.clone());
    match mounted {
        Ok(out) if out.status.success() => {}
        Ok(out) => panic!(
            "cannot mount a tmpfs (the test needs root, as CI has): {}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => panic!("cannot run mount (the test needs root and mount): {e}"),
    }
    let writer = |name: &str| {
        let options = BagOptions {
            compression: Compression::None,
            chunk_size: 4096,
            ..pta_walker::msgs::bag_options()
        };
        point_writer(&mnt.join(name), options)
    };
    let (mut w, id) = writer("b");
    let data = vec![7u8; 1000];
    let mut err = None;
    for i in 0..1000u64 {
        if let Err(e) = w.write(id, i, i, &data) {
            err = Some(e);
            break;
        }
    }
    let err = err.expect("writing 1 MB to a 64 KiB disk must fail");
    let text = err.to_string();
    assert!(matches!(err, RecordError::Io { .. }), "{err:?}");
    assert!(text.contains("b_0.mcap"), "{text}");
    assert!(text.contains("No space left"), "{text}");
    // Later calls report that the writer stopped, and finish() fails cleanly too.
    assert!(matches!(
        w.write(id, 0, 0, &data),
        Err(RecordError::Stopped(_))
    ));
    assert!(w.finish().is_err());

    // The same through a Recorder: the error and the drops show in its counters.
    std::fs::remove_dir_all(mnt.join("b")).unwrap();
    let (w, id) = writer("r");
    let rec = Recorder::spawn(w, 2000).unwrap();
    for i in 0..1000u64 {
        rec.record(id, i, i, data.clone());
    }
    let start = Instant::now();
    while rec.stats().error.is_none() && start.elapsed() < Duration::from_secs(10) {
        std::thread::sleep(Duration::from_millis(10));
    }
    let stats = rec.stats();
    let error = stats
        .error
        .clone()
        .expect("the recorder reports the full disk");
    assert!(error.contains("No space left"), "{error}");
    assert!(stats.dropped_after_error > 0, "{stats:?}");
    assert!(!rec.record(id, 0, 0, data.clone()));
    let err = rec.finish().unwrap_err();
    assert!(matches!(err, RecordError::Io { .. }), "{err:?}");
}

#[test]
fn empty_bag_is_valid() {
    let base = tmp_dir("empty");
    let dir = base.join("e");
    let (w, _) = point_writer(&dir, pta_walker::msgs::bag_options());
    let s = w.finish().unwrap();
    assert_eq!(s.info.message_count, 0);
    let buf = std::fs::read(dir.join("e_0.mcap")).unwrap();
    let summary = mcap::Summary::read(&buf).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, 0);
    assert_eq!(summary.channels.len(), 1);
    std::fs::remove_dir_all(&base).unwrap();
}
