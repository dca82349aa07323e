//! The ROS 2 command line, parsed like rcl (`rcl_parse_arguments`), with no I/O.
//!
//! Everything between `--ros-args` and `--` (or the end) is ROS's; several `--ros-args`
//! blocks may be given. The rest is returned untouched for clap. Inside a block:
//!
//! | flag | meaning |
//! |---|---|
//! | `-p` / `--param [node:]name:=value` | parameter override, value typed as YAML like rcl |
//! | `--params-file FILE` | parameter YAML file (read later by [`RosArgs::load_parameter_overrides`]) |
//! | `-r` / `--remap [node:]from:=to` | topic/service remap, also `__ns:=/ns`, `__node:=name` (`__name`) |
//! | `--log-level [logger:=]level` | `debug`, `info`, `warn`, `error`, `fatal`, `unset` |
//! | `-e` / `--enclave E` | accepted and ignored (this node has no DDS security) |
//! | `--log-config-file F`, `--log-file-name P` | accepted and ignored |
//! | `--enable-`/`--disable-` `rosout-logs`, `stdout-logs`, `external-lib-logs` | log sinks |
//!
//! Like rcl, an argument `from:=to` outside `--ros-args` is taken as a remap rule in the
//! deprecated form (with a note), and any other unknown argument inside a block is an error
//! (rclcpp and rclpy refuse to start on unknown ROS arguments).

mod lexer;
pub mod names;
pub mod params_file;
pub mod value;
mod write;

use std::fmt;
use std::path::{Path, PathBuf};

use lexer::{Lexeme, Lookahead};
pub use names::{
    expand_topic_name, parse_remap_rule, resolve_name, resolve_node, validate_full_topic_name,
    validate_namespace, validate_node_name, validate_topic_name, NameError, NameKind, NodeIdentity,
    RemapKind, RemapRule,
};
pub use params_file::{
    node_key_matches, parse_params_yaml, parse_yaml_value, ParameterOverrides, ParamsFileError,
    PARAMS_KEY,
};
pub use value::ParamValue;
pub use write::{quote, quote_into, value_to_yaml};

pub const ROS_ARGS_FLAG: &str = "--ros-args";
pub const ROS_ARGS_END: &str = "--";

/// Log severities rcl understands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogSeverity {
    Unset = 0,
    Debug = 10,
    Info = 20,
    Warn = 30,
    Error = 40,
    Fatal = 50,
}

impl LogSeverity {
    /// Case-insensitive, as `rcutils_logging_severity_level_from_string`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_uppercase().as_str() {
            "UNSET" => Some(LogSeverity::Unset),
            "DEBUG" => Some(LogSeverity::Debug),
            "INFO" => Some(LogSeverity::Info),
            "WARN" => Some(LogSeverity::Warn),
            "ERROR" => Some(LogSeverity::Error),
            "FATAL" => Some(LogSeverity::Fatal),
            _ => None,
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            LogSeverity::Unset => "UNSET",
            LogSeverity::Debug => "DEBUG",
            LogSeverity::Info => "INFO",
            LogSeverity::Warn => "WARN",
            LogSeverity::Error => "ERROR",
            LogSeverity::Fatal => "FATAL",
        }
    }
}

/// One parameter source, in command-line order.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamSource {
    /// `-p [node:]name:=value`; `node` is `/**` when no node prefix was given.
    Rule {
        node: String,
        name: String,
        value: ParamValue,
    },
    /// `--params-file FILE`.
    File(PathBuf),
}

/// Everything the ROS part of the command line said.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RosArgs {
    /// Remap rules in order (the first matching rule wins).
    pub remaps: Vec<RemapRule>,
    /// Parameter rules and files in order (later ones win).
    pub params: Vec<ParamSource>,
    /// `--log-level level`.
    pub log_level: Option<LogSeverity>,
    /// `--log-level logger:=level`, in order.
    pub logger_levels: Vec<(String, LogSeverity)>,
    pub enclave: Option<String>,
    pub log_config_file: Option<String>,
    pub log_file_name: Option<String>,
    /// `--enable-rosout-logs` (true) / `--disable-rosout-logs` (false), last one wins.
    pub rosout_logs: Option<bool>,
    pub stdout_logs: Option<bool>,
    pub external_lib_logs: Option<bool>,
    /// Things worth telling the user (ignored or deprecated arguments).
    pub notes: Vec<String>,
}

/// A command line that rcl would refuse.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArgsError {
    /// Index of the offending argument in the argv given to [`parse_args`].
    pub index: usize,
    pub arg: String,
    pub reason: String,
}

impl fmt::Display for ArgsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid ROS argument #{} '{}': {}",
            self.index, self.arg, self.reason
        )
    }
}

impl std::error::Error for ArgsError {}

/// A parameter file that could not be read or parsed.
#[derive(Debug)]
pub enum LoadError {
    Io { path: PathBuf, reason: String },
    Parse(ParamsFileError),
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Io { path, reason } => {
                write!(f, "cannot read parameter file {}: {reason}", path.display())
            }
            LoadError::Parse(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LoadError {}

/// Splits `argv` (including the program name, as `std::env::args()` gives it) into the ROS
/// arguments and the rest, which keeps the program name and everything not ROS's in order.
pub fn parse_args<I, S>(argv: I) -> Result<(RosArgs, Vec<String>), ArgsError>
where
    I: IntoIterator<Item = S>,
    S: Into<String>,
{
    let argv: Vec<String> = argv.into_iter().map(Into::into).collect();
    let mut ros = RosArgs::default();
    let mut rest = Vec::new();
    let mut in_ros = false;
    let mut i = 0;
    while i < argv.len() {
        let arg = argv[i].as_str();
        let bad = |reason: String| ArgsError {
            index: i,
            arg: arg.to_string(),
            reason,
        };
        if !in_ros {
            if arg == ROS_ARGS_FLAG {
                in_ros = true;
            } else if i > 0 && arg.contains(":=") && parse_remap_rule(arg).is_ok() {
                if let Ok(rule) = parse_remap_rule(arg) {
                    ros.notes.push(format!(
                        "remap rule '{arg}' outside --ros-args is deprecated; use '--ros-args -r {arg}'"
                    ));
                    ros.remaps.push(rule);
                }
            } else {
                rest.push(arg.to_string());
            }
            i += 1;
            continue;
        }
        if arg == ROS_ARGS_FLAG {
            i += 1;
            continue;
        }
        if arg == ROS_ARGS_END {
            in_ros = false;
            i += 1;
            continue;
        }
        let takes_value = matches!(
            arg,
            "-p" | "--param"
                | "-r"
                | "--remap"
                | "--params-file"
                | "--log-level"
                | "-e"
                | "--enclave"
                | "--log-config-file"
                | "--log-file-name"
        );
        if takes_value {
            let Some(value) = argv.get(i + 1) else {
                return Err(bad(format!("'{arg}' needs a value after it")));
            };
            let value = value.as_str();
            match arg {
                "-p" | "--param" => {
                    let (node, name, v) = parse_param_rule(value)
                        .map_err(|r| bad(format!("cannot parse parameter rule '{value}': {r}")))?;
                    ros.params.push(ParamSource::Rule {
                        node,
                        name,
                        value: v,
                    });
                }
                "-r" | "--remap" => {
                    let rule = parse_remap_rule(value)
                        .map_err(|r| bad(format!("cannot parse remap rule '{value}': {r}")))?;
                    ros.remaps.push(rule);
                }
                "--params-file" => ros.params.push(ParamSource::File(PathBuf::from(value))),
                "--log-level" => parse_log_level(value, &mut ros)
                    .map_err(|r| bad(format!("cannot parse log level '{value}': {r}")))?,
                "-e" | "--enclave" => {
                    ros.notes.push(format!(
                        "enclave '{value}' ignored: this node does not use DDS security"
                    ));
                    ros.enclave = Some(value.to_string());
                }
                "--log-config-file" => {
                    ros.notes.push(format!(
                        "log config file '{value}' ignored: no external logger"
                    ));
                    ros.log_config_file = Some(value.to_string());
                }
                _ => {
                    ros.notes.push(format!(
                        "log file name '{value}' ignored: no log files are written"
                    ));
                    ros.log_file_name = Some(value.to_string());
                }
            }
            i += 2;
            continue;
        }
        let flag = |suffix: &str| -> Option<bool> {
            if arg.strip_prefix("--enable-") == Some(suffix) {
                Some(true)
            } else if arg.strip_prefix("--disable-") == Some(suffix) {
                Some(false)
            } else {
                None
            }
        };
        if let Some(on) = flag("rosout-logs") {
            ros.rosout_logs = Some(on);
        } else if let Some(on) = flag("stdout-logs") {
            ros.stdout_logs = Some(on);
        } else if let Some(on) = flag("external-lib-logs") {
            ros.external_lib_logs = Some(on);
        } else {
            return Err(bad("unknown ROS argument".to_string()));
        }
        i += 1;
    }
    Ok((ros, rest))
}

/// `[node:]name:=value` where `name` is tokens (or `/`) joined by `.`.
fn parse_param_rule(text: &str) -> Result<(String, String, ParamValue), String> {
    let mut la = Lookahead::new(text);
    let mut node = "/**".to_string();
    if la.peek2() == (Lexeme::Token, Lexeme::Colon) {
        node = la.accept().1.to_string();
        la.accept();
    }
    let start = la.pos();
    loop {
        // One name part: tokens and slashes.
        match la.peek() {
            Lexeme::Token | Lexeme::ForwardSlash => {}
            Lexeme::WildOne | Lexeme::WildMulti => {
                return Err("wildcards in parameter names are not implemented".into())
            }
            other => {
                return Err(format!(
                    "expected a parameter name at offset {}, found {}",
                    la.pos(),
                    other.describe()
                ))
            }
        }
        while matches!(la.peek(), Lexeme::Token | Lexeme::ForwardSlash) {
            la.accept();
        }
        match la.peek() {
            Lexeme::Separator => break,
            Lexeme::Dot => {
                la.accept();
            }
            other => {
                return Err(format!(
                    "expected '.' or ':=' at offset {}, found {}",
                    la.pos(),
                    other.describe()
                ))
            }
        }
    }
    let name = la.text_from(start).to_string();
    la.accept(); // ':='
    let value = parse_yaml_value(la.rest(), &format!("-p {text}")).map_err(|e| e.reason)?;
    Ok((node, name, value))
}

/// `level` or `logger_name:=level`.
fn parse_log_level(text: &str, ros: &mut RosArgs) -> Result<(), String> {
    match text.rsplit_once(":=") {
        Some((logger, level)) => {
            if logger.is_empty() {
                return Err("the logger name is empty".into());
            }
            let sev =
                LogSeverity::parse(level).ok_or_else(|| format!("'{level}' is not a log level"))?;
            ros.logger_levels.push((logger.to_string(), sev));
        }
        None => {
            let sev =
                LogSeverity::parse(text).ok_or_else(|| format!("'{text}' is not a log level"))?;
            ros.log_level = Some(sev);
        }
    }
    Ok(())
}

impl RosArgs {
    /// The node's name and namespace after `__node` / `__ns` rules.
    pub fn node_identity(&self, name: &str, namespace: &str) -> Result<NodeIdentity, NameError> {
        resolve_node(&self.remaps, name, namespace)
    }

    /// A topic name, expanded for `node` and remapped.
    pub fn resolve_topic(&self, node: &NodeIdentity, name: &str) -> Result<String, NameError> {
        resolve_name(&self.remaps, node, name, NameKind::Topic)
    }

    /// A service name, expanded for `node` and remapped.
    pub fn resolve_service(&self, node: &NodeIdentity, name: &str) -> Result<String, NameError> {
        resolve_name(&self.remaps, node, name, NameKind::Service)
    }

    /// The effective level for `logger` (a logger-specific setting, else the default one).
    pub fn level_for(&self, logger: &str) -> Option<LogSeverity> {
        self.logger_levels
            .iter()
            .rev()
            .find(|(l, _)| l == logger)
            .map(|(_, s)| *s)
            .or(self.log_level)
    }

    /// Reads the parameter files and merges them with the `-p` rules in command-line order.
    /// Relative file paths are taken relative to `base` (normally the working directory).
    pub fn load_parameter_overrides(&self, base: &Path) -> Result<ParameterOverrides, LoadError> {
        self.load_parameter_overrides_with(base, |p| std::fs::read_to_string(p))
    }

    /// Where the overrides for the node `fqn` come from, in the order they are applied (a
    /// name set twice is listed once, with its last source): `-p name:=value` or
    /// `--params-file PATH`. For error messages; a file that cannot be read is skipped here
    /// (loading the overrides reports it).
    pub fn parameter_origins(&self, base: &Path, fqn: &str) -> Vec<(String, String)> {
        self.parameter_origins_with(base, fqn, |p| std::fs::read_to_string(p))
    }

    /// As [`Self::parameter_origins`], with the file reader supplied (for tests).
    pub fn parameter_origins_with<F>(
        &self,
        base: &Path,
        fqn: &str,
        mut read: F,
    ) -> Vec<(String, String)>
    where
        F: FnMut(&Path) -> std::io::Result<String>,
    {
        let mut out: Vec<(String, String)> = Vec::new();
        let mut note = |names: Vec<(String, ParamValue)>,
                        origin: &dyn Fn(&ParamValue) -> String| {
            for (name, value) in names {
                out.retain(|(n, _)| n != &name);
                let o = origin(&value);
                out.push((name, o));
            }
        };
        for src in &self.params {
            match src {
                ParamSource::Rule { node, name, value } => {
                    let mut one = ParameterOverrides::default();
                    one.set(node, name, value.clone());
                    note(one.for_node(fqn), &|v| format!("-p {name}:={v}"));
                }
                ParamSource::File(p) => {
                    let path = if p.is_absolute() {
                        p.clone()
                    } else {
                        base.join(p)
                    };
                    let Ok(text) = read(&path) else { continue };
                    let file = path.display().to_string();
                    if let Ok(parsed) = parse_params_yaml(&text, &file) {
                        note(parsed.for_node(fqn), &|_| format!("--params-file {file}"));
                    }
                }
            }
        }
        out
    }

    /// As [`Self::load_parameter_overrides`], with the file reader supplied (for tests).
    pub fn load_parameter_overrides_with<F>(
        &self,
        base: &Path,
        mut read: F,
    ) -> Result<ParameterOverrides, LoadError>
    where
        F: FnMut(&Path) -> std::io::Result<String>,
    {
        let mut out = ParameterOverrides::default();
        for src in &self.params {
            match src {
                ParamSource::Rule { node, name, value } => out.set(node, name, value.clone()),
                ParamSource::File(p) => {
                    let path = if p.is_absolute() {
                        p.clone()
                    } else {
                        base.join(p)
                    };
                    let text = read(&path).map_err(|e| LoadError::Io {
                        path: path.clone(),
                        reason: e.to_string(),
                    })?;
                    let parsed = parse_params_yaml(&text, &path.display().to_string())
                        .map_err(LoadError::Parse)?;
                    out.merge(parsed);
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(v: &[&str]) -> Result<(RosArgs, Vec<String>), ArgsError> {
        parse_args(v.iter().copied())
    }

    #[test]
    fn parameter_origins_name_the_last_source() {
        let (ros, _) = parse(&[
            "prog",
            "--ros-args",
            "--params-file",
            "a.yaml",
            "-p",
            "gait.ts:=2.0",
            "-p",
            "other:gait.tv:=0.5",
            "--params-file",
            "/abs/b.yaml",
            "--params-file",
            "missing.yaml",
        ])
        .unwrap();
        let files = |p: &Path| {
            match p.to_str() {
            Some("/base/a.yaml") => Ok("/**:\n  ros__parameters:\n    gait:\n      ts: 1.0\n      td: 0.5\n".to_string()),
            Some("/abs/b.yaml") => Ok("pta_walker:\n  ros__parameters:\n    gait.td: 0.7\nother:\n  ros__parameters:\n    gait.x: 1\n".to_string()),
            _ => Err(std::io::Error::from(std::io::ErrorKind::NotFound)),
        }
        };
        let o = ros.parameter_origins_with(Path::new("/base"), "/pta_walker", files);
        assert_eq!(
            o,
            vec![
                ("gait.ts".to_string(), "-p gait.ts:=2.0".to_string()),
                (
                    "gait.td".to_string(),
                    "--params-file /abs/b.yaml".to_string()
                ),
            ]
        );
    }

    #[test]
    fn no_ros_args() {
        let (ros, rest) = parse(&["prog", "plan", "--out", "x.csv"]).unwrap();
        assert_eq!(ros, RosArgs::default());
        assert_eq!(rest, ["prog", "plan", "--out", "x.csv"]);
        let (_, rest) = parse(&[]).unwrap();
        assert!(rest.is_empty());
    }

    #[test]
    fn full_block_and_rest() {
        let (ros, rest) = parse(&[
            "prog",
            "run",
            "--ros-args",
            "-p",
            "control_rate_hz:=200",
            "--param",
            "gait.names:=[a, b]",
            "--params-file",
            "params/dany_walker.yaml",
            "-r",
            "__ns:=/robot1",
            "--remap",
            "__node:=walker",
            "-r",
            "walker:cmd_vel:=/teleop/cmd_vel",
            "--log-level",
            "debug",
            "--log-level",
            "rcl:=WARN",
            "-e",
            "/enclave",
            "--disable-rosout-logs",
            "--enable-stdout-logs",
            "--",
            "--verbose",
        ])
        .unwrap();
        assert_eq!(rest, ["prog", "run", "--verbose"]);
        assert_eq!(ros.remaps.len(), 3);
        assert_eq!(
            ros.params,
            vec![
                ParamSource::Rule {
                    node: "/**".into(),
                    name: "control_rate_hz".into(),
                    value: ParamValue::Integer(200)
                },
                ParamSource::Rule {
                    node: "/**".into(),
                    name: "gait.names".into(),
                    value: ParamValue::StringArray(vec!["a".into(), "b".into()])
                },
                ParamSource::File("params/dany_walker.yaml".into()),
            ]
        );
        assert_eq!(ros.log_level, Some(LogSeverity::Debug));
        assert_eq!(
            ros.logger_levels,
            vec![("rcl".to_string(), LogSeverity::Warn)]
        );
        assert_eq!(ros.level_for("rcl"), Some(LogSeverity::Warn));
        assert_eq!(ros.level_for("other"), Some(LogSeverity::Debug));
        assert_eq!(ros.enclave.as_deref(), Some("/enclave"));
        assert!(ros.notes.iter().any(|n| n.contains("enclave")));
        assert_eq!(ros.rosout_logs, Some(false));
        assert_eq!(ros.stdout_logs, Some(true));
        let id = ros.node_identity("pta_walker", "/").unwrap();
        assert_eq!(id.fully_qualified_name(), "/robot1/walker");
        assert_eq!(
            ros.resolve_topic(&id, "cmd_vel").unwrap(),
            "/teleop/cmd_vel"
        );
        assert_eq!(
            ros.resolve_topic(&id, "joint_trajectory").unwrap(),
            "/robot1/joint_trajectory"
        );
        assert_eq!(
            ros.resolve_topic(&id, "~/state").unwrap(),
            "/robot1/walker/state"
        );
    }

    #[test]
    fn several_blocks_and_repeated_flag() {
        let (ros, rest) = parse(&[
            "prog",
            "--ros-args",
            "-p",
            "a:=1",
            "--ros-args",
            "-p",
            "b:=2",
            "--",
            "x",
            "--ros-args",
            "-p",
            "c:=3",
        ])
        .unwrap();
        assert_eq!(rest, ["prog", "x"]);
        assert_eq!(ros.params.len(), 3);
    }

    #[test]
    fn node_prefixed_param_and_slashes() {
        let (ros, _) = parse(&["p", "--ros-args", "-p", "walker:a.b/c.d:=1.5"]).unwrap();
        assert_eq!(
            ros.params,
            vec![ParamSource::Rule {
                node: "walker".into(),
                name: "a.b/c.d".into(),
                value: ParamValue::Double(1.5)
            }]
        );
        // Values keep everything after the first ':=' and are typed as YAML.
        let (ros, _) = parse(&[
            "p",
            "--ros-args",
            "-p",
            "s:=a:=b",
            "-p",
            "q:='7'",
            "-p",
            "t:=True",
        ])
        .unwrap();
        let values: Vec<&ParamValue> = ros
            .params
            .iter()
            .filter_map(|p| match p {
                ParamSource::Rule { value, .. } => Some(value),
                ParamSource::File(_) => None,
            })
            .collect();
        assert_eq!(
            values,
            vec![
                &ParamValue::String("a:=b".into()),
                &ParamValue::String("7".into()),
                &ParamValue::Bool(true)
            ]
        );
    }

    #[test]
    fn deprecated_remap_outside_block() {
        let (ros, rest) = parse(&["prog", "a:=b", "plan"]).unwrap();
        assert_eq!(rest, ["prog", "plan"]);
        assert_eq!(ros.remaps.len(), 1);
        assert!(ros.notes[0].contains("deprecated"));
        // Not a valid rule: left for clap.
        let (ros, rest) = parse(&["prog", "a b:=c"]).unwrap();
        assert!(ros.remaps.is_empty());
        assert_eq!(rest, ["prog", "a b:=c"]);
    }

    #[test]
    fn errors() {
        let cases: &[(&[&str], &str)] = &[
            (&["p", "--ros-args", "-p"], "needs a value"),
            (&["p", "--ros-args", "-r"], "needs a value"),
            (&["p", "--ros-args", "--params-file"], "needs a value"),
            (&["p", "--ros-args", "-p", "novalue"], "parameter rule"),
            (&["p", "--ros-args", "-p", "a:="], "no value"),
            (&["p", "--ros-args", "-p", "1a:=1"], "parameter name"),
            (&["p", "--ros-args", "-p", "a..b:=1"], "parameter name"),
            (&["p", "--ros-args", "-p", "a.*:=1"], "wildcards"),
            (&["p", "--ros-args", "-p", "a:=[1, x]"], "same type"),
            (&["p", "--ros-args", "-p", "a:={b: 1}"], "mapping"),
            (&["p", "--ros-args", "-r", "a"], "remap rule"),
            (
                &["p", "--ros-args", "-r", "__ns:=relative"],
                "fully qualified",
            ),
            (
                &["p", "--ros-args", "--log-level", "loud"],
                "not a log level",
            ),
            (&["p", "--ros-args", "--log-level", ":=info"], "logger name"),
            (&["p", "--ros-args", "--bogus"], "unknown ROS argument"),
            (&["p", "--ros-args", "run"], "unknown ROS argument"),
        ];
        for (argv, want) in cases {
            let e = parse(argv).expect_err(&format!("{argv:?}"));
            assert!(e.to_string().contains(want), "{argv:?}: {e}");
        }
        let e = parse(&["p", "--ros-args", "-p", "a:=1", "--oops"]).unwrap_err();
        assert_eq!(e.index, 4);
        assert_eq!(e.arg, "--oops");
    }

    #[test]
    fn overrides_from_rules_and_files_in_order() {
        let (ros, _) = parse(&[
            "p",
            "--ros-args",
            "-p",
            "a:=1",
            "--params-file",
            "f.yaml",
            "-p",
            "c:=3",
            "-p",
            "walker:d:=4",
        ])
        .unwrap();
        let file = "walker:\n  ros__parameters:\n    a: 10\n    b: 20\n/**:\n  ros__parameters:\n    c: 30\n";
        let o = ros
            .load_parameter_overrides_with(Path::new("/base"), |p| {
                assert_eq!(p, Path::new("/base/f.yaml"));
                Ok(file.to_string())
            })
            .unwrap();
        let p = o.for_node("/walker");
        assert_eq!(
            p,
            vec![
                ("a".to_string(), ParamValue::Integer(10)),
                ("c".to_string(), ParamValue::Integer(3)),
                ("b".to_string(), ParamValue::Integer(20)),
                ("d".to_string(), ParamValue::Integer(4)),
            ]
        );
        // `-p walker:` only reaches /walker.
        assert!(o.for_node("/ns/walker").iter().all(|(n, _)| n != "d"));

        let e = ros
            .load_parameter_overrides_with(Path::new("/base"), |_| {
                Err(std::io::Error::new(std::io::ErrorKind::NotFound, "gone"))
            })
            .unwrap_err();
        assert!(e.to_string().contains("/base/f.yaml"), "{e}");
        let e = ros
            .load_parameter_overrides_with(Path::new("/base"), |_| Ok("walker: [".to_string()))
            .unwrap_err();
        assert!(e.to_string().starts_with("/base/f.yaml:"), "{e}");
    }

    #[test]
    fn real_file_io() {
        let dir = std::env::temp_dir().join(format!("pta_args_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("p.yaml");
        std::fs::write(&f, "/**:\n  ros__parameters:\n    x: 0.5\n").unwrap();
        let (ros, _) = parse(&["p", "--ros-args", "--params-file", f.to_str().unwrap()]).unwrap();
        let o = ros.load_parameter_overrides(Path::new("/")).unwrap();
        assert_eq!(
            o.for_node("/any"),
            vec![("x".to_string(), ParamValue::Double(0.5))]
        );
        let (ros, _) = parse(&["p", "--ros-args", "--params-file", "missing.yaml"]).unwrap();
        assert!(ros.load_parameter_overrides(&dir).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
