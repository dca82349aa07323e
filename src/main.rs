//! pta_walker: the ROS 2 node (default) and its offline tools.
//!
//! `pta_walker [--ros-args ...]` runs the node; `pta_walker plan ...` plans a walk offline;
//! `pta_walker replay BAG` replays a recording through the walking core; `pta_walker report BAG
//! --out DIR` plots it.

use clap::{Parser, Subcommand};
use pta_walker::offline;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Parser, Debug)]
#[command(
    name = "pta_walker",
    version,
    about = "PTA walking-trajectory node for small bipeds"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Record every topic into this rosbag2 (MCAP) bag directory while the node runs (it must
    /// not exist yet; overrides the record_path parameter).
    #[arg(long)]
    record: Option<PathBuf>,
    /// Real-time mode: the control thread on SCHED_FIFO at this priority (1-99; RustDDS's
    /// receive thread one below) and all memory locked; start-up fails with the reason where
    /// that is not permitted. Overrides the realtime.priority parameter.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(i32).range(1..=99))]
    realtime_priority: Option<i32>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Plan an open-loop walk offline and write one CSV row per control tick.
    Plan {
        /// URDF of the robot (default: the bundled Dany Walker).
        #[arg(long)]
        urdf: Option<PathBuf>,
        /// ROS 2 parameter file (default: the bundled params/dany_walker.yaml).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Number of steps.
        #[arg(long, default_value_t = 10)]
        steps: u32,
        /// Rows per second (the control rate).
        #[arg(long, default_value_t = 200.0)]
        rate: f64,
        /// Output CSV file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Feed a recorded bag's inputs through the walking core (no DDS) and compare its outputs
    /// with the recorded ones, bit for bit. Exit status 0: all equal; 1: a mismatch; 2: the
    /// bag cannot be replayed.
    Replay {
        /// The bag directory (or its .mcap file) recorded with --record / record_path.
        bag: PathBuf,
        /// Print the replayed controller's log lines.
        #[arg(long)]
        verbose: bool,
        /// Print the result as JSON instead of the summary.
        #[arg(long)]
        json: bool,
        /// How many mismatches to list.
        #[arg(long, default_value_t = 10)]
        max_listed: usize,
    },
    /// Complete a bag whose recorder was killed (kill -9, power cut): rewrites the MCAP file
    /// with everything up to its last complete chunk, a summary and metadata.yaml, so that
    /// readers that need them (rosbags, ros2 bag, indexed MCAP readers) open it. The original
    /// file is kept as *.mcap.truncated.
    Recover {
        /// The bag directory.
        bag: PathBuf,
    },
    /// Plot a recorded bag (PNG) and summarise it (summary.md, summary.json).
    Report {
        /// The bag directory (or its .mcap file).
        bag: PathBuf,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let (ros, rest) = match ros_args::parse_args(std::env::args()) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("pta_walker: bad --ros-args: {e}");
            return ExitCode::from(2);
        }
    };
    let cli = Cli::parse_from(rest);
    match cli.command {
        Some(Command::Plan {
            urdf,
            params,
            steps,
            rate,
            out,
        }) => match plan(urdf, params, steps, rate, &out) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("pta_walker plan: {e}");
                ExitCode::from(2)
            }
        },
        Some(Command::Replay {
            bag,
            verbose,
            json,
            max_listed,
        }) => replay(&bag, verbose, json, max_listed),
        Some(Command::Recover { bag }) => match rosbag2_mcap::recover(&bag) {
            Ok(r) if r.was_complete => {
                println!(
                    "{} was complete: nothing to do",
                    r.summary.mcap_path.display()
                );
                ExitCode::SUCCESS
            }
            Ok(r) => {
                println!(
                    "recovered {} messages into {} ({} bytes of a partial record discarded; the original is {})",
                    r.summary.info.message_count,
                    r.summary.mcap_path.display(),
                    r.bytes_discarded,
                    r.truncated_copy
                        .as_deref()
                        .map_or("gone".into(), |p| p.display().to_string())
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("pta_walker recover: {e}");
                ExitCode::from(2)
            }
        },
        Some(Command::Report { bag, out }) => match pta_walker::report::report(&bag, &out) {
            Ok(r) => {
                for f in &r.files {
                    println!("wrote {}", f.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("pta_walker report: {e}");
                ExitCode::from(2)
            }
        },
        None => run_node(ros, cli.record, cli.realtime_priority),
    }
}

fn replay(bag: &std::path::Path, verbose: bool, json: bool, max_listed: usize) -> ExitCode {
    use pta_walker::replay::{replay, ReplayOptions};
    let opts = ReplayOptions {
        max_listed,
        keep_log: verbose,
    };
    match replay(bag, &opts) {
        Ok(r) => {
            if json {
                match serde_json::to_string_pretty(&r) {
                    Ok(s) => println!("{s}"),
                    Err(e) => {
                        eprintln!("pta_walker replay: {e}");
                        return ExitCode::from(2);
                    }
                }
            } else {
                if verbose {
                    for l in &r.log {
                        println!("[{}] t={:.3} s (tick {}): {}", l.level, l.t, l.tick, l.text);
                    }
                }
                print!("{}", r.summary());
            }
            if r.ok() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("pta_walker replay: {e}");
            ExitCode::from(2)
        }
    }
}

fn run_node(ros: ros_args::RosArgs, record: Option<PathBuf>, realtime: Option<i32>) -> ExitCode {
    use pta_walker::ros::{logging, runtime::Shutdown, walker_node};
    // RustDDS's and ros2-client's `log` records (WARN and up unless --log-level names them).
    if let Err(e) = logging::install(&ros) {
        eprintln!("pta_walker: no log backend, dependency warnings are dropped: {e}");
    }
    let stop = match Shutdown::install() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("pta_walker: cannot install the signal handlers: {e}");
            return ExitCode::from(1);
        }
    };
    match walker_node::run(ros, &stop, record, realtime) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pta_walker: {e}");
            ExitCode::from(1)
        }
    }
}

fn plan(
    urdf: Option<PathBuf>,
    params_file: Option<PathBuf>,
    steps: u32,
    rate: f64,
    out: &PathBuf,
) -> Result<(), String> {
    let mut params = match &params_file {
        Some(f) => pta_walker::bridge::params::load_file(f).map_err(|e| e.to_string())?,
        None => pta_walker::bridge::params::bundled().map_err(|e| e.to_string())?,
    };
    if let Some(u) = &urdf {
        params.robot.urdf_path = u.display().to_string();
    }
    let model = Arc::new(pta_walker::bridge::load_model(&params).map_err(|e| e.to_string())?);
    let (rows, summary) = offline::plan_walk(model.clone(), params, steps, rate)
        .map_err(|e| format!("parameter {e}"))?;
    let file = std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut w = std::io::BufWriter::new(file);
    let io = |e: std::io::Error| format!("{}: {e}", out.display());
    writeln!(w, "{}", offline::csv_header(&model)).map_err(io)?;
    for r in &rows {
        writeln!(w, "{}", offline::csv_line(r)).map_err(io)?;
    }
    w.flush().map_err(io)?;
    let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    println!("{json}");
    Ok(())
}
