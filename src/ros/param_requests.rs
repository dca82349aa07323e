//! The parameter services' answers, computed from a decoded request and the [`ParamTable`]
//! with no DDS, logging or events: [`super::param_services`] serves them, the fuzz targets
//! (`fuzz/`) drive them with requests decoded from arbitrary bytes.

use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};

use super::param_wire as wire;
use crate::bridge::param_table::ParamTable;
use ros_args::ParamValue;

/// A name with the decoded value of a `SetParameters` entry (`None`: NOT_SET, i.e. unset).
pub type DecodedEntry = (String, Result<Option<ParamValue>, String>);

/// What a set request did: the answer, the parameters that changed (for the event and the
/// controller), and the refusals to log.
#[derive(Debug, Clone, PartialEq)]
pub struct SetOutcome<R> {
    pub response: R,
    pub changed: Vec<(String, ParamValue)>,
    /// (parameter or "", reason) of each refusal.
    pub refused: Vec<(String, String)>,
}

pub fn get(t: &ParamTable, req: &GetParametersRequest) -> GetParametersResponse {
    GetParametersResponse {
        values: req
            .names
            .iter()
            .map(|n| t.get(n).map(wire::to_raw).unwrap_or_else(wire::empty_value))
            .collect(),
    }
}

pub fn get_types(t: &ParamTable, req: &GetParameterTypesRequest) -> GetParameterTypesResponse {
    GetParameterTypesResponse {
        values: req
            .names
            .iter()
            .map(|n| t.get(n).map(wire::type_code).unwrap_or(wire::NOT_SET))
            .collect(),
    }
}

pub fn list(t: &ParamTable, req: &ListParametersRequest) -> ListParametersResponse {
    let (names, prefixes) = t.list(&req.prefixes, req.depth);
    ListParametersResponse {
        result: ListParametersResult { names, prefixes },
    }
}

/// Like rclcpp and rclpy: any undeclared name makes the answer empty.
pub fn describe(t: &ParamTable, req: &DescribeParametersRequest) -> DescribeParametersResponse {
    let found: Option<Vec<raw::ParameterDescriptor>> = req
        .names
        .iter()
        .map(|n| t.spec(n).map(wire::descriptor))
        .collect();
    DescribeParametersResponse {
        values: found.unwrap_or_default(),
    }
}

/// Decodes the request; a value that cannot be decoded is a refusal of that entry.
pub fn decode(req: &SetParametersRequest) -> Vec<DecodedEntry> {
    req.parameter
        .iter()
        .map(|p| (p.name.clone(), wire::from_raw(&p.value)))
        .collect()
}

/// `SetParameters`: each entry on its own, in order, one result per entry.
pub fn set(t: &mut ParamTable, req: &SetParametersRequest) -> SetOutcome<SetParametersResponse> {
    let mut results = Vec::new();
    let mut changed = Vec::new();
    let mut refused = Vec::new();
    for (name, value) in decode(req) {
        let r = match value {
            Err(e) => Err(e),
            Ok(v) => {
                let r = t.set_atomically(&[(name.clone(), v.clone())]);
                if let (Ok(()), Some(v)) = (&r, v) {
                    changed.push((name.clone(), v));
                }
                r
            }
        };
        if let Err(e) = &r {
            refused.push((name.clone(), e.clone()));
        }
        results.push(raw::SetParametersResult {
            successful: r.is_ok(),
            reason: r.err().unwrap_or_default(),
        });
    }
    SetOutcome {
        response: SetParametersResponse { results },
        changed,
        refused,
    }
}

/// `SetParametersAtomically`: all entries or none.
pub fn set_atomically(
    t: &mut ParamTable,
    req: &SetParametersRequest,
) -> SetOutcome<SetParametersAtomicallyResponse> {
    let mut changes = Vec::new();
    let mut bad = None;
    for (name, v) in decode(req) {
        match v {
            Ok(v) => changes.push((name, v)),
            Err(e) => {
                bad = Some(format!("parameter '{name}': {e}"));
                break;
            }
        }
    }
    let r = match bad {
        Some(e) => Err(e),
        None => t.set_atomically(&changes),
    };
    let (changed, refused) = match &r {
        Ok(()) => (
            changes
                .into_iter()
                .filter_map(|(n, v)| v.map(|v| (n, v)))
                .collect(),
            vec![],
        ),
        Err(e) => (vec![], vec![(String::new(), e.clone())]),
    };
    SetOutcome {
        response: SetParametersAtomicallyResponse {
            result: raw::SetParametersResult {
                successful: r.is_ok(),
                reason: r.err().unwrap_or_default(),
            },
        },
        changed,
        refused,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::param_table::ParamSpec;
    use ros2_client::parameters::raw::Parameter;

    fn table() -> ParamTable {
        ParamTable::new(
            vec![
                ParamSpec::new("a", ParamValue::Integer(1), "").int_range(0, 10, 1),
                ParamSpec::new("b", ParamValue::Bool(false), ""),
            ],
            None,
        )
    }

    fn req(entries: &[(&str, raw::ParameterValue)]) -> SetParametersRequest {
        SetParametersRequest {
            parameter: entries
                .iter()
                .map(|(n, v)| Parameter {
                    name: n.to_string(),
                    value: v.clone(),
                })
                .collect(),
        }
    }

    #[test]
    fn set_refuses_each_bad_entry_and_applies_the_rest() {
        let mut t = table();
        let mut bad = wire::empty_value();
        bad.ptype = 200;
        let r = req(&[
            ("a", wire::to_raw(&ParamValue::Integer(5))),
            ("b", bad),
            ("a", wire::to_raw(&ParamValue::Integer(11))),
        ]);
        let out = set(&mut t, &r);
        let ok: Vec<bool> = out.response.results.iter().map(|r| r.successful).collect();
        assert_eq!(ok, [true, false, false]);
        assert_eq!(out.changed, [("a".to_string(), ParamValue::Integer(5))]);
        assert_eq!(out.refused.len(), 2);
        assert_eq!(t.get("a"), Some(&ParamValue::Integer(5)));
    }

    #[test]
    fn set_atomically_applies_all_or_none() {
        let mut t = table();
        let r = req(&[
            ("a", wire::to_raw(&ParamValue::Integer(5))),
            ("b", wire::to_raw(&ParamValue::Integer(1))),
        ]);
        let out = set_atomically(&mut t, &r);
        assert!(!out.response.result.successful);
        assert!(out.changed.is_empty());
        assert_eq!(t.get("a"), Some(&ParamValue::Integer(1)));
        let r = req(&[
            ("a", wire::to_raw(&ParamValue::Integer(5))),
            ("b", wire::to_raw(&ParamValue::Bool(true))),
        ]);
        let out = set_atomically(&mut t, &r);
        assert!(out.response.result.successful);
        assert_eq!(out.changed.len(), 2);
        assert_eq!(t.get("b"), Some(&ParamValue::Bool(true)));
    }

    #[test]
    fn describe_is_empty_when_any_name_is_undeclared() {
        let t = table();
        let d = |names: &[&str]| {
            describe(
                &t,
                &DescribeParametersRequest {
                    names: names.iter().map(|s| s.to_string()).collect(),
                },
            )
            .values
            .len()
        };
        assert_eq!(d(&["a", "b"]), 2);
        assert_eq!(d(&["a", "nope"]), 0);
    }
}
