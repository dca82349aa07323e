//! Parameter values and descriptors to and from ros2-client's raw `rcl_interfaces` types, for
//! the parameter services.

use ros2_client::parameters::raw;

use crate::bridge::param_table::{ParamSpec, Range};
use ros_args::ParamValue;

pub const NOT_SET: u8 = 0;

pub fn type_code(v: &ParamValue) -> u8 {
    match v {
        ParamValue::Bool(_) => 1,
        ParamValue::Integer(_) => 2,
        ParamValue::Double(_) => 3,
        ParamValue::String(_) => 4,
        ParamValue::BoolArray(_) => 6,
        ParamValue::IntegerArray(_) => 7,
        ParamValue::DoubleArray(_) => 8,
        ParamValue::StringArray(_) => 9,
    }
}

pub fn empty_value() -> raw::ParameterValue {
    raw::ParameterValue {
        ptype: NOT_SET,
        boolean_value: false,
        int_value: 0,
        double_value: 0.0,
        string_value: String::new(),
        byte_array: vec![],
        bool_array: vec![],
        int_array: vec![],
        double_array: vec![],
        string_array: vec![],
    }
}

pub fn to_raw(v: &ParamValue) -> raw::ParameterValue {
    let mut r = empty_value();
    r.ptype = type_code(v);
    match v {
        ParamValue::Bool(b) => r.boolean_value = *b,
        ParamValue::Integer(i) => r.int_value = *i,
        ParamValue::Double(d) => r.double_value = *d,
        ParamValue::String(s) => r.string_value = s.clone(),
        ParamValue::BoolArray(a) => r.bool_array = a.clone(),
        ParamValue::IntegerArray(a) => r.int_array = a.clone(),
        ParamValue::DoubleArray(a) => r.double_array = a.clone(),
        ParamValue::StringArray(a) => r.string_array = a.clone(),
    }
    r
}

/// `Ok(None)` for NOT_SET; byte arrays are not supported by this node.
pub fn from_raw(r: &raw::ParameterValue) -> Result<Option<ParamValue>, String> {
    Ok(Some(match r.ptype {
        0 => return Ok(None),
        1 => ParamValue::Bool(r.boolean_value),
        2 => ParamValue::Integer(r.int_value),
        3 => ParamValue::Double(r.double_value),
        4 => ParamValue::String(r.string_value.clone()),
        5 => return Err("byte array parameters are not supported".to_string()),
        6 => ParamValue::BoolArray(r.bool_array.clone()),
        7 => ParamValue::IntegerArray(r.int_array.clone()),
        8 => ParamValue::DoubleArray(r.double_array.clone()),
        9 => ParamValue::StringArray(r.string_array.clone()),
        other => return Err(format!("unknown parameter type code {other}")),
    }))
}

pub fn descriptor(spec: &ParamSpec) -> raw::ParameterDescriptor {
    let (floating_point_range, integer_range) = match spec.range {
        Range::None => (vec![], vec![]),
        Range::Integer { from, to, step } => (
            vec![],
            vec![raw::IntegerRange {
                from_value: from,
                to_value: to,
                step: i64::try_from(step).unwrap_or(i64::MAX),
            }],
        ),
        Range::Double { from, to, step } => (
            vec![raw::FloatingPointRange {
                from_value: from,
                to_value: to,
                step,
            }],
            vec![],
        ),
    };
    raw::ParameterDescriptor {
        name: spec.name.clone(),
        r#type: type_code(&spec.default),
        description: spec.description.clone(),
        additional_constraints: spec.additional_constraints.clone(),
        read_only: spec.read_only,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}

#[cfg(test)]
mod tests {
    use super as wire;
    use super::*;

    #[test]
    fn wire_round_trip() {
        for v in [
            ParamValue::Bool(true),
            ParamValue::Integer(-3),
            ParamValue::Double(2.5),
            ParamValue::String("s".into()),
            ParamValue::BoolArray(vec![true]),
            ParamValue::IntegerArray(vec![1, 2]),
            ParamValue::DoubleArray(vec![0.5]),
            ParamValue::StringArray(vec!["a".into()]),
        ] {
            assert_eq!(wire::from_raw(&wire::to_raw(&v)), Ok(Some(v)));
        }
        assert_eq!(wire::from_raw(&wire::empty_value()), Ok(None));
        let mut bytes = wire::empty_value();
        bytes.ptype = 5;
        assert!(wire::from_raw(&bytes).is_err());
        let spec = ParamSpec::new("rate_hz", ParamValue::Integer(200), "control rate")
            .int_range(1, 1000, 1);
        let d = wire::descriptor(&spec);
        assert_eq!(d.integer_range.len(), 1);
        assert_eq!(d.integer_range[0].to_value, 1000);
        assert_eq!(d.r#type, 2);
        assert_eq!(d.description, "control rate");
    }
}
