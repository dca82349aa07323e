//! Message definitions as data: the .msg texts of the standard types a bag records, the
//! `ros2msg` schema text rosbag2 stores for a type, and the RIHS01 type hash (REP 2011)
//! computed from the same texts.
//!
//! The standard definitions are the files the ROS 2 Kilted interface packages install under
//! `share/<pkg>/msg/` (copied byte for byte into `interfaces/`, see the README
//! there); other packages' definitions are added to a [`TypeRegistry`] by their users.

use std::collections::{BTreeMap, BTreeSet};

use sha2::{Digest, Sha256};

use super::error::RecordError;

/// One embedded definition: full type name `pkg/msg/Type` and the .msg file text.
#[derive(Debug, Clone, Copy)]
pub struct MsgDefinition {
    pub type_name: &'static str,
    pub text: &'static str,
}

macro_rules! std_def {
    ($pkg:literal, $ty:literal) => {
        MsgDefinition {
            type_name: concat!($pkg, "/msg/", $ty),
            text: include_str!(concat!("interfaces/", $pkg, "/msg/", $ty, ".msg")),
        }
    };
}

/// Every definition built into the crate.
pub const BUILTIN_DEFINITIONS: &[MsgDefinition] = &[
    std_def!("builtin_interfaces", "Time"),
    std_def!("builtin_interfaces", "Duration"),
    std_def!("std_msgs", "Header"),
    std_def!("geometry_msgs", "Point"),
    std_def!("geometry_msgs", "Vector3"),
    std_def!("geometry_msgs", "Twist"),
    std_def!("geometry_msgs", "PointStamped"),
    std_def!("trajectory_msgs", "JointTrajectory"),
    std_def!("trajectory_msgs", "JointTrajectoryPoint"),
    std_def!("diagnostic_msgs", "DiagnosticArray"),
    std_def!("diagnostic_msgs", "DiagnosticStatus"),
    std_def!("diagnostic_msgs", "KeyValue"),
    std_def!("rosgraph_msgs", "Clock"),
    std_def!("sensor_msgs", "JointState"),
    std_def!("sensor_msgs", "Imu"),
    std_def!("sensor_msgs", "CompressedImage"),
    std_def!("std_msgs", "String"),
    std_def!("std_msgs", "ColorRGBA"),
    std_def!("geometry_msgs", "Quaternion"),
    std_def!("geometry_msgs", "Pose"),
    std_def!("geometry_msgs", "Transform"),
    std_def!("geometry_msgs", "TransformStamped"),
    std_def!("geometry_msgs", "PoseWithCovariance"),
    std_def!("geometry_msgs", "TwistWithCovariance"),
    std_def!("geometry_msgs", "Wrench"),
    std_def!("geometry_msgs", "WrenchStamped"),
    std_def!("tf2_msgs", "TFMessage"),
    std_def!("nav_msgs", "Odometry"),
    std_def!("visualization_msgs", "UVCoordinate"),
    std_def!("visualization_msgs", "MeshFile"),
    std_def!("visualization_msgs", "Marker"),
    std_def!("visualization_msgs", "MarkerArray"),
];

/// Where the standard definitions came from (see `interfaces/README.md`).
pub const DEFINITIONS_SOURCE: &str = "ROS 2 Kilted interface packages: builtin_interfaces 2.3.0, \
     rosgraph_msgs 2.3.0, std_msgs/geometry_msgs/trajectory_msgs/diagnostic_msgs/sensor_msgs 5.5.1; \
     the fields of tf2_msgs, nav_msgs, visualization_msgs (Kilted) without their comments";

/// A name split into package, namespace (`msg`) and type.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct TypeName {
    pkg: String,
    ns: String,
    name: String,
}

impl TypeName {
    /// Accepts `pkg/msg/Type` and `pkg/Type` (namespace `msg`).
    fn parse(s: &str) -> Result<Self, RecordError> {
        let parts: Vec<&str> = s.split('/').collect();
        let (pkg, ns, name) = match parts.as_slice() {
            [p, n] => (*p, "msg", *n),
            [p, ns, n] => (*p, *ns, *n),
            _ => return Err(RecordError::BadTypeName(s.to_string())),
        };
        let ident = |x: &str| {
            !x.is_empty()
                && x.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
                && x.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        };
        if !(ident(pkg) && ident(ns) && ident(name)) {
            return Err(RecordError::BadTypeName(s.to_string()));
        }
        Ok(TypeName {
            pkg: pkg.to_string(),
            ns: ns.to_string(),
            name: name.to_string(),
        })
    }

    fn full(&self) -> String {
        format!("{}/{}/{}", self.pkg, self.ns, self.name)
    }
}

/// A field type as the type description (type_description_interfaces/FieldType) has it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldType {
    pub type_id: u8,
    pub capacity: u64,
    pub string_capacity: u64,
    pub nested_type_name: String,
}

/// A field of an individual type description.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    pub name: String,
    pub field_type: FieldType,
    /// The default value text of the .msg (not part of the hash).
    pub default_value: String,
}

// FieldType ids (type_description_interfaces/msg/FieldType.msg).
const FIELD_NESTED: u8 = 1;
const FIELD_UINT8: u8 = 3;
const FIELD_STRING: u8 = 17;
const FIELD_WSTRING: u8 = 18;
const FIELD_BOUNDED_STRING: u8 = 21;
const FIELD_BOUNDED_WSTRING: u8 = 22;
const ARRAY_OFFSET: u8 = 48;
const BOUNDED_SEQUENCE_OFFSET: u8 = 96;
const UNBOUNDED_SEQUENCE_OFFSET: u8 = 144;

/// .msg primitive -> FieldType id of its IDL type (`byte` is octet, `char` is uint8).
fn primitive_id(t: &str) -> Option<u8> {
    Some(match t {
        "int8" => 2,
        "uint8" | "char" => FIELD_UINT8,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float32" => 10,
        "float64" => 11,
        "bool" => 15,
        "byte" => 16,
        "string" => FIELD_STRING,
        "wstring" => FIELD_WSTRING,
        _ => return None,
    })
}

/// The fields of one .msg text (constants and comments dropped), in order.
pub fn parse_fields(type_name: &str, text: &str) -> Result<Vec<Field>, RecordError> {
    let own = TypeName::parse(type_name)?;
    let bad = |line: usize, reason: String| RecordError::BadDefinition {
        type_name: type_name.to_string(),
        line,
        reason,
    };
    let mut fields = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let lineno = i + 1;
        let line = raw.replace('\t', " ");
        let line = match line.find('#') {
            Some(idx) => &line[..idx],
            None => &line[..],
        };
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let (type_str, rest) = match line.split_once(' ') {
            Some((t, r)) => (t, r.trim_start()),
            None => return Err(bad(lineno, format!("no field name in {line:?}"))),
        };
        if rest.contains('=') {
            // A constant: not part of the type description.
            continue;
        }
        let (name, default) = match rest.split_once(' ') {
            Some((n, d)) => (n, d.trim()),
            None => (rest, ""),
        };
        let field_type = parse_field_type(type_str, &own.pkg).map_err(|r| bad(lineno, r))?;
        fields.push(Field {
            name: name.to_string(),
            field_type,
            default_value: default.to_string(),
        });
    }
    if fields.is_empty() {
        // rosidl gives an empty structure one dummy member.
        fields.push(Field {
            name: "structure_needs_at_least_one_member".to_string(),
            field_type: FieldType {
                type_id: FIELD_UINT8,
                capacity: 0,
                string_capacity: 0,
                nested_type_name: String::new(),
            },
            default_value: String::new(),
        });
    }
    Ok(fields)
}

fn parse_field_type(type_str: &str, context_pkg: &str) -> Result<FieldType, String> {
    let parse_n = |s: &str| -> Result<u64, String> {
        match s.parse::<u64>() {
            Ok(n) if n > 0 => Ok(n),
            _ => Err(format!("bad size {s:?} in {type_str:?}")),
        }
    };
    // Array suffix.
    let (base, offset, capacity) = if let Some(stripped) = type_str.strip_suffix(']') {
        let idx = stripped
            .rfind('[')
            .ok_or_else(|| format!("unbalanced [] in {type_str:?}"))?;
        let size = &stripped[idx + 1..];
        let base = &stripped[..idx];
        if size.is_empty() {
            (base, UNBOUNDED_SEQUENCE_OFFSET, 0)
        } else if let Some(b) = size.strip_prefix("<=") {
            (base, BOUNDED_SEQUENCE_OFFSET, parse_n(b)?)
        } else {
            (base, ARRAY_OFFSET, parse_n(size)?)
        }
    } else {
        (type_str, 0, 0)
    };
    let (value_id, string_capacity, nested) = if let Some(id) = primitive_id(base) {
        (id, 0, String::new())
    } else if let Some(b) = base.strip_prefix("string<=") {
        (FIELD_BOUNDED_STRING, parse_n(b)?, String::new())
    } else if let Some(b) = base.strip_prefix("wstring<=") {
        (FIELD_BOUNDED_WSTRING, parse_n(b)?, String::new())
    } else {
        let qualified = if base.contains('/') {
            base.to_string()
        } else {
            format!("{context_pkg}/{base}")
        };
        let tn = TypeName::parse(&qualified).map_err(|e| e.to_string())?;
        (FIELD_NESTED, 0, tn.full())
    };
    Ok(FieldType {
        type_id: value_id + offset,
        capacity,
        string_capacity,
        nested_type_name: nested,
    })
}

/// Definitions of message types, by full name `pkg/msg/Type`.
#[derive(Debug, Clone)]
pub struct TypeRegistry {
    defs: BTreeMap<String, String>,
}

impl Default for TypeRegistry {
    fn default() -> Self {
        Self::builtin()
    }
}

impl TypeRegistry {
    /// All definitions built into the crate ([`BUILTIN_DEFINITIONS`]).
    pub fn builtin() -> Self {
        let defs = BUILTIN_DEFINITIONS
            .iter()
            .map(|d| (d.type_name.to_string(), d.text.to_string()))
            .collect();
        TypeRegistry { defs }
    }

    /// An empty registry.
    pub fn empty() -> Self {
        TypeRegistry {
            defs: BTreeMap::new(),
        }
    }

    /// Adds (or replaces) the .msg text of `type_name` (`pkg/msg/Type` or `pkg/Type`).
    pub fn add(&mut self, type_name: &str, msg_text: &str) -> Result<(), RecordError> {
        let tn = TypeName::parse(type_name)?;
        parse_fields(&tn.full(), msg_text)?;
        self.defs.insert(tn.full(), msg_text.to_string());
        Ok(())
    }

    /// The full names of all known types.
    pub fn type_names(&self) -> impl Iterator<Item = &str> {
        self.defs.keys().map(String::as_str)
    }

    /// The .msg text of a type.
    pub fn msg_text(&self, type_name: &str) -> Result<&str, RecordError> {
        let tn = TypeName::parse(type_name)?;
        self.defs
            .get(&tn.full())
            .map(String::as_str)
            .ok_or_else(|| RecordError::UnknownType(tn.full()))
    }

    /// The `ros2msg` schema text rosbag2 stores for `type_name`: the type's .msg file as
    /// installed, then each dependency once, depth first, in sorted order of the names as
    /// written in the referring file, each after a newline, a line of 80 `=` and
    /// `MSG: <name as written, package-qualified>`.
    pub fn ros2msg_text(&self, type_name: &str) -> Result<String, RecordError> {
        let root = TypeName::parse(type_name)?;
        let mut seen = BTreeSet::new();
        self.append_ros2msg(&root, &mut seen, 0)
    }

    fn append_ros2msg(
        &self,
        tn: &TypeName,
        seen: &mut BTreeSet<String>,
        depth: usize,
    ) -> Result<String, RecordError> {
        if depth > 50 {
            return Err(RecordError::BadDefinition {
                type_name: tn.full(),
                line: 0,
                reason: "recursive definition".into(),
            });
        }
        let text = self.msg_text(&tn.full())?;
        let mut out = text.to_string();
        for dep in dependency_names(text, &tn.pkg) {
            if seen.insert(dep.clone()) {
                out.push('\n');
                out.push_str(&"=".repeat(80));
                out.push_str("\nMSG: ");
                out.push_str(&dep);
                out.push('\n');
                let dep_tn = TypeName::parse(&dep)?;
                out.push_str(&self.append_ros2msg(&dep_tn, seen, depth + 1)?);
            }
        }
        Ok(out)
    }

    /// The individual description (fields) of a type.
    pub fn fields(&self, type_name: &str) -> Result<Vec<Field>, RecordError> {
        let tn = TypeName::parse(type_name)?;
        parse_fields(&tn.full(), self.msg_text(&tn.full())?)
    }

    /// The type description of REP 2011 in the canonical JSON form that is hashed: the type's
    /// fields and those of every type it references (sorted by name), default values left out.
    pub fn hashable_description_json(&self, type_name: &str) -> Result<String, RecordError> {
        let root = TypeName::parse(type_name)?.full();
        let root_fields = self.fields(&root)?;
        // Transitive closure of referenced types.
        let mut referenced: BTreeMap<String, Vec<Field>> = BTreeMap::new();
        let mut queue: Vec<String> = nested_names(&root_fields);
        while let Some(name) = queue.pop() {
            if referenced.contains_key(&name) {
                continue;
            }
            let f = self.fields(&name)?;
            queue.extend(nested_names(&f));
            referenced.insert(name, f);
        }
        let mut s = String::from("{\"type_description\": ");
        individual_json(&mut s, &root, &root_fields);
        s.push_str(", \"referenced_type_descriptions\": [");
        for (i, (name, fields)) in referenced.iter().enumerate() {
            if i > 0 {
                s.push_str(", ");
            }
            individual_json(&mut s, name, fields);
        }
        s.push_str("]}");
        Ok(s)
    }

    /// The RIHS01 type hash: `RIHS01_` + hex sha256 of [`Self::hashable_description_json`].
    pub fn type_hash(&self, type_name: &str) -> Result<String, RecordError> {
        let json = self.hashable_description_json(type_name)?;
        let digest = Sha256::digest(json.as_bytes());
        let mut out = String::from("RIHS01_");
        for b in digest.iter() {
            out.push_str(&format!("{b:02x}"));
        }
        Ok(out)
    }
}

fn nested_names(fields: &[Field]) -> Vec<String> {
    fields
        .iter()
        .filter(|f| !f.field_type.nested_type_name.is_empty())
        .map(|f| f.field_type.nested_type_name.clone())
        .collect()
}

/// JSON string literal, ASCII only (as Python's json.dumps with ensure_ascii).
fn json_str(out: &mut String, s: &str) {
    ros_args::quote_into(out, s, true);
}

fn individual_json(out: &mut String, type_name: &str, fields: &[Field]) {
    out.push_str("{\"type_name\": ");
    json_str(out, type_name);
    out.push_str(", \"fields\": [");
    for (i, f) in fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str("{\"name\": ");
        json_str(out, &f.name);
        out.push_str(&format!(
            ", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \
             \"nested_type_name\": ",
            f.field_type.type_id, f.field_type.capacity, f.field_type.string_capacity
        ));
        json_str(out, &f.field_type.nested_type_name);
        out.push_str("}}");
    }
    out.push_str("]}");
}

/// The dependencies rosbag2 finds in a .msg text: the first word of every line that is not a
/// comment, with any array suffix removed, that is not a primitive type and is followed by
/// whitespace; unqualified names get the file's package. Sorted, without duplicates.
fn dependency_names(text: &str, context_pkg: &str) -> BTreeSet<String> {
    const PRIMITIVES: &[&str] = &[
        "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
        "uint32", "int64", "uint64", "string", "wstring",
    ];
    let mut deps = BTreeSet::new();
    for line in text.lines() {
        let line = line.trim_start();
        let word_len = line
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '/'))
            .unwrap_or(line.len());
        if word_len == 0 {
            continue;
        }
        let word = &line[..word_len];
        let mut rest = &line[word_len..];
        if rest.starts_with('[') {
            match rest.find(']') {
                Some(end) => rest = &rest[end + 1..],
                None => continue,
            }
        }
        if !rest.starts_with(|c: char| c.is_whitespace()) {
            continue;
        }
        if PRIMITIVES.contains(&word) {
            continue;
        }
        if word.contains('/') {
            deps.insert(word.to_string());
        } else {
            deps.insert(format!("{context_pkg}/{word}"));
        }
    }
    deps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_schema_text_matches_rosbag2_layout() {
        let reg = TypeRegistry::builtin();
        let text = reg.ros2msg_text("std_msgs/msg/Header").unwrap();
        let header = reg.msg_text("std_msgs/msg/Header").unwrap();
        let time = reg.msg_text("builtin_interfaces/msg/Time").unwrap();
        let expected = format!(
            "{header}\n{}\nMSG: builtin_interfaces/Time\n{time}",
            "=".repeat(80)
        );
        assert_eq!(text, expected);
    }

    #[test]
    fn dependencies_are_depth_first_sorted_and_unique() {
        let reg = TypeRegistry::builtin();
        let text = reg
            .ros2msg_text("trajectory_msgs/msg/JointTrajectory")
            .unwrap();
        let msgs: Vec<&str> = text
            .lines()
            .filter_map(|l| l.strip_prefix("MSG: "))
            .collect();
        assert_eq!(
            msgs,
            [
                "std_msgs/Header",
                "builtin_interfaces/Time",
                "trajectory_msgs/JointTrajectoryPoint",
                "builtin_interfaces/Duration",
            ]
        );
    }

    #[test]
    fn fields_of_diagnostic_status() {
        let reg = TypeRegistry::builtin();
        let f = reg.fields("diagnostic_msgs/msg/DiagnosticStatus").unwrap();
        let names: Vec<&str> = f.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["level", "name", "message", "hardware_id", "values"]);
        assert_eq!(f[0].field_type.type_id, 16); // byte -> octet
        assert_eq!(f[4].field_type.type_id, 145);
        assert_eq!(
            f[4].field_type.nested_type_name,
            "diagnostic_msgs/msg/KeyValue"
        );
    }

    #[test]
    fn field_type_variants() {
        let ft = |s| parse_field_type(s, "p").unwrap();
        assert_eq!(ft("float64[]").type_id, 155);
        assert_eq!(ft("float64[3]").type_id, 59);
        assert_eq!(ft("float64[3]").capacity, 3);
        assert_eq!(ft("int32[<=5]").type_id, 102);
        assert_eq!(ft("int32[<=5]").capacity, 5);
        assert_eq!(ft("string<=8").type_id, 21);
        assert_eq!(ft("string<=8").string_capacity, 8);
        assert_eq!(ft("string<=8[2]").type_id, 69);
        assert_eq!(ft("char").type_id, 3);
        assert_eq!(ft("Foo").nested_type_name, "p/msg/Foo");
        assert_eq!(ft("q/Bar[]").type_id, 145);
        assert!(parse_field_type("float64[0]", "p").is_err());
    }

    #[test]
    fn unknown_and_bad_names_are_errors() {
        let reg = TypeRegistry::builtin();
        assert!(matches!(
            reg.type_hash("nope_msgs/msg/Nope"),
            Err(RecordError::UnknownType(_))
        ));
        assert!(matches!(
            reg.type_hash("no slash"),
            Err(RecordError::BadTypeName(_))
        ));
    }

    #[test]
    fn empty_message_gets_dummy_member() {
        let mut reg = TypeRegistry::empty();
        reg.add("p/msg/Empty", "# nothing\n").unwrap();
        let f = reg.fields("p/msg/Empty").unwrap();
        assert_eq!(f[0].name, "structure_needs_at_least_one_member");
    }
}
