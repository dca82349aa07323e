//! ROS 2 parameter YAML (`--params-file`), read the way `rcl_yaml_param_parser` reads it.
//!
//! ```yaml
//! /robot:                 # optional namespace levels, joined with '/'
//!   pta_walker:           # node name ('*' for any node, '/**' for any node anywhere)
//!     ros__parameters:
//!       control_rate_hz: 200
//!       gait:             # nested mappings give dotted names: gait.step_length
//!         step_length: 0.1
//! ```
//!
//! Node keys are normalised to start with `/`. Matching a node's fully qualified name
//! ([`ParameterOverrides::for_node`]): `/**` entries first, then other wildcard entries
//! (`/**/name`, `/ns/*`), then the exact name, each overriding the previous; within one key,
//! later files and later `-p` rules override earlier ones (rcl merges them in command-line
//! order). rclcpp and rclpy themselves only match `/**` and the exact name; the other wildcard
//! forms are the ones `launch_ros` and `ros2 param load` accept.

use std::fmt;

use yaml_rust2::parser::{Event, Parser};
use yaml_rust2::scanner::{Marker, TScalarStyle};

use super::names::{validate_namespace, validate_node_name};
use super::value::{type_scalar, type_sequence, ParamValue, Scalar};

/// The key that separates node names from parameters.
pub const PARAMS_KEY: &str = "ros__parameters";

/// A problem in a parameter file, naming the file, the position and the key.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsFileError {
    /// The file (or `-p` rule) being read.
    pub origin: String,
    /// 1-based line and column, where known.
    pub line: Option<usize>,
    pub col: Option<usize>,
    /// The key path involved (`/ns/node: ros__parameters: a.b`), where known.
    pub key: Option<String>,
    pub reason: String,
}

impl fmt::Display for ParamsFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.col {
                write!(f, ":{c}")?;
            }
        }
        if let Some(k) = &self.key {
            write!(f, ": key '{k}'")?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for ParamsFileError {}

/// Parameters for one node key, in first-appearance order (a repeated name keeps its place
/// and takes the new value).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NodeParams {
    /// Normalised node key: `/**`, `/ns/node`, `/**/node`, `/ns/*`, `/node`.
    pub node: String,
    pub params: Vec<(String, ParamValue)>,
}

impl NodeParams {
    fn set(&mut self, name: String, value: ParamValue) {
        match self.params.iter_mut().find(|(n, _)| *n == name) {
            Some(slot) => slot.1 = value,
            None => self.params.push((name, value)),
        }
    }
}

/// All parameter overrides from the command line (`-p` rules and `--params-file` files),
/// merged in command-line order, keyed by node.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParameterOverrides {
    pub nodes: Vec<NodeParams>,
}

impl ParameterOverrides {
    /// Sets `name` for node key `node` (normalised to a leading `/`).
    pub fn set(&mut self, node: &str, name: &str, value: ParamValue) {
        let key = normalize_node_key(node);
        let entry = match self.nodes.iter().position(|n| n.node == key) {
            Some(i) => &mut self.nodes[i],
            None => {
                self.nodes.push(NodeParams {
                    node: key,
                    params: vec![],
                });
                let last = self.nodes.len() - 1;
                &mut self.nodes[last]
            }
        };
        entry.set(name.to_string(), value);
    }

    /// Merges `other` into `self`, `other` winning.
    pub fn merge(&mut self, other: ParameterOverrides) {
        for n in other.nodes {
            for (name, value) in n.params {
                self.set(&n.node, &name, value);
            }
        }
    }

    /// The parameters that apply to the node with fully qualified name `fqn`, in order of
    /// first appearance: `/**` first, then other matching wildcard keys, then the exact key.
    pub fn for_node(&self, fqn: &str) -> Vec<(String, ParamValue)> {
        let mut out = NodeParams::default();
        let global = self.nodes.iter().filter(|n| n.node == "/**");
        let wild = self
            .nodes
            .iter()
            .filter(|n| n.node != "/**" && n.node.contains('*') && node_key_matches(&n.node, fqn));
        let exact = self.nodes.iter().filter(|n| n.node == fqn);
        for n in global.chain(wild).chain(exact) {
            for (name, value) in &n.params {
                out.set(name.clone(), value.clone());
            }
        }
        out.params
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.iter().all(|n| n.params.is_empty())
    }
}

/// `node` -> `/node`; `/**` and absolute keys are kept.
pub fn normalize_node_key(node: &str) -> String {
    if node.starts_with('/') {
        node.to_string()
    } else {
        format!("/{node}")
    }
}

/// Does node key `pattern` (tokens separated by `/`, where `*` is exactly one token and `**`
/// any number, including none) match the fully qualified node name `fqn`?
pub fn node_key_matches(pattern: &str, fqn: &str) -> bool {
    let p: Vec<&str> = pattern.split('/').filter(|s| !s.is_empty()).collect();
    let n: Vec<&str> = fqn.split('/').filter(|s| !s.is_empty()).collect();
    fn go(p: &[&str], n: &[&str]) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some((&"**", rest)) => (0..=n.len()).any(|k| go(rest, &n[k..])),
            Some((&tok, rest)) => match n.split_first() {
                Some((&first, nrest)) => (tok == "*" || tok == first) && go(rest, nrest),
                None => false,
            },
        }
    }
    go(&p, &n)
}

/// rcl `__validate_name` for a node key: `/**` alone, or `[namespace/]name` where the
/// namespace may be `/**` and the name may be `*`.
fn validate_node_key(key: &str) -> Result<(), String> {
    if key == "/**" {
        return Ok(());
    }
    let (ns, name) = match key.rfind('/') {
        None => (None, key),
        Some(i) => {
            let ns = &key[..i];
            let ns = if ns.starts_with('/') {
                ns.to_string()
            } else {
                format!("/{ns}")
            };
            (Some(ns), &key[i + 1..])
        }
    };
    if let Some(ns) = ns {
        if ns != "/**" {
            validate_namespace(&ns).map_err(|e| format!("bad namespace in node key: {e}"))?;
        }
    }
    if name != "*" {
        validate_node_name(name).map_err(|e| format!("bad node name in node key: {e}"))?;
    }
    Ok(())
}

/// A parsed YAML node with its position.
#[derive(Debug)]
enum Y {
    Scalar {
        text: String,
        quoted: bool,
        at: Marker,
    },
    Seq {
        items: Vec<Y>,
        at: Marker,
    },
    Map {
        entries: Vec<(Y, Y)>,
        at: Marker,
    },
    Alias {
        at: Marker,
    },
}

impl Y {
    fn at(&self) -> Marker {
        match self {
            Y::Scalar { at, .. } | Y::Seq { at, .. } | Y::Map { at, .. } | Y::Alias { at } => *at,
        }
    }
}

struct Ctx<'a> {
    origin: &'a str,
}

impl Ctx<'_> {
    fn error(
        &self,
        at: Option<Marker>,
        key: Option<&str>,
        reason: impl Into<String>,
    ) -> ParamsFileError {
        ParamsFileError {
            origin: self.origin.to_string(),
            line: at.map(|m| m.line()),
            col: at.map(|m| m.col() + 1),
            key: key.map(str::to_string),
            reason: reason.into(),
        }
    }
}

/// Reads the YAML event stream into trees, one per document.
fn read_documents(text: &str, ctx: &Ctx<'_>) -> Result<Vec<Y>, ParamsFileError> {
    let mut parser = Parser::new_from_str(text);
    let mut docs = Vec::new();
    // Stack of containers being built: (node, pending map key).
    let mut stack: Vec<(Y, Option<Y>)> = Vec::new();
    // Bounded by the input: every event consumes input or ends the stream.
    loop {
        let (event, mark) = parser.next_token().map_err(|e| {
            ctx.error(
                Some(*e.marker()),
                None,
                format!("YAML syntax error: {}", e.info()),
            )
        })?;
        let finished: Option<Y> = match event {
            Event::StreamEnd => break,
            Event::Nothing | Event::StreamStart | Event::DocumentStart | Event::DocumentEnd => None,
            Event::Alias(_) => Some(Y::Alias { at: mark }),
            Event::Scalar(text, style, _, _) => Some(Y::Scalar {
                text,
                quoted: matches!(
                    style,
                    TScalarStyle::SingleQuoted | TScalarStyle::DoubleQuoted
                ),
                at: mark,
            }),
            Event::SequenceStart(_, _) => {
                stack.push((
                    Y::Seq {
                        items: vec![],
                        at: mark,
                    },
                    None,
                ));
                None
            }
            Event::MappingStart(_, _) => {
                stack.push((
                    Y::Map {
                        entries: vec![],
                        at: mark,
                    },
                    None,
                ));
                None
            }
            Event::SequenceEnd | Event::MappingEnd => match stack.pop() {
                Some((node, _)) => Some(node),
                None => return Err(ctx.error(Some(mark), None, "unbalanced YAML structure")),
            },
        };
        let Some(node) = finished else { continue };
        match stack.last_mut() {
            None => docs.push(node),
            Some((Y::Seq { items, .. }, _)) => items.push(node),
            Some((Y::Map { entries, .. }, pending)) => match pending.take() {
                None => *pending = Some(node),
                Some(key) => entries.push((key, node)),
            },
            Some(_) => return Err(ctx.error(Some(mark), None, "unbalanced YAML structure")),
        }
    }
    Ok(docs)
}

fn key_text<'y>(key: &'y Y, ctx: &Ctx<'_>, path: &str) -> Result<&'y str, ParamsFileError> {
    match key {
        Y::Scalar { text, at, .. } => {
            if text.is_empty() {
                Err(ctx.error(Some(*at), Some(path), "empty key"))
            } else {
                Ok(text)
            }
        }
        Y::Alias { at } => Err(ctx.error(Some(*at), Some(path), "YAML aliases are not supported")),
        other => Err(ctx.error(Some(other.at()), Some(path), "keys must be scalars")),
    }
}

fn join_key(path: &str, part: &str, sep: &str) -> String {
    if path.is_empty() {
        part.to_string()
    } else {
        format!("{path}{sep}{part}")
    }
}

fn walk_node_level(
    entries: &[(Y, Y)],
    path: &str,
    ctx: &Ctx<'_>,
    out: &mut ParameterOverrides,
) -> Result<(), ParamsFileError> {
    for (k, v) in entries {
        let key = key_text(k, ctx, path)?;
        if key == PARAMS_KEY {
            if path.is_empty() {
                return Err(ctx.error(
                    Some(k.at()),
                    Some(key),
                    "there is no node name before ros__parameters",
                ));
            }
            validate_node_key(path).map_err(|r| ctx.error(Some(k.at()), Some(path), r))?;
            let node = normalize_node_key(path);
            // The node key counts as present even with nothing under it (`{}`), so that a
            // file addressing the node with no overrides is told from one that does not.
            if !out.nodes.iter().any(|n| n.node == node) {
                out.nodes.push(NodeParams {
                    node: node.clone(),
                    params: vec![],
                });
            }
            match v {
                Y::Map { entries, .. } => walk_params(entries, &node, "", ctx, out)?,
                Y::Scalar {
                    text,
                    quoted: false,
                    ..
                } if text.is_empty() => {
                    // `ros__parameters:` with nothing under it: no parameters, as in rcl.
                    if !out.nodes.iter().any(|n| n.node == node) {
                        out.nodes.push(NodeParams {
                            node,
                            params: vec![],
                        });
                    }
                }
                other => {
                    return Err(ctx.error(
                        Some(other.at()),
                        Some(&format!("{path}: {PARAMS_KEY}")),
                        "ros__parameters must be a mapping of parameter names to values",
                    ))
                }
            }
        } else {
            let sub = join_key(path, key, "/");
            match v {
                Y::Map { entries, .. } => walk_node_level(entries, &sub, ctx, out)?,
                Y::Alias { at } => {
                    return Err(ctx.error(Some(*at), Some(&sub), "YAML aliases are not supported"))
                }
                other => return Err(ctx.error(
                    Some(other.at()),
                    Some(&sub),
                    "a value is not allowed here: node keys must lead to a ros__parameters mapping",
                )),
            }
        }
    }
    Ok(())
}

fn walk_params(
    entries: &[(Y, Y)],
    node: &str,
    prefix: &str,
    ctx: &Ctx<'_>,
    out: &mut ParameterOverrides,
) -> Result<(), ParamsFileError> {
    for (k, v) in entries {
        let shown = format!("{node}: {PARAMS_KEY}: {prefix}");
        let key = key_text(k, ctx, &shown)?;
        let name = join_key(prefix, key, ".");
        let shown = format!("{node}: {PARAMS_KEY}: {name}");
        match v {
            Y::Map { entries, .. } => walk_params(entries, node, &name, ctx, out)?,
            other => {
                let value = yaml_value(other, ctx, &shown)?;
                out.set(node, &name, value);
            }
        }
    }
    Ok(())
}

/// A scalar or a flat sequence of scalars, typed like rcl.
fn yaml_value(y: &Y, ctx: &Ctx<'_>, key: &str) -> Result<ParamValue, ParamsFileError> {
    match y {
        Y::Scalar { text, quoted, at } => {
            if !quoted && text.is_empty() {
                return Err(ctx.error(Some(*at), Some(key), "no value"));
            }
            Ok(type_scalar(text, *quoted).into_value())
        }
        Y::Seq { items, at } => {
            let mut scalars: Vec<Scalar> = Vec::with_capacity(items.len());
            for item in items {
                match item {
                    Y::Scalar { text, quoted, at } => {
                        if !quoted && text.is_empty() {
                            return Err(ctx.error(Some(*at), Some(key), "empty sequence element"));
                        }
                        scalars.push(type_scalar(text, *quoted));
                    }
                    Y::Alias { at } => {
                        return Err(ctx.error(
                            Some(*at),
                            Some(key),
                            "YAML aliases are not supported",
                        ))
                    }
                    other => {
                        return Err(ctx.error(
                            Some(other.at()),
                            Some(key),
                            "sequence elements must be scalars (no nested lists or mappings)",
                        ))
                    }
                }
            }
            type_sequence(scalars).map_err(|r| ctx.error(Some(*at), Some(key), r))
        }
        Y::Alias { at } => Err(ctx.error(Some(*at), Some(key), "YAML aliases are not supported")),
        Y::Map { at, .. } => {
            Err(ctx.error(Some(*at), Some(key), "a mapping is not a parameter value"))
        }
    }
}

/// Parses the text of a parameter file. `origin` names it in errors.
pub fn parse_params_yaml(text: &str, origin: &str) -> Result<ParameterOverrides, ParamsFileError> {
    let ctx = Ctx { origin };
    let docs = read_documents(text, &ctx)?;
    let mut out = ParameterOverrides::default();
    for doc in &docs {
        match doc {
            Y::Map { entries, .. } => walk_node_level(entries, "", &ctx, &mut out)?,
            // An empty document is a null scalar.
            Y::Scalar {
                text,
                quoted: false,
                ..
            } if text.is_empty() || text == "~" => {}
            other => {
                return Err(ctx.error(
                    Some(other.at()),
                    None,
                    "the top level must be a mapping of node names",
                ))
            }
        }
    }
    Ok(out)
}

/// Types the value of a `-p name:=value` rule: a YAML scalar or a flow sequence.
pub fn parse_yaml_value(text: &str, origin: &str) -> Result<ParamValue, ParamsFileError> {
    let ctx = Ctx { origin };
    let docs = read_documents(text, &ctx)?;
    match docs.as_slice() {
        [] => Err(ctx.error(None, None, "no value")),
        [one] => yaml_value(one, &ctx, origin),
        _ => Err(ctx.error(None, None, "more than one YAML document in a value")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<ParameterOverrides, ParamsFileError> {
        parse_params_yaml(text, "test.yaml")
    }

    fn get<'a>(p: &'a [(String, ParamValue)], name: &str) -> Option<&'a ParamValue> {
        p.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    #[test]
    fn basic_file_with_nesting_and_types() {
        let text = r#"
pta_walker:
  ros__parameters:
    control_rate_hz: 200
    use_sim_time: true
    robot_description: "urdf/dany_walker.urdf"
    quoted_number: '42'
    gait:
      step_length: 0.1
      t1: 1.0
      names: [hip, knee]
    window: [1, 2, 3]
    gains: [0.5, 1.5]
    flags: [true, no]
"#;
        let o = parse(text).unwrap();
        assert_eq!(o.nodes.len(), 1);
        assert_eq!(o.nodes[0].node, "/pta_walker");
        let p = o.for_node("/pta_walker");
        let names: Vec<&str> = p.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "control_rate_hz",
                "use_sim_time",
                "robot_description",
                "quoted_number",
                "gait.step_length",
                "gait.t1",
                "gait.names",
                "window",
                "gains",
                "flags"
            ]
        );
        assert_eq!(get(&p, "control_rate_hz"), Some(&ParamValue::Integer(200)));
        assert_eq!(get(&p, "use_sim_time"), Some(&ParamValue::Bool(true)));
        assert_eq!(
            get(&p, "quoted_number"),
            Some(&ParamValue::String("42".into()))
        );
        assert_eq!(get(&p, "gait.step_length"), Some(&ParamValue::Double(0.1)));
        assert_eq!(
            get(&p, "gait.names"),
            Some(&ParamValue::StringArray(vec!["hip".into(), "knee".into()]))
        );
        assert_eq!(
            get(&p, "window"),
            Some(&ParamValue::IntegerArray(vec![1, 2, 3]))
        );
        assert_eq!(
            get(&p, "flags"),
            Some(&ParamValue::BoolArray(vec![true, false]))
        );
        assert!(o.for_node("/other").is_empty());
    }

    #[test]
    fn namespaces_and_wildcards() {
        let text = r#"
/**:
  ros__parameters:
    a: 1
    b: 1
    c: 1
/**/pta_walker:
  ros__parameters:
    b: 2
/robot1:
  pta_walker:
    ros__parameters:
      c: 3
robot2/pta_walker:
  ros__parameters:
    c: 4
/robot1/*:
  ros__parameters:
    d: 5
"#;
        let o = parse(text).unwrap();
        let keys: Vec<&str> = o.nodes.iter().map(|n| n.node.as_str()).collect();
        assert_eq!(
            keys,
            [
                "/**",
                "/**/pta_walker",
                "/robot1/pta_walker",
                "/robot2/pta_walker",
                "/robot1/*"
            ]
        );
        let p = o.for_node("/robot1/pta_walker");
        assert_eq!(get(&p, "a"), Some(&ParamValue::Integer(1)));
        assert_eq!(get(&p, "b"), Some(&ParamValue::Integer(2)));
        assert_eq!(get(&p, "c"), Some(&ParamValue::Integer(3)));
        assert_eq!(get(&p, "d"), Some(&ParamValue::Integer(5)));
        let p = o.for_node("/robot2/pta_walker");
        assert_eq!(get(&p, "c"), Some(&ParamValue::Integer(4)));
        assert_eq!(get(&p, "d"), None);
        let p = o.for_node("/pta_walker");
        assert_eq!(get(&p, "b"), Some(&ParamValue::Integer(2)));
        assert_eq!(get(&p, "c"), Some(&ParamValue::Integer(1)));
        let p = o.for_node("/x/y/other");
        assert_eq!(get(&p, "b"), Some(&ParamValue::Integer(1)));
    }

    #[test]
    fn exact_beats_wildcard_regardless_of_order() {
        let text =
            "/pta_walker:\n  ros__parameters:\n    a: 2\n/**:\n  ros__parameters:\n    a: 1\n";
        let o = parse(text).unwrap();
        assert_eq!(
            get(&o.for_node("/pta_walker"), "a"),
            Some(&ParamValue::Integer(2))
        );
    }

    #[test]
    fn later_values_override_in_place() {
        let mut o = parse("n:\n  ros__parameters:\n    a: 1\n    b: 2\n").unwrap();
        o.merge(parse("n:\n  ros__parameters:\n    a: 10\n    z: 3\n").unwrap());
        let p = o.for_node("/n");
        assert_eq!(
            p,
            vec![
                ("a".to_string(), ParamValue::Integer(10)),
                ("b".to_string(), ParamValue::Integer(2)),
                ("z".to_string(), ParamValue::Integer(3)),
            ]
        );
    }

    #[test]
    fn multiple_documents_and_empty_files() {
        assert!(parse("").unwrap().is_empty());
        assert!(parse("# only a comment\n").unwrap().is_empty());
        let o = parse("n:\n  ros__parameters:\n    a: 1\n---\nn:\n  ros__parameters:\n    a: 2\n")
            .unwrap();
        assert_eq!(get(&o.for_node("/n"), "a"), Some(&ParamValue::Integer(2)));
        assert!(parse("n:\n  ros__parameters:\n")
            .unwrap()
            .for_node("/n")
            .is_empty());
    }

    fn expect_err(text: &str) -> ParamsFileError {
        match parse(text) {
            Ok(o) => panic!("accepted {text:?}: {o:?}"),
            Err(e) => e,
        }
    }

    #[test]
    fn errors_name_file_position_key_and_reason() {
        let e = expect_err("n:\n  ros__parameters:\n    a: [1, 2.5]\n");
        assert_eq!(e.origin, "test.yaml");
        assert_eq!(e.line, Some(3));
        assert_eq!(e.key.as_deref(), Some("/n: ros__parameters: a"));
        assert!(e.reason.contains("same type"), "{e}");
        let shown = e.to_string();
        assert!(shown.starts_with("test.yaml:3:"), "{shown}");

        let e = expect_err("n:\n  ros__parameters:\n    a:\n");
        assert_eq!(e.reason, "no value");
        assert_eq!(e.key.as_deref(), Some("/n: ros__parameters: a"));

        let e = expect_err("n:\n  ros__parameters:\n    a: []\n");
        assert!(e.reason.contains("empty sequence"), "{e}");

        let e = expect_err("n:\n  ros__parameters:\n    a: [[1], [2]]\n");
        assert!(e.reason.contains("nested"), "{e}");

        let e = expect_err("n:\n  ros__parameters:\n    a: [{x: 1}]\n");
        assert!(e.reason.contains("nested"), "{e}");

        let e = expect_err("ros__parameters:\n  a: 1\n");
        assert!(e.reason.contains("no node name"), "{e}");

        let e = expect_err("n:\n  m: 5\n");
        assert_eq!(e.line, Some(2));
        assert_eq!(e.key.as_deref(), Some("n/m"));

        let e = expect_err("n:\n  ros__parameters: 5\n");
        assert!(e.reason.contains("must be a mapping"), "{e}");

        let e = expect_err("- a\n- b\n");
        assert!(e.reason.contains("top level"), "{e}");

        let e = expect_err("bad-name:\n  ros__parameters:\n    a: 1\n");
        assert!(e.reason.contains("node name"), "{e}");

        let e = expect_err("/ns//n:\n  ros__parameters:\n    a: 1\n");
        assert!(e.reason.contains("namespace"), "{e}");

        let e = expect_err("n:\n  ros__parameters:\n    a: &x 1\n    b: *x\n");
        assert!(e.reason.contains("aliases"), "{e}");
        assert_eq!(e.line, Some(4));

        let e = expect_err("n:\n  ros__parameters:\n    a: [1, 2\n");
        assert!(e.reason.contains("YAML syntax error"), "{e}");
        assert!(e.line.is_some());

        let e = expect_err("n:\n  ros__parameters:\n    ? [1]\n    : 2\n");
        assert!(e.reason.contains("keys must be scalars"), "{e}");
    }

    #[test]
    fn value_rules() {
        let v = |t: &str| parse_yaml_value(t, "-p x");
        assert_eq!(v("5"), Ok(ParamValue::Integer(5)));
        assert_eq!(v("[1,2]"), Ok(ParamValue::IntegerArray(vec![1, 2])));
        assert_eq!(v("'5'"), Ok(ParamValue::String("5".into())));
        assert_eq!(
            v("hello world"),
            Ok(ParamValue::String("hello world".into()))
        );
        assert_eq!(
            v("[a, 'b']"),
            Ok(ParamValue::StringArray(vec!["a".into(), "b".into()]))
        );
        assert!(v("").is_err());
        assert!(v("{a: 1}").is_err());
        assert!(v("[1, x]").is_err());
        assert!(v("[").is_err());
    }

    #[test]
    fn key_matching() {
        assert!(node_key_matches("/**", "/a/b"));
        assert!(node_key_matches("/**/b", "/b"));
        assert!(node_key_matches("/**/b", "/a/x/b"));
        assert!(!node_key_matches("/**/b", "/a/c"));
        assert!(node_key_matches("/a/*", "/a/b"));
        assert!(!node_key_matches("/a/*", "/a/b/c"));
        assert!(node_key_matches("/*", "/b"));
        assert!(!node_key_matches("/a/b", "/a/c"));
    }
}
