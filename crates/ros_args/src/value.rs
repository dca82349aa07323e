//! Parameter values and the way rcl types a YAML scalar.
//!
//! rcl (`rcl_yaml_param_parser`, used for both `-p name:=value` and `--params-file`) does not
//! use YAML's own schema. A scalar that was quoted is always a string. An unquoted one is, in
//! this order: a bool if it is one of `y Y yes Yes YES true True TRUE on On ON` (or the `n no
//! false off` family), an integer if C `strtol(s, _, 0)` consumes all of it without overflow
//! (so `0x1F` is 31 and `010` is 8), a double if C `strtod` consumes all of it without range
//! error (plus `.inf`/`.nan` spellings), and otherwise a string. Sequences become arrays whose
//! elements must all have the same type.

use std::fmt;

/// A typed ROS 2 parameter value, as rcl would produce it from YAML.
///
/// There is no byte-array variant: YAML never produces one in rcl.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
    BoolArray(Vec<bool>),
    IntegerArray(Vec<i64>),
    DoubleArray(Vec<f64>),
    StringArray(Vec<String>),
}

impl ParamValue {
    /// The ROS type name, as `ros2 param describe` prints it.
    pub fn type_name(&self) -> &'static str {
        match self {
            ParamValue::Bool(_) => "bool",
            ParamValue::Integer(_) => "integer",
            ParamValue::Double(_) => "double",
            ParamValue::String(_) => "string",
            ParamValue::BoolArray(_) => "bool array",
            ParamValue::IntegerArray(_) => "integer array",
            ParamValue::DoubleArray(_) => "double array",
            ParamValue::StringArray(_) => "string array",
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn list<T: fmt::Debug>(f: &mut fmt::Formatter<'_>, v: &[T]) -> fmt::Result {
            write!(f, "[")?;
            for (i, x) in v.iter().enumerate() {
                if i > 0 {
                    write!(f, ", ")?;
                }
                write!(f, "{x:?}")?;
            }
            write!(f, "]")
        }
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Integer(i) => write!(f, "{i}"),
            ParamValue::Double(d) => write!(f, "{d:?}"),
            ParamValue::String(s) => write!(f, "{s:?}"),
            ParamValue::BoolArray(v) => list(f, v),
            ParamValue::IntegerArray(v) => list(f, v),
            ParamValue::DoubleArray(v) => list(f, v),
            ParamValue::StringArray(v) => list(f, v),
        }
    }
}

/// One typed scalar.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Scalar {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
}

impl Scalar {
    pub(crate) fn kind(&self) -> &'static str {
        match self {
            Scalar::Bool(_) => "bool",
            Scalar::Integer(_) => "integer",
            Scalar::Double(_) => "double",
            Scalar::String(_) => "string",
        }
    }

    pub(crate) fn into_value(self) -> ParamValue {
        match self {
            Scalar::Bool(b) => ParamValue::Bool(b),
            Scalar::Integer(i) => ParamValue::Integer(i),
            Scalar::Double(d) => ParamValue::Double(d),
            Scalar::String(s) => ParamValue::String(s),
        }
    }
}

const TRUE_WORDS: [&str; 11] = [
    "Y", "y", "yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON",
];
const FALSE_WORDS: [&str; 11] = [
    "N", "n", "no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF",
];

/// Types one YAML scalar the way rcl's `get_value` does. `quoted` is true for single- and
/// double-quoted scalars (block scalars `|` and `>` count as unquoted, as in rcl).
pub(crate) fn type_scalar(text: &str, quoted: bool) -> Scalar {
    if quoted {
        return Scalar::String(text.to_string());
    }
    if TRUE_WORDS.contains(&text) {
        return Scalar::Bool(true);
    }
    if FALSE_WORDS.contains(&text) {
        return Scalar::Bool(false);
    }
    if let Some(i) = c_strtol_full(text) {
        return Scalar::Integer(i);
    }
    if let Some(d) = yaml_special_float(text) {
        return Scalar::Double(d);
    }
    if let Some(d) = c_strtod_full(text) {
        return Scalar::Double(d);
    }
    Scalar::String(text.to_string())
}

/// Types a sequence of scalars: all elements must have the same type (rcl: "Sequence should
/// be of same type"). An empty sequence has no type and is refused, as rcl leaves such a
/// parameter without a value.
pub(crate) fn type_sequence(items: Vec<Scalar>) -> Result<ParamValue, String> {
    let Some(first) = items.first() else {
        return Err("an empty sequence has no element type, so ROS cannot type it".to_string());
    };
    let kind = first.kind();
    if let Some((i, bad)) = items.iter().enumerate().find(|(_, s)| s.kind() != kind) {
        return Err(format!(
            "sequence elements must all have the same type: element 0 is {kind}, element {i} is {}",
            bad.kind()
        ));
    }
    Ok(match first {
        Scalar::Bool(_) => ParamValue::BoolArray(
            items
                .into_iter()
                .filter_map(|s| match s {
                    Scalar::Bool(b) => Some(b),
                    _ => None,
                })
                .collect(),
        ),
        Scalar::Integer(_) => ParamValue::IntegerArray(
            items
                .into_iter()
                .filter_map(|s| match s {
                    Scalar::Integer(i) => Some(i),
                    _ => None,
                })
                .collect(),
        ),
        Scalar::Double(_) => ParamValue::DoubleArray(
            items
                .into_iter()
                .filter_map(|s| match s {
                    Scalar::Double(d) => Some(d),
                    _ => None,
                })
                .collect(),
        ),
        Scalar::String(_) => ParamValue::StringArray(
            items
                .into_iter()
                .filter_map(|s| match s {
                    Scalar::String(t) => Some(t),
                    _ => None,
                })
                .collect(),
        ),
    })
}

fn yaml_special_float(text: &str) -> Option<f64> {
    match text {
        ".nan" | ".NaN" | ".NAN" => Some(f64::NAN),
        ".inf" | ".Inf" | ".INF" | "+.inf" | "+.Inf" | "+.INF" => Some(f64::INFINITY),
        "-.inf" | "-.Inf" | "-.INF" => Some(f64::NEG_INFINITY),
        _ => None,
    }
}

/// C `isspace` in the "C" locale.
fn c_isspace(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

/// `strtol(s, &end, 0)` that succeeds only when the whole string is consumed and no range
/// error occurred (how rcl decides that a scalar is an integer).
pub(crate) fn c_strtol_full(s: &str) -> Option<i64> {
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() && c_isspace(b[i]) {
        i += 1;
    }
    let mut negative = false;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        negative = b[i] == b'-';
        i += 1;
    }
    let radix: u32 = if b.get(i) == Some(&b'0')
        && matches!(b.get(i + 1), Some(b'x') | Some(b'X'))
        && b.get(i + 2).is_some_and(|c| c.is_ascii_hexdigit())
    {
        i += 2;
        16
    } else if b.get(i) == Some(&b'0') {
        8
    } else {
        10
    };
    let start = i;
    let mut acc: i128 = 0;
    let limit: i128 = if negative {
        i128::from(i64::MAX) + 1
    } else {
        i128::from(i64::MAX)
    };
    let mut overflow = false;
    while i < b.len() {
        let Some(d) = (b[i] as char).to_digit(radix) else {
            break;
        };
        acc = acc * i128::from(radix) + i128::from(d);
        if acc > limit {
            overflow = true;
            acc = limit;
        }
        i += 1;
    }
    if i == start || i != b.len() || overflow {
        return None;
    }
    let v = if negative { -acc } else { acc };
    i64::try_from(v).ok()
}

/// `strtod(s, &end)` that succeeds only when the whole string is consumed and no range error
/// occurred (glibc reports overflow and underflow, including subnormal results, as ERANGE).
pub(crate) fn c_strtod_full(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() && c_isspace(b[i]) {
        i += 1;
    }
    let body = &s[i..];
    let (negative, unsigned) = match body.as_bytes().first() {
        Some(b'-') => (true, &body[1..]),
        Some(b'+') => (false, &body[1..]),
        _ => (false, body),
    };
    let sign = if negative { -1.0 } else { 1.0 };
    let lower = unsigned.to_ascii_lowercase();
    if lower == "inf" || lower == "infinity" {
        return Some(sign * f64::INFINITY);
    }
    if lower == "nan" || (lower.starts_with("nan(") && lower.ends_with(')')) {
        let inner = &lower[3..];
        let ok = inner.is_empty()
            || inner[1..inner.len() - 1]
                .bytes()
                .all(|c| c.is_ascii_alphanumeric() || c == b'_');
        return if ok { Some(f64::NAN) } else { None };
    }
    let ub = unsigned.as_bytes();
    if ub.len() >= 2 && ub[0] == b'0' && (ub[1] == b'x' || ub[1] == b'X') {
        return parse_hex_float(&unsigned[2..]).map(|v| sign * v);
    }
    // Decimal: digits [. digits] [(e|E) [+-] digits], at least one mantissa digit.
    let mut j = 0;
    let mut mantissa_digits = 0;
    let mut nonzero = false;
    while j < ub.len() && ub[j].is_ascii_digit() {
        nonzero |= ub[j] != b'0';
        j += 1;
        mantissa_digits += 1;
    }
    if j < ub.len() && ub[j] == b'.' {
        j += 1;
        while j < ub.len() && ub[j].is_ascii_digit() {
            nonzero |= ub[j] != b'0';
            j += 1;
            mantissa_digits += 1;
        }
    }
    if mantissa_digits == 0 {
        return None;
    }
    if j < ub.len() && (ub[j] == b'e' || ub[j] == b'E') {
        let mut k = j + 1;
        if k < ub.len() && (ub[k] == b'+' || ub[k] == b'-') {
            k += 1;
        }
        let exp_start = k;
        while k < ub.len() && ub[k].is_ascii_digit() {
            k += 1;
        }
        if k > exp_start {
            j = k;
        }
    }
    if j != ub.len() {
        return None;
    }
    let v: f64 = unsigned.parse().ok()?;
    if v.is_infinite() || (v == 0.0 && nonzero) || v.is_subnormal() {
        return None; // ERANGE
    }
    Some(sign * v)
}

/// The part of a C hex float after `0x`: hexdigits [. hexdigits] [(p|P) [+-] digits].
fn parse_hex_float(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let mut j = 0;
    let mut mantissa: f64 = 0.0;
    let mut digits = 0;
    let mut exp: i64 = 0;
    while j < b.len() && b[j].is_ascii_hexdigit() {
        mantissa = mantissa * 16.0 + f64::from((b[j] as char).to_digit(16)?);
        j += 1;
        digits += 1;
    }
    if j < b.len() && b[j] == b'.' {
        j += 1;
        while j < b.len() && b[j].is_ascii_hexdigit() {
            mantissa = mantissa * 16.0 + f64::from((b[j] as char).to_digit(16)?);
            exp -= 4;
            j += 1;
            digits += 1;
        }
    }
    if digits == 0 {
        return None;
    }
    if j < b.len() && (b[j] == b'p' || b[j] == b'P') {
        let mut k = j + 1;
        let mut neg = false;
        if k < b.len() && (b[k] == b'+' || b[k] == b'-') {
            neg = b[k] == b'-';
            k += 1;
        }
        let start = k;
        let mut e: i64 = 0;
        while k < b.len() && b[k].is_ascii_digit() {
            e = e.saturating_mul(10).saturating_add(i64::from(b[k] - b'0'));
            k += 1;
        }
        if k > start {
            exp = exp.saturating_add(if neg { -e } else { e });
            j = k;
        }
    }
    if j != b.len() {
        return None;
    }
    let e = i32::try_from(exp.clamp(-2000, 2000)).ok()?;
    let v = mantissa * 2f64.powi(e);
    if v.is_infinite() || (v == 0.0 && mantissa != 0.0) || v.is_subnormal() {
        return None;
    }
    Some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bools_follow_rcl_word_list() {
        for w in ["true", "True", "TRUE", "yes", "on", "Y", "y"] {
            assert_eq!(type_scalar(w, false), Scalar::Bool(true), "{w}");
        }
        for w in ["false", "no", "Off", "N", "n"] {
            assert_eq!(type_scalar(w, false), Scalar::Bool(false), "{w}");
        }
        assert_eq!(type_scalar("tRuE", false), Scalar::String("tRuE".into()));
        assert_eq!(type_scalar("true", true), Scalar::String("true".into()));
    }

    #[test]
    fn integers_use_strtol_base_zero() {
        assert_eq!(type_scalar("42", false), Scalar::Integer(42));
        assert_eq!(type_scalar("-7", false), Scalar::Integer(-7));
        assert_eq!(type_scalar("+3", false), Scalar::Integer(3));
        assert_eq!(type_scalar("0x1F", false), Scalar::Integer(31));
        assert_eq!(type_scalar("-0x10", false), Scalar::Integer(-16));
        assert_eq!(type_scalar("010", false), Scalar::Integer(8));
        assert_eq!(type_scalar("0", false), Scalar::Integer(0));
        assert_eq!(
            type_scalar("-9223372036854775808", false),
            Scalar::Integer(i64::MIN)
        );
        assert_eq!(
            type_scalar("9223372036854775807", false),
            Scalar::Integer(i64::MAX)
        );
        // Not an octal number, but strtod reads it.
        assert_eq!(type_scalar("08", false), Scalar::Double(8.0));
        // Overflows long: strtod takes over.
        assert_eq!(
            type_scalar("9223372036854775808", false),
            Scalar::Double(9.223_372_036_854_776e18)
        );
        assert_eq!(type_scalar("42", true), Scalar::String("42".into()));
    }

    #[test]
    fn doubles_use_strtod() {
        assert_eq!(type_scalar("1.5", false), Scalar::Double(1.5));
        assert_eq!(type_scalar("-0.25", false), Scalar::Double(-0.25));
        assert_eq!(type_scalar("1e3", false), Scalar::Double(1000.0));
        assert_eq!(type_scalar("1.", false), Scalar::Double(1.0));
        assert_eq!(type_scalar(".5", false), Scalar::Double(0.5));
        assert_eq!(type_scalar("0x1.8p1", false), Scalar::Double(3.0));
        assert_eq!(type_scalar("inf", false), Scalar::Double(f64::INFINITY));
        assert_eq!(
            type_scalar("-.inf", false),
            Scalar::Double(f64::NEG_INFINITY)
        );
        match type_scalar(".nan", false) {
            Scalar::Double(d) => assert!(d.is_nan()),
            other => panic!("{other:?}"),
        }
        // Out of range: a string, as glibc sets ERANGE.
        assert_eq!(type_scalar("1e999", false), Scalar::String("1e999".into()));
        assert_eq!(
            type_scalar("1e-400", false),
            Scalar::String("1e-400".into())
        );
        // Partial numbers are strings.
        assert_eq!(type_scalar("1.5m", false), Scalar::String("1.5m".into()));
        assert_eq!(type_scalar("1_000", false), Scalar::String("1_000".into()));
        assert_eq!(type_scalar("0x", false), Scalar::String("0x".into()));
        assert_eq!(type_scalar("e5", false), Scalar::String("e5".into()));
        assert_eq!(type_scalar("~", false), Scalar::String("~".into()));
        assert_eq!(type_scalar("null", false), Scalar::String("null".into()));
    }

    #[test]
    fn sequences_need_one_type() {
        assert_eq!(
            type_sequence(vec![Scalar::Integer(1), Scalar::Integer(2)]),
            Ok(ParamValue::IntegerArray(vec![1, 2]))
        );
        let err = type_sequence(vec![Scalar::Integer(1), Scalar::Double(2.0)]).unwrap_err();
        assert!(err.contains("element 1 is double"), "{err}");
        assert!(type_sequence(vec![]).is_err());
    }

    #[test]
    fn display_is_yaml_like() {
        assert_eq!(
            ParamValue::DoubleArray(vec![1.0, 2.5]).to_string(),
            "[1.0, 2.5]"
        );
        assert_eq!(ParamValue::String("a b".into()).to_string(), "\"a b\"");
        assert_eq!(ParamValue::Integer(3).type_name(), "integer");
    }
}
