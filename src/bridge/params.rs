//! The walker's configuration as ROS 2 parameters: values converted between the parameter
//! grammar ([`ParamValue`]) and the core's ([`Value`]), parameter files (`<node>:
//! ros__parameters:`, `/**` and rcl's other wildcards) read onto a [`Params`], and a
//! [`Params`] written back as a parameter file. The node-level parameters that are not the
//! walker's ([`NODE_PARAMS`]) are known here too, so that a file setting them is no error.

use pta_core::{ConfigError, Params, Value, DESCRIPTORS};
use ros_args::{parse_params_yaml, value_to_yaml, ParamValue, ParamsFileError};
use std::path::Path;

/// The bundled parameter file (Dany Walker defaults), compiled in.
pub const BUNDLED_PARAMS: &str = include_str!("../../params/dany_walker.yaml");
/// The node's default fully qualified name, as the bundled parameter file names it.
pub const DEFAULT_NODE_FQN: &str = "/pta_walker";

/// Parameters of the node that are not the walker's: name, default, description.
pub const NODE_PARAMS: &[(&str, &str, &str)] = &[(
    "record_path",
    "",
    "write a rosbag2 (MCAP) recording of all topics to this path; empty: no recording",
)];

/// Integer parameters of the node that are not the walker's: name, default, range,
/// description.
pub const NODE_INT_PARAMS: &[(&str, i64, (i64, i64), &str)] = &[(
    "realtime.priority",
    0,
    (0, 99),
    "SCHED_FIFO priority of the control thread (RustDDS's receive thread one below) with all memory locked; start-up fails if that is not permitted; 0: the normal scheduler",
)];

/// A parameter file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        source: std::io::Error,
    },
    /// Not a ROS 2 parameter file (names the file, line, column and key).
    #[error("{0}")]
    File(ParamsFileError),
    #[error("{file}: no parameters for node {node} (no `{node}: ros__parameters:` or `/**: ros__parameters:` section)")]
    NoSection { file: String, node: String },
    #[error("{file}: {key}: {reason}")]
    Value {
        file: String,
        key: String,
        reason: String,
    },
}

/// The core's value of a parameter value; arrays other than of strings are no setting's type.
pub fn to_core_value(v: &ParamValue) -> Option<Value> {
    Some(match v {
        ParamValue::Bool(b) => Value::Bool(*b),
        ParamValue::Integer(i) => Value::Integer(*i),
        ParamValue::Double(d) => Value::Double(*d),
        ParamValue::String(s) => Value::String(s.clone()),
        ParamValue::StringArray(a) => Value::StringArray(a.clone()),
        ParamValue::BoolArray(_) | ParamValue::IntegerArray(_) | ParamValue::DoubleArray(_) => {
            return None
        }
    })
}

/// The parameter value of a core value.
pub fn from_core_value(v: Value) -> ParamValue {
    match v {
        Value::Bool(b) => ParamValue::Bool(b),
        Value::Integer(i) => ParamValue::Integer(i),
        Value::Double(d) => ParamValue::Double(d),
        Value::String(s) => ParamValue::String(s),
        Value::StringArray(a) => ParamValue::StringArray(a),
    }
}

/// A parameter's current value, or None if the walker has no such parameter.
pub fn get(p: &Params, name: &str) -> Option<ParamValue> {
    p.get(name).map(from_core_value)
}

/// Sets one parameter after checking its type and range ([`Params::set`]); nothing changes on
/// error.
pub fn set(p: &mut Params, name: &str, value: &ParamValue) -> Result<(), ConfigError> {
    match to_core_value(value) {
        Some(v) => p.set(name, &v),
        None => match pta_core::descriptor(name) {
            Some(d) => Err(ConfigError::new(
                name,
                format!("expected a {}, got {value}", d.kind.name()),
            )),
            None => Err(ConfigError::new(name, "no such parameter")),
        },
    }
}

/// The bundled Dany Walker defaults.
pub fn bundled() -> Result<Params, LoadError> {
    let mut p = Params::built_in();
    apply_yaml(
        &mut p,
        BUNDLED_PARAMS,
        "params/dany_walker.yaml (bundled)",
        DEFAULT_NODE_FQN,
    )?;
    Ok(p)
}

/// Loads a ROS 2 parameter file on top of the bundled defaults, for the node
/// [`DEFAULT_NODE_FQN`]; a file with nothing for it is an error.
pub fn load_file(path: &Path) -> Result<Params, LoadError> {
    let mut p = bundled()?;
    apply_file(&mut p, path, DEFAULT_NODE_FQN)?;
    Ok(p)
}

/// Applies a ROS 2 parameter file on top of `p`, for the node with fully qualified name
/// `fqn`. Nothing changes on error.
pub fn apply_file(p: &mut Params, path: &Path, fqn: &str) -> Result<(), LoadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Io {
        file: file.clone(),
        source,
    })?;
    apply_yaml(p, &text, &file, fqn)
}

/// [`apply_file`] for a file's text; `file` names it in errors.
pub fn apply_yaml(p: &mut Params, text: &str, file: &str, fqn: &str) -> Result<(), LoadError> {
    let overrides = parse_params_yaml(text, file).map_err(LoadError::File)?;
    let addressed = overrides
        .nodes
        .iter()
        .any(|n| n.node == "/**" || n.node == fqn || ros_args::node_key_matches(&n.node, fqn));
    let entries = overrides.for_node(fqn);
    if !addressed {
        return Err(LoadError::NoSection {
            file: file.to_string(),
            node: fqn.to_string(),
        });
    }
    apply_all(p, &entries, file)
}

/// Applies (name, value) pairs, then the cross-checks; `origin` names where they came from in
/// errors. Node parameters ([`NODE_PARAMS`], [`NODE_INT_PARAMS`]) must be strings or integers in
/// range and are otherwise left to the node. Nothing changes on error.
pub fn apply_all(
    p: &mut Params,
    entries: &[(String, ParamValue)],
    origin: &str,
) -> Result<(), LoadError> {
    let value_error = |key: &str, reason: String| LoadError::Value {
        file: origin.to_string(),
        key: key.to_string(),
        reason,
    };
    let mut next = p.clone();
    for (key, value) in entries {
        if NODE_PARAMS.iter().any(|(n, _, _)| n == key) {
            if !matches!(value, ParamValue::String(_)) {
                return Err(value_error(key, format!("expected a string, got {value}")));
            }
            continue;
        }
        if let Some((_, _, (lo, hi), _)) = NODE_INT_PARAMS.iter().find(|(n, ..)| n == key) {
            match value {
                ParamValue::Integer(i) if lo <= i && i <= hi => {}
                _ => {
                    return Err(value_error(
                        key,
                        format!("expected an integer from {lo} to {hi}, got {value}"),
                    ))
                }
            }
            continue;
        }
        set(&mut next, key, value).map_err(|e| value_error(key, e.reason))?;
    }
    next.validate().map_err(|e| value_error(&e.key, e.reason))?;
    *p = next;
    Ok(())
}

/// Every walker parameter as a ROS 2 parameter file for the node `fqn` (one dotted name per
/// line), which [`apply_file`] reads back to the same values.
pub fn to_yaml(p: &Params, fqn: &str) -> String {
    let mut s = format!("{fqn}:\n  ros__parameters:\n");
    for d in DESCRIPTORS {
        if let Some(v) = get(p, d.name) {
            s.push_str(&format!("    {}: {}\n", d.name, value_to_yaml(&v)));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_defaults_load_and_cover_every_parameter() {
        let p = bundled().expect("bundled params load");
        let entries = parse_params_yaml(BUNDLED_PARAMS, "bundled")
            .expect("parse")
            .for_node(DEFAULT_NODE_FQN);
        for d in DESCRIPTORS {
            assert!(
                entries.iter().any(|(k, _)| k == d.name),
                "bundled file lacks {}",
                d.name
            );
            assert!(get(&p, d.name).is_some());
        }
        assert_eq!(p.robot.left_leg_joints.len(), 5);
    }

    #[test]
    fn file_errors_name_file_key_and_reason() {
        let text = "pta_walker:\n  ros__parameters:\n    gait:\n      tv_ratio: 1.5\n";
        let mut p = bundled().expect("bundled");
        let e = apply_yaml(&mut p, text, "x.yaml", DEFAULT_NODE_FQN)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("x.yaml") && e.contains("gait.tv_ratio") && e.contains("above the maximum"),
            "{e}"
        );
        let e = apply_yaml(
            &mut p,
            "pta_walker:\n  ros__parameters:\n    gait.bogus: 1\n",
            "y.yaml",
            DEFAULT_NODE_FQN,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("y.yaml") && e.contains("gait.bogus") && e.contains("no such parameter"),
            "{e}"
        );
        let e = apply_yaml(
            &mut p,
            "other_node:\n  ros__parameters: {}\n",
            "z.yaml",
            DEFAULT_NODE_FQN,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("z.yaml") && e.contains("no parameters for node /pta_walker"),
            "{e}"
        );
        let e = apply_yaml(&mut p, "pta_walker: [", "s.yaml", DEFAULT_NODE_FQN)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.yaml:") && e.contains("YAML syntax error"),
            "{e}"
        );
    }

    #[test]
    fn an_empty_section_for_the_node_is_no_error() {
        let mut p = bundled().expect("bundled");
        let before = p.clone();
        apply_yaml(
            &mut p,
            "/**:\n  ros__parameters: {}\n",
            "e.yaml",
            DEFAULT_NODE_FQN,
        )
        .expect("nothing to change");
        assert_eq!(p, before);
    }

    #[test]
    fn wildcard_and_namespaced_sections_apply() {
        let text = "/**:\n  ros__parameters:\n    control.rate_hz: 500.0\n/robots/walker:\n  ros__parameters:\n    control:\n      window_points: 7\n";
        let mut p = bundled().expect("bundled");
        apply_yaml(&mut p, text, "w.yaml", "/robots/walker").expect("apply");
        assert_eq!(p.control.rate_hz, 500.0);
        assert_eq!(p.control.window_points, 7);
    }

    #[test]
    fn yaml_dump_reads_back_to_the_same_values() {
        let mut p = bundled().expect("bundled");
        set(&mut p, "gait.step_length", &ParamValue::Double(-0.0625)).expect("set");
        set(
            &mut p,
            "robot.urdf_path",
            &ParamValue::String("/a \"quoted\" path\\x\r\t\u{1}end".into()),
        )
        .expect("set");
        set(&mut p, "command.steps", &ParamValue::Integer(7)).expect("set");
        let text = to_yaml(&p, "/ns/walker");
        let mut q = bundled().expect("bundled");
        apply_yaml(&mut q, &text, "dump", "/ns/walker").expect("reads back");
        assert_eq!(p, q, "{text}");
    }
}
