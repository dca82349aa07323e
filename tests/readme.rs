//! The README's parameter table is the descriptor table: every parameter, its default (the
//! bundled file), its range and its description. On a mismatch this test prints the table to
//! paste.

use pta_core::{ValueKind, DESCRIPTORS};

fn expected_table() -> String {
    let p = pta_walker::bridge::params::bundled().expect("bundled");
    let mut s = String::from(
        "| parameter | type | default | range | live | description |\n|---|---|---|---|---|---|\n",
    );
    for d in DESCRIPTORS {
        let default = pta_walker::bridge::params::get(&p, d.name)
            .map(|v| ros_args::value_to_yaml(&v))
            .unwrap_or_default();
        let range = match (d.kind, d.range) {
            (_, Some((lo, hi))) => format!("{lo} .. {hi}"),
            _ => String::new(),
        };
        let kind = match d.kind {
            ValueKind::Bool => "bool",
            ValueKind::Integer => "int",
            ValueKind::Double => "double",
            ValueKind::String => "string",
            ValueKind::StringArray => "string[]",
        };
        let live = if d.read_only { "no" } else { "yes" };
        s.push_str(&format!(
            "| `{}` | {kind} | `{}` | {range} | {live} | {} |\n",
            d.name,
            default.replace('|', "\\|"),
            d.description.replace('|', "\\|")
        ));
    }
    for (name, default, description) in pta_walker::bridge::params::NODE_PARAMS {
        let default = ros_args::value_to_yaml(&ros_args::ParamValue::String(default.to_string()));
        s.push_str(&format!(
            "| `{name}` | string | `{default}` |  | no | {description} |\n"
        ));
    }
    for (name, default, (lo, hi), description) in pta_walker::bridge::params::NODE_INT_PARAMS {
        s.push_str(&format!(
            "| `{name}` | int | `{default}` | {lo} .. {hi} | no | {description} |\n"
        ));
    }
    s
}

#[test]
fn readme_parameter_table_matches_the_descriptors() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    let table = expected_table();
    assert!(
        readme.contains(&table),
        "README.md's parameter table is out of date; it should contain:\n\n{table}"
    );
}
