//! Writing what [`crate::params_file`] reads: parameter values as YAML, and the one string
//! escaper of the workspace (YAML double-quoted scalars, which with `ascii_only` are also JSON
//! string literals as Python's `json.dumps` writes them).

use crate::ParamValue;
use std::fmt::Write;

/// Appends `s` as a double-quoted scalar: `"`, `\` and control characters escaped (`\n`, `\r`,
/// `\t`, else `\uXXXX`), so it reads back as the same string whatever it holds; with
/// `ascii_only` every character above `~` is escaped too, as UTF-16 `\uXXXX` units (JSON).
pub fn quote_into(out: &mut String, s: &str, ascii_only: bool) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() || (ascii_only && c > '\x7e') => {
                let mut units = [0u16; 2];
                for unit in c.encode_utf16(&mut units) {
                    let _ = write!(out, "\\u{unit:04x}");
                }
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

/// [`quote_into`] a new string.
pub fn quote(s: &str, ascii_only: bool) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    quote_into(&mut out, s, ascii_only);
    out
}

/// A parameter value as it is written in a ROS 2 parameter file (strings always quoted, so
/// they read back as strings; doubles always with a decimal point or exponent).
pub fn value_to_yaml(v: &ParamValue) -> String {
    let list = |items: Vec<String>| format!("[{}]", items.join(", "));
    let q = |s: &String| quote(s, false);
    match v {
        ParamValue::Bool(b) => b.to_string(),
        ParamValue::Integer(i) => i.to_string(),
        ParamValue::Double(d) => format!("{d:?}"),
        ParamValue::String(s) => q(s),
        ParamValue::BoolArray(a) => list(a.iter().map(|b| b.to_string()).collect()),
        ParamValue::IntegerArray(a) => list(a.iter().map(|i| i.to_string()).collect()),
        ParamValue::DoubleArray(a) => list(a.iter().map(|d| format!("{d:?}")).collect()),
        ParamValue::StringArray(a) => list(a.iter().map(q).collect()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_escapes_what_must_be_escaped() {
        assert_eq!(
            quote("a\"b\\c\nd\re\tf\u{1}g", false),
            r#""a\"b\\c\nd\re\tf\u0001g""#
        );
        assert_eq!(quote("é", false), "\"é\"");
        assert_eq!(quote("é😀", true), r#""\u00e9\ud83d\ude00""#);
    }

    #[test]
    fn written_values_read_back() {
        for v in [
            ParamValue::String("x: \"y\"\r\n\t\u{1}".into()),
            ParamValue::Double(-0.0625),
            ParamValue::Integer(7),
            ParamValue::StringArray(vec!["a".into(), "b c".into()]),
        ] {
            let text = format!("n:\n  ros__parameters:\n    k: {}\n", value_to_yaml(&v));
            let f = crate::parse_params_yaml(&text, "t").expect("parses");
            assert_eq!(f.for_node("/n"), vec![("k".to_string(), v)], "{text}");
        }
    }
}
