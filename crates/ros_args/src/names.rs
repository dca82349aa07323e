//! ROS 2 names: validation, expansion (`~`, `{node}`, `{ns}`, relative names) and remapping,
//! following rcl (`validate_topic_name.c`, `expand_topic_name.c`, `remap.c`, `node.c`) and
//! rmw (`validate_full_topic_name.c`, `validate_namespace.c`, `validate_node_name.c`).

use std::fmt;

use super::lexer::{Lexeme, Lookahead};

/// rmw: longest fully qualified topic name (255 minus the longest DDS prefix).
pub const TOPIC_MAX_LEN: usize = 247;
/// rmw: longest namespace (topic limit minus room for a one-character name and slash).
pub const NAMESPACE_MAX_LEN: usize = TOPIC_MAX_LEN - 2;
/// rmw: longest node name.
pub const NODE_NAME_MAX_LEN: usize = 255;

/// A name that is not valid, with the reason and the byte index of the problem.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameError {
    pub name: String,
    pub index: Option<usize>,
    pub reason: String,
}

impl NameError {
    fn new(name: &str, index: Option<usize>, reason: impl Into<String>) -> Self {
        NameError {
            name: name.to_string(),
            index,
            reason: reason.into(),
        }
    }
}

impl fmt::Display for NameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(
                f,
                "invalid name '{}' at index {i}: {}",
                self.name, self.reason
            ),
            None => write!(f, "invalid name '{}': {}", self.name, self.reason),
        }
    }
}

impl std::error::Error for NameError {}

fn err<T>(name: &str, index: usize, reason: &str) -> Result<T, NameError> {
    Err(NameError::new(name, Some(index), reason))
}

/// rcl's check of a topic or service name as written by a user (relative, `~/...`,
/// `{subst}` and absolute forms are allowed).
pub fn validate_topic_name(name: &str) -> Result<(), NameError> {
    let b = name.as_bytes();
    if b.is_empty() {
        return Err(NameError::new(name, Some(0), "is empty"));
    }
    if b[0].is_ascii_digit() {
        return err(name, 0, "a name token must not start with a number");
    }
    if b[b.len() - 1] == b'/' {
        return err(name, b.len() - 1, "must not end with '/'");
    }
    let mut in_brace = false;
    let mut brace_at = 0;
    for (i, &c) in b.iter().enumerate() {
        match c {
            c if c.is_ascii_alphanumeric() => {
                if c.is_ascii_digit() && in_brace && i == brace_at + 1 {
                    return err(name, i, "a substitution must not start with a number");
                }
            }
            b'_' => {}
            b'/' => {
                if in_brace {
                    return err(name, i, "a substitution may only contain [A-Za-z0-9_]");
                }
            }
            b'~' => {
                if i != 0 {
                    return err(name, i, "'~' is only allowed at the start");
                }
            }
            b'{' => {
                if in_brace {
                    return err(name, i, "substitutions must not be nested");
                }
                in_brace = true;
                brace_at = i;
            }
            b'}' => {
                if !in_brace {
                    return err(name, i, "unmatched '}'");
                }
                in_brace = false;
            }
            _ => {
                let reason = if in_brace {
                    "a substitution may only contain [A-Za-z0-9_]"
                } else {
                    "may only contain [A-Za-z0-9_/~{}]"
                };
                return err(name, i, reason);
            }
        }
    }
    if in_brace {
        return err(name, brace_at, "unmatched '{'");
    }
    for i in 0..b.len().saturating_sub(1) {
        if b[i] == b'/' && b[i + 1].is_ascii_digit() {
            return err(name, i + 1, "a name token must not start with a number");
        }
        if i == 1 && b[0] == b'~' && b[1] != b'/' {
            return err(name, 1, "'~' must be followed by '/'");
        }
    }
    if b.len() >= 2 && b[0] == b'~' && b[1] != b'/' {
        return err(name, 1, "'~' must be followed by '/'");
    }
    Ok(())
}

/// rmw's check of a fully qualified (expanded) topic or service name.
pub fn validate_full_topic_name(name: &str) -> Result<(), NameError> {
    let b = name.as_bytes();
    if b.is_empty() {
        return Err(NameError::new(name, Some(0), "is empty"));
    }
    if b[0] != b'/' {
        return err(name, 0, "must be absolute (start with '/')");
    }
    if b[b.len() - 1] == b'/' {
        return err(name, b.len() - 1, "must not end with '/'");
    }
    check_absolute_body(name)?;
    if b.len() > TOPIC_MAX_LEN {
        return err(name, TOPIC_MAX_LEN, "is longer than 247 characters");
    }
    Ok(())
}

fn check_absolute_body(name: &str) -> Result<(), NameError> {
    let b = name.as_bytes();
    for (i, &c) in b.iter().enumerate() {
        if !(c.is_ascii_alphanumeric() || c == b'_' || c == b'/') {
            return err(name, i, "may only contain [A-Za-z0-9_/]");
        }
        if c == b'/' {
            if b.get(i + 1) == Some(&b'/') {
                return err(name, i + 1, "must not contain repeated '/'");
            }
            if b.get(i + 1).is_some_and(|n| n.is_ascii_digit()) {
                return err(name, i + 1, "a name token must not start with a number");
            }
        }
    }
    Ok(())
}

/// rmw's check of a node namespace (`/` or an absolute name without trailing slash).
pub fn validate_namespace(ns: &str) -> Result<(), NameError> {
    if ns == "/" {
        return Ok(());
    }
    let b = ns.as_bytes();
    if b.is_empty() {
        return Err(NameError::new(ns, Some(0), "is empty"));
    }
    if b[0] != b'/' {
        return err(ns, 0, "must be absolute (start with '/')");
    }
    if b[b.len() - 1] == b'/' {
        return err(ns, b.len() - 1, "must not end with '/'");
    }
    check_absolute_body(ns)?;
    if b.len() > NAMESPACE_MAX_LEN {
        return err(ns, NAMESPACE_MAX_LEN, "is longer than 245 characters");
    }
    Ok(())
}

/// rmw's check of a node name.
pub fn validate_node_name(name: &str) -> Result<(), NameError> {
    let b = name.as_bytes();
    if b.is_empty() {
        return Err(NameError::new(name, Some(0), "is empty"));
    }
    if let Some(i) = b
        .iter()
        .position(|c| !(c.is_ascii_alphanumeric() || *c == b'_'))
    {
        return err(name, i, "a node name may only contain [A-Za-z0-9_]");
    }
    if b[0].is_ascii_digit() {
        return err(name, 0, "a node name must not start with a number");
    }
    if b.len() > NODE_NAME_MAX_LEN {
        return err(name, NODE_NAME_MAX_LEN, "is longer than 255 characters");
    }
    Ok(())
}

/// Expands a topic or service name against a node (rcl `rcl_expand_topic_name`): `~` becomes
/// the node's fully qualified name, `{node}` the node name, `{ns}` / `{namespace}` the
/// namespace, and a relative result is put under the namespace. The result is not yet
/// checked as a full name (see [`validate_full_topic_name`]).
pub fn expand_topic_name(
    name: &str,
    node_name: &str,
    namespace: &str,
) -> Result<String, NameError> {
    validate_topic_name(name)?;
    validate_node_name(node_name)?;
    validate_namespace(namespace)?;
    let has_subst = name.contains('{');
    if name.starts_with('/') && !has_subst {
        return Ok(name.to_string());
    }
    let mut out = if let Some(rest) = name.strip_prefix('~') {
        if namespace == "/" {
            format!("/{node_name}{rest}")
        } else {
            format!("{namespace}/{node_name}{rest}")
        }
    } else {
        name.to_string()
    };
    if has_subst {
        let mut result = String::with_capacity(out.len());
        let mut rest = out.as_str();
        while let Some(open) = rest.find('{') {
            result.push_str(&rest[..open]);
            let Some(close_rel) = rest[open..].find('}') else {
                return Err(NameError::new(name, None, "unmatched '{'"));
            };
            let key = &rest[open + 1..open + close_rel];
            match key {
                "node" => result.push_str(node_name),
                "ns" | "namespace" => result.push_str(namespace),
                other => {
                    return Err(NameError::new(
                        name,
                        None,
                        format!("unknown substitution: {{{other}}}"),
                    ))
                }
            }
            rest = &rest[open + close_rel + 1..];
        }
        result.push_str(rest);
        out = result;
    }
    if !out.starts_with('/') {
        out = if namespace == "/" {
            format!("/{out}")
        } else {
            format!("{namespace}/{out}")
        };
    }
    Ok(out)
}

/// Which kind of name a remap rule applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NameKind {
    Topic,
    Service,
}

/// What a remap rule does.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RemapKind {
    /// `__node:=new_name` (or `__name:=`).
    NodeName(String),
    /// `__ns:=/new/ns`.
    Namespace(String),
    /// `from:=to` for topics and services, or only topics (`rostopic://`) or services
    /// (`rosservice://`). `from` and `to` are kept as written and expanded per node.
    Name {
        from: String,
        to: String,
        topics: bool,
        services: bool,
    },
}

/// One `-r` rule, with its optional `node:` prefix.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemapRule {
    pub node: Option<String>,
    pub kind: RemapKind,
    /// The rule as given on the command line.
    pub text: String,
}

/// Parses a remap rule like rcl's lexer-driven `_rcl_parse_remap_rule`:
/// `[node:](__node:=name | __ns:=/ns | [rostopic://|rosservice://]from:=to)`.
pub fn parse_remap_rule(text: &str) -> Result<RemapRule, String> {
    let mut la = Lookahead::new(text);
    let mut node = None;
    if la.peek2() == (Lexeme::Token, Lexeme::Colon) {
        node = Some(la.accept().1.to_string());
        la.accept();
    }
    let kind = match la.peek() {
        Lexeme::Node => {
            la.accept();
            la.expect(Lexeme::Separator)?;
            let name = la
                .expect(Lexeme::Token)
                .map_err(|_| format!("'{}' is not a valid node name", la.rest()))?;
            RemapKind::NodeName(name.to_string())
        }
        Lexeme::Ns => {
            la.accept();
            la.expect(Lexeme::Separator)?;
            let start = la.pos();
            la.expect(Lexeme::ForwardSlash)
                .map_err(|_| format!("namespace '{}' must be fully qualified", la.rest()))?;
            while la.peek() == Lexeme::Token {
                la.accept();
                if la.peek() == Lexeme::ForwardSlash {
                    la.accept();
                } else {
                    break;
                }
            }
            let mut ns = la.text_from(start).to_string();
            // rcl accepts a trailing slash; a node namespace never has one.
            if ns.len() > 1 && ns.ends_with('/') {
                ns.pop();
            }
            RemapKind::Namespace(ns)
        }
        _ => {
            let (topics, services) = match la.peek() {
                Lexeme::UrlTopic => {
                    la.accept();
                    (true, false)
                }
                Lexeme::UrlService => {
                    la.accept();
                    (false, true)
                }
                _ => (true, true),
            };
            let from = parse_name_side(&mut la, Lexeme::Separator, true)?;
            la.expect(Lexeme::Separator)?;
            let to = parse_name_side(&mut la, Lexeme::Eof, false)?;
            RemapKind::Name {
                from,
                to,
                topics,
                services,
            }
        }
    };
    la.expect(Lexeme::Eof)
        .map_err(|e| format!("unexpected text after the rule: {e}"))?;
    Ok(RemapRule {
        node,
        kind,
        text: text.to_string(),
    })
}

/// `[~/ | /] token ( / token )*` up to `end`.
fn parse_name_side(la: &mut Lookahead<'_>, end: Lexeme, is_match: bool) -> Result<String, String> {
    let start = la.pos();
    if matches!(la.peek(), Lexeme::TildeSlash | Lexeme::ForwardSlash) {
        la.accept();
    }
    loop {
        match la.peek() {
            Lexeme::Token => {
                la.accept();
            }
            Lexeme::WildOne if is_match => return Err("wildcard '*' is not implemented".into()),
            Lexeme::WildMulti if is_match => return Err("wildcard '**' is not implemented".into()),
            Lexeme::Backref if !is_match => return Err("backreferences are not implemented".into()),
            other => {
                return Err(format!(
                    "expected a name token at offset {}, found {}",
                    la.pos(),
                    other.describe()
                ))
            }
        }
        let next = la.peek();
        if next == end {
            break;
        }
        if next != Lexeme::ForwardSlash {
            return Err(format!(
                "expected '/' or {} at offset {}, found {}",
                end.describe(),
                la.pos(),
                next.describe()
            ));
        }
        la.accept();
    }
    Ok(la.text_from(start).to_string())
}

/// The node's name and namespace after remapping.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeIdentity {
    pub name: String,
    pub namespace: String,
}

impl NodeIdentity {
    /// `/ns/name`, or `/name` in the root namespace.
    pub fn fully_qualified_name(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.name)
        } else {
            format!("{}/{}", self.namespace, self.name)
        }
    }

    /// The logger name rcl gives the node: the namespace without its leading slash and with
    /// `.` for `/`, then the name (`/robot/legs` + `walker` -> `robot.legs.walker`).
    pub fn logger_name(&self) -> String {
        let ns = self.namespace.trim_start_matches('/');
        if ns.is_empty() {
            self.name.clone()
        } else {
            format!("{}.{}", ns.replace('/', "."), self.name)
        }
    }
}

/// Applies `__node` and `__ns` rules the way rcl's node init does: the node-name rule is
/// chosen by the name given in code, the namespace rule by the name after remapping. A
/// namespace given without a leading slash gets one; the empty namespace is `/`.
pub fn resolve_node(
    rules: &[RemapRule],
    name: &str,
    namespace: &str,
) -> Result<NodeIdentity, NameError> {
    validate_node_name(name)?;
    let mut ns = if namespace.is_empty() {
        "/".to_string()
    } else if namespace.starts_with('/') {
        namespace.to_string()
    } else {
        format!("/{namespace}")
    };
    validate_namespace(&ns)?;
    let applies = |r: &RemapRule, n: &str| r.node.as_deref().is_none_or(|p| p == n);
    let mut final_name = name.to_string();
    if let Some(new) = rules.iter().find_map(|r| match &r.kind {
        RemapKind::NodeName(new) if applies(r, name) => Some(new.clone()),
        _ => None,
    }) {
        validate_node_name(&new)?;
        final_name = new;
    }
    if let Some(new) = rules.iter().find_map(|r| match &r.kind {
        RemapKind::Namespace(new) if applies(r, &final_name) => Some(new.clone()),
        _ => None,
    }) {
        validate_namespace(&new)?;
        ns = new;
    }
    Ok(NodeIdentity {
        name: final_name,
        namespace: ns,
    })
}

/// Expands `name` for `node` and applies the first matching remap rule (rules are compared
/// on fully qualified names, so `-r cmd_vel:=/x` and `-r /ns/cmd_vel:=/x` both match
/// `cmd_vel` in `/ns`). Returns the final fully qualified name, validated.
pub fn resolve_name(
    rules: &[RemapRule],
    node: &NodeIdentity,
    name: &str,
    kind: NameKind,
) -> Result<String, NameError> {
    let expanded = expand_topic_name(name, &node.name, &node.namespace)?;
    let mut result = None;
    for rule in rules {
        let RemapKind::Name {
            from,
            to,
            topics,
            services,
        } = &rule.kind
        else {
            continue;
        };
        let wanted = match kind {
            NameKind::Topic => *topics,
            NameKind::Service => *services,
        };
        if !wanted || rule.node.as_deref().is_some_and(|p| p != node.name) {
            continue;
        }
        let Ok(from_fq) = expand_topic_name(from, &node.name, &node.namespace) else {
            continue;
        };
        if from_fq == expanded {
            result = Some(expand_topic_name(to, &node.name, &node.namespace)?);
            break;
        }
    }
    let out = result.unwrap_or(expanded);
    validate_full_topic_name(&out)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rules(texts: &[&str]) -> Vec<RemapRule> {
        texts
            .iter()
            .map(|t| parse_remap_rule(t).unwrap_or_else(|e| panic!("{t}: {e}")))
            .collect()
    }

    fn node(name: &str, ns: &str) -> NodeIdentity {
        NodeIdentity {
            name: name.into(),
            namespace: ns.into(),
        }
    }

    #[test]
    fn topic_name_validation() {
        for ok in ["foo", "/foo/bar", "~/x", "~", "{node}/x", "a_b/c1", "_x"] {
            assert!(validate_topic_name(ok).is_ok(), "{ok}");
        }
        let cases = [
            ("", 0),
            ("1foo", 0),
            ("foo/", 3),
            ("foo/2bar", 4),
            ("fo o", 2),
            ("a~", 1),
            ("~foo", 1),
            ("{a/b}", 2),
            ("{4a}", 1),
            ("a}", 1),
            ("{a", 0),
        ];
        for (bad, idx) in cases {
            let e = validate_topic_name(bad).expect_err(bad);
            assert_eq!(e.index, Some(idx), "{bad}: {e}");
        }
    }

    #[test]
    fn full_name_namespace_and_node_validation() {
        assert!(validate_full_topic_name("/a/b").is_ok());
        assert!(validate_full_topic_name("a/b").is_err());
        assert!(validate_full_topic_name("/a//b").is_err());
        assert!(validate_full_topic_name("/").is_err());
        assert!(validate_full_topic_name(&format!("/{}", "a".repeat(247))).is_err());
        assert!(validate_namespace("/").is_ok());
        assert!(validate_namespace("/robot1").is_ok());
        assert!(validate_namespace("robot1").is_err());
        assert!(validate_namespace("/robot1/").is_err());
        assert!(validate_node_name("walker_2").is_ok());
        assert!(validate_node_name("2walker").is_err());
        assert!(validate_node_name("a-b").is_err());
        assert!(validate_node_name("").is_err());
    }

    #[test]
    fn expansion_like_rcl() {
        let e = |n: &str, ns: &str| expand_topic_name(n, "walker", ns).unwrap();
        assert_eq!(e("cmd_vel", "/"), "/cmd_vel");
        assert_eq!(e("cmd_vel", "/robot"), "/robot/cmd_vel");
        assert_eq!(e("/clock", "/robot"), "/clock");
        assert_eq!(e("~/state", "/robot"), "/robot/walker/state");
        assert_eq!(e("~/state", "/"), "/walker/state");
        assert_eq!(e("~", "/robot"), "/robot/walker");
        assert_eq!(e("{node}/x", "/robot"), "/robot/walker/x");
        assert_eq!(e("{ns}/x", "/robot"), "/robot/x");
        assert_eq!(e("/{namespace}_x", "/"), "//_x"); // rcl does the same; rejected later
        assert!(expand_topic_name("{bogus}/x", "walker", "/").is_err());
        assert!(expand_topic_name("x", "walker", "robot").is_err());
        assert!(expand_topic_name("x", "9walker", "/").is_err());
    }

    #[test]
    fn parse_rules() {
        let r = parse_remap_rule("cmd_vel:=/teleop/cmd_vel").unwrap();
        assert_eq!(r.node, None);
        assert_eq!(
            r.kind,
            RemapKind::Name {
                from: "cmd_vel".into(),
                to: "/teleop/cmd_vel".into(),
                topics: true,
                services: true
            }
        );
        let r = parse_remap_rule("walker:~/state:=state_out").unwrap();
        assert_eq!(r.node.as_deref(), Some("walker"));
        let r = parse_remap_rule("rostopic://a:=b").unwrap();
        assert!(matches!(
            r.kind,
            RemapKind::Name {
                topics: true,
                services: false,
                ..
            }
        ));
        let r = parse_remap_rule("rosservice://a:=b").unwrap();
        assert!(matches!(
            r.kind,
            RemapKind::Name {
                topics: false,
                services: true,
                ..
            }
        ));
        assert_eq!(
            parse_remap_rule("__ns:=/robot1").unwrap().kind,
            RemapKind::Namespace("/robot1".into())
        );
        assert_eq!(
            parse_remap_rule("__ns:=/").unwrap().kind,
            RemapKind::Namespace("/".into())
        );
        assert_eq!(
            parse_remap_rule("__ns:=/a/b/").unwrap().kind,
            RemapKind::Namespace("/a/b".into())
        );
        assert_eq!(
            parse_remap_rule("__node:=walker2").unwrap().kind,
            RemapKind::NodeName("walker2".into())
        );
        assert_eq!(
            parse_remap_rule("__name:=w").unwrap().kind,
            RemapKind::NodeName("w".into())
        );
        assert_eq!(
            parse_remap_rule("old:__node:=new").unwrap().node.as_deref(),
            Some("old")
        );
    }

    #[test]
    fn parse_rules_rejects_bad_input() {
        for bad in [
            "",
            "foo",
            ":=bar",
            "foo:=",
            "foo:=bar:=baz",
            "__ns:=robot",
            "__ns:=/1robot",
            "__node:=/x",
            "__node:=a-b",
            "*:=foo",
            "foo/**:=bar",
            "foo:=\\1",
            "foo:=bar/",
            "foo bar:=x",
            "foo:=~bar",
            "a//b:=c",
            "n:m:x:=y",
            "~:=x",
            "foo__bar:=x",
        ] {
            assert!(parse_remap_rule(bad).is_err(), "accepted {bad:?}");
        }
        let e = parse_remap_rule("**:=x").unwrap_err();
        assert!(e.contains("not implemented"), "{e}");
    }

    #[test]
    fn node_identity_from_rules() {
        let id = resolve_node(&[], "walker", "").unwrap();
        assert_eq!(id.namespace, "/");
        assert_eq!(id.fully_qualified_name(), "/walker");
        assert_eq!(id.logger_name(), "walker");
        let id = resolve_node(&[], "walker", "robot").unwrap();
        assert_eq!(id.namespace, "/robot");

        let id = resolve_node(&rules(&["__ns:=/r1/legs", "__node:=w1"]), "walker", "/").unwrap();
        assert_eq!(id.fully_qualified_name(), "/r1/legs/w1");
        assert_eq!(id.logger_name(), "r1.legs.w1");

        // First matching rule wins.
        let id = resolve_node(&rules(&["__node:=a", "__node:=b"]), "walker", "/").unwrap();
        assert_eq!(id.name, "a");
        // Node-specific rules.
        let id = resolve_node(
            &rules(&["other:__node:=x", "walker:__node:=y"]),
            "walker",
            "/",
        )
        .unwrap();
        assert_eq!(id.name, "y");
        // rcl matches the namespace rule against the remapped node name.
        let id = resolve_node(
            &rules(&["__node:=y", "walker:__ns:=/a", "y:__ns:=/b"]),
            "walker",
            "/",
        )
        .unwrap();
        assert_eq!(id.namespace, "/b");
        assert!(resolve_node(&[], "bad-name", "/").is_err());
        assert!(resolve_node(&[], "walker", "/bad//ns").is_err());
    }

    #[test]
    fn topic_remapping_matches_fully_qualified_names() {
        let n = node("walker", "/robot");
        let r = |rs: &[&str], name: &str| resolve_name(&rules(rs), &n, name, NameKind::Topic);
        assert_eq!(
            r(&[], "joint_trajectory").unwrap(),
            "/robot/joint_trajectory"
        );
        assert_eq!(
            r(
                &["joint_trajectory:=/ctrl/joint_trajectory"],
                "joint_trajectory"
            )
            .unwrap(),
            "/ctrl/joint_trajectory"
        );
        assert_eq!(
            r(&["/robot/joint_trajectory:=jt"], "joint_trajectory").unwrap(),
            "/robot/jt"
        );
        // A relative rule is expanded in the node's namespace, so it does not match /cmd_vel.
        assert_eq!(r(&["cmd_vel:=/x"], "/cmd_vel").unwrap(), "/cmd_vel");
        assert_eq!(r(&["/cmd_vel:=/x"], "/cmd_vel").unwrap(), "/x");
        // Private names.
        assert_eq!(r(&["~/state:=/s"], "~/state").unwrap(), "/s");
        assert_eq!(
            r(&["/robot/walker/state:=~/st"], "~/state").unwrap(),
            "/robot/walker/st"
        );
        // Node-specific rules and first match wins.
        assert_eq!(
            r(&["other:cmd_vel:=/a", "cmd_vel:=/b"], "cmd_vel").unwrap(),
            "/b"
        );
        assert_eq!(
            r(&["walker:cmd_vel:=/a", "cmd_vel:=/b"], "cmd_vel").unwrap(),
            "/a"
        );
        assert_eq!(r(&["cmd_vel:=/b", "cmd_vel:=/c"], "cmd_vel").unwrap(), "/b");
        // Topic-only and service-only rules.
        assert_eq!(
            r(&["rosservice://cmd_vel:=/b"], "cmd_vel").unwrap(),
            "/robot/cmd_vel"
        );
        assert_eq!(
            resolve_name(
                &rules(&["rosservice://get:=/g"]),
                &n,
                "get",
                NameKind::Service
            )
            .unwrap(),
            "/g"
        );
        assert!(r(&[], "bad name").is_err());
    }
}
