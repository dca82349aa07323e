//! A setting's value from outside, its type, and how each Rust type of a setting reads and
//! writes it.

use super::types::Generator;
use crate::frames::Side;
use std::fmt;

/// A setting's value, as it comes from outside.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
    StringArray(Vec<String>),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Bool(b) => write!(f, "{b}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Double(d) => write!(f, "{d:?}"),
            Value::String(s) => write!(f, "{s:?}"),
            Value::StringArray(v) => write!(f, "{v:?}"),
        }
    }
}

/// The type of a setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    Bool,
    Integer,
    Double,
    String,
    StringArray,
}

impl ValueKind {
    pub fn name(self) -> &'static str {
        match self {
            ValueKind::Bool => "bool",
            ValueKind::Integer => "integer",
            ValueKind::Double => "double",
            ValueKind::String => "string",
            ValueKind::StringArray => "string array",
        }
    }
}

/// One parameter: name, type, range, and whether it can change while the node runs.
#[derive(Clone, Copy, Debug)]
pub struct Descriptor {
    pub name: &'static str,
    pub kind: ValueKind,
    /// Inclusive numeric range (for integer and double parameters).
    pub range: Option<(f64, f64)>,
    /// Read-only parameters are set at start-up only (robot structure, sensor frames).
    pub read_only: bool,
    pub description: &'static str,
}

/// Why a setting was refused: its key and the reason.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
#[error("{key}: {reason}")]
pub struct ConfigError {
    pub key: String,
    pub reason: String,
}

impl ConfigError {
    pub fn new(key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            reason: reason.into(),
        }
    }
}

pub(super) trait Setting: Sized {
    const KIND: ValueKind;
    fn to_value(&self) -> Value;
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError>;
    fn as_number(&self) -> Option<f64> {
        None
    }
}

fn type_mismatch(key: &str, expected: ValueKind, v: &Value) -> ConfigError {
    ConfigError::new(key, format!("expected a {}, got {v}", expected.name()))
}

impl Setting for f64 {
    const KIND: ValueKind = ValueKind::Double;
    fn to_value(&self) -> Value {
        Value::Double(*self)
    }
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError> {
        // As rclcpp: the type must match, an integer is not taken for a double.
        let x = match v {
            Value::Double(d) => *d,
            Value::Integer(i) => {
                return Err(ConfigError::new(
                    key,
                    format!("expected a double, got the integer {i} (write {i}.0 for a double)"),
                ))
            }
            _ => return Err(type_mismatch(key, Self::KIND, v)),
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(ConfigError::new(key, format!("{x} is not a finite number")))
        }
    }
    fn as_number(&self) -> Option<f64> {
        Some(*self)
    }
}

impl Setting for u32 {
    const KIND: ValueKind = ValueKind::Integer;
    fn to_value(&self) -> Value {
        Value::Integer(i64::from(*self))
    }
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError> {
        match v {
            Value::Integer(i) => u32::try_from(*i).map_err(|_| {
                ConfigError::new(key, format!("{i} is not a non-negative 32-bit integer"))
            }),
            _ => Err(type_mismatch(key, Self::KIND, v)),
        }
    }
    fn as_number(&self) -> Option<f64> {
        Some(f64::from(*self))
    }
}

impl Setting for bool {
    const KIND: ValueKind = ValueKind::Bool;
    fn to_value(&self) -> Value {
        Value::Bool(*self)
    }
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError> {
        match v {
            Value::Bool(b) => Ok(*b),
            _ => Err(type_mismatch(key, Self::KIND, v)),
        }
    }
}

impl Setting for String {
    const KIND: ValueKind = ValueKind::String;
    fn to_value(&self) -> Value {
        Value::String(self.clone())
    }
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError> {
        match v {
            Value::String(s) => Ok(s.clone()),
            _ => Err(type_mismatch(key, Self::KIND, v)),
        }
    }
}

impl Setting for Vec<String> {
    const KIND: ValueKind = ValueKind::StringArray;
    fn to_value(&self) -> Value {
        Value::StringArray(self.clone())
    }
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError> {
        match v {
            Value::StringArray(s) => Ok(s.clone()),
            _ => Err(type_mismatch(key, Self::KIND, v)),
        }
    }
}

impl Setting for Side {
    const KIND: ValueKind = ValueKind::String;
    fn to_value(&self) -> Value {
        Value::String(self.name().to_string())
    }
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError> {
        match v {
            Value::String(s) if s == "left" => Ok(Side::Left),
            Value::String(s) if s == "right" => Ok(Side::Right),
            Value::String(s) => Err(ConfigError::new(
                key,
                format!("{s:?} is neither \"left\" nor \"right\""),
            )),
            _ => Err(type_mismatch(key, Self::KIND, v)),
        }
    }
}

impl Setting for Generator {
    const KIND: ValueKind = ValueKind::String;
    fn to_value(&self) -> Value {
        Value::String(self.name().to_string())
    }
    fn from_value(key: &str, v: &Value) -> Result<Self, ConfigError> {
        match v {
            Value::String(s) => Generator::from_name(s).ok_or_else(|| {
                ConfigError::new(
                    key,
                    format!("{s:?} is not one of {}", Generator::NAMES.join(", ")),
                )
            }),
            _ => Err(type_mismatch(key, Self::KIND, v)),
        }
    }
}
