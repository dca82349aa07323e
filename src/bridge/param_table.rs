//! Declared parameters: descriptors (description, range, read-only), the current values, and
//! the rules for changing them, as rclcpp applies them. No DDS here; `param_services.rs`
//! serves this table over the six `rcl_interfaces` services and `/parameter_events`.
//!
//! A change is accepted only if every rule passes, in this order: the parameter is declared;
//! it is not read-only (after start-up); the value has the declared type (no implicit
//! integer -> double, as in rclcpp); numbers are inside the declared range and on its step
//! (arrays element-wise); and the node's validator accepts the whole candidate set (so
//! cross-parameter rules such as "T1 < Ts" work). A refused change leaves every value as it
//! was and returns the reason.

use std::collections::BTreeMap;
use std::fmt;

use ros_args::ParamValue;

/// Tolerance rclcpp uses when checking floating-point ranges and steps.
pub const FLOAT_RANGE_TOLERANCE: f64 = 1e-6;

/// The numeric range of a parameter (`step` 0 = any value in the range).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    None,
    Integer { from: i64, to: i64, step: u64 },
    Double { from: f64, to: f64, step: f64 },
}

/// How a parameter is declared.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    pub name: String,
    pub default: ParamValue,
    pub description: String,
    /// Plain-language constraints that the range cannot express.
    pub additional_constraints: String,
    /// Settable at start-up (params file, `-p`) only.
    pub read_only: bool,
    pub range: Range,
}

impl ParamSpec {
    pub fn new(name: &str, default: ParamValue, description: &str) -> Self {
        ParamSpec {
            name: name.to_string(),
            default,
            description: description.to_string(),
            additional_constraints: String::new(),
            read_only: false,
            range: Range::None,
        }
    }

    pub fn int_range(mut self, from: i64, to: i64, step: u64) -> Self {
        self.range = Range::Integer { from, to, step };
        self
    }

    pub fn double_range(mut self, from: f64, to: f64, step: f64) -> Self {
        self.range = Range::Double { from, to, step };
        self
    }

    pub fn read_only(mut self) -> Self {
        self.read_only = true;
        self
    }

    pub fn constraints(mut self, text: &str) -> Self {
        self.additional_constraints = text.to_string();
        self
    }
}

/// A read-only view of parameter values (the candidate set given to validators).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParamSet {
    values: BTreeMap<String, ParamValue>,
}

impl ParamSet {
    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.values.get(name)
    }

    pub fn f64(&self, name: &str) -> Option<f64> {
        match self.values.get(name) {
            Some(ParamValue::Double(d)) => Some(*d),
            _ => None,
        }
    }

    pub fn i64(&self, name: &str) -> Option<i64> {
        match self.values.get(name) {
            Some(ParamValue::Integer(i)) => Some(*i),
            _ => None,
        }
    }

    pub fn bool(&self, name: &str) -> Option<bool> {
        match self.values.get(name) {
            Some(ParamValue::Bool(b)) => Some(*b),
            _ => None,
        }
    }

    pub fn str(&self, name: &str) -> Option<&str> {
        match self.values.get(name) {
            Some(ParamValue::String(s)) => Some(s),
            _ => None,
        }
    }

    pub fn iter(&self) -> impl Iterator<Item = (&String, &ParamValue)> {
        self.values.iter()
    }
}

/// A set built offline (`pta_walker replay` rebuilds the node's set from a bag).
impl FromIterator<(String, ParamValue)> for ParamSet {
    fn from_iter<I: IntoIterator<Item = (String, ParamValue)>>(iter: I) -> Self {
        ParamSet {
            values: iter.into_iter().collect(),
        }
    }
}

/// Checks the whole candidate set; `Err(reason)` refuses the change.
pub type Validator = Box<dyn Fn(&ParamSet) -> Result<(), String> + Send + Sync>;

/// Why start-up parameters could not be applied.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError(pub String);

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ConfigError {}

/// The node's parameters.
pub struct ParamTable {
    specs: Vec<ParamSpec>,
    values: ParamSet,
    validator: Option<Validator>,
}

impl fmt::Debug for ParamTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ParamTable")
            .field("specs", &self.specs)
            .field("values", &self.values)
            .finish_non_exhaustive()
    }
}

fn same_type(a: &ParamValue, b: &ParamValue) -> bool {
    std::mem::discriminant(a) == std::mem::discriminant(b)
}

fn check_int(name: &str, v: i64, from: i64, to: i64, step: u64) -> Result<(), String> {
    if v < from || v > to {
        return Err(format!("{name} = {v} is outside its range [{from}, {to}]"));
    }
    if step > 0 && v != to {
        let off = i128::from(v) - i128::from(from);
        if off % i128::from(step) != 0 {
            return Err(format!(
                "{name} = {v} is not on its step: {from} + k * {step} (or {to})"
            ));
        }
    }
    Ok(())
}

fn check_double(name: &str, v: f64, from: f64, to: f64, step: f64) -> Result<(), String> {
    let tol = FLOAT_RANGE_TOLERANCE;
    if v.is_nan() {
        return Err(format!("{name} is NaN; it must be in [{from:?}, {to:?}]"));
    }
    if (v - from).abs() < tol || (v - to).abs() < tol {
        return Ok(());
    }
    if v < from || v > to {
        return Err(format!(
            "{name} = {v:?} is outside its range [{from:?}, {to:?}]"
        ));
    }
    if step != 0.0 {
        let k = ((v - from) / step).round();
        if (v - (from + k * step)).abs() >= tol {
            return Err(format!(
                "{name} = {v:?} is not on its step: {from:?} + k * {step:?} (or {to:?})"
            ));
        }
    }
    Ok(())
}

fn check_range(spec: &ParamSpec, value: &ParamValue) -> Result<(), String> {
    let name = &spec.name;
    match (spec.range, value) {
        (Range::None, _) => Ok(()),
        (Range::Integer { from, to, step }, ParamValue::Integer(v)) => {
            check_int(name, *v, from, to, step)
        }
        (Range::Integer { from, to, step }, ParamValue::IntegerArray(vs)) => vs
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| check_int(&format!("{name}[{i}]"), *v, from, to, step)),
        (Range::Double { from, to, step }, ParamValue::Double(v)) => {
            check_double(name, *v, from, to, step)
        }
        (Range::Double { from, to, step }, ParamValue::DoubleArray(vs)) => vs
            .iter()
            .enumerate()
            .try_for_each(|(i, v)| check_double(&format!("{name}[{i}]"), *v, from, to, step)),
        _ => Ok(()),
    }
}

impl ParamTable {
    /// The table with every parameter at its default. Panics never; a default that breaks
    /// its own range or the validator is reported by [`ParamTable::start`].
    pub fn new(specs: Vec<ParamSpec>, validator: Option<Validator>) -> Self {
        let values = ParamSet {
            values: specs
                .iter()
                .map(|s| (s.name.clone(), s.default.clone()))
                .collect(),
        };
        ParamTable {
            specs,
            values,
            validator,
        }
    }

    /// Applies start-up overrides (read-only parameters may be set here) and checks the
    /// result. Overrides for undeclared names are returned as warnings, as rclcpp ignores
    /// them. Any other problem is an error naming the parameter.
    pub fn start(
        &mut self,
        overrides: &[(String, ParamValue)],
    ) -> Result<Vec<String>, ConfigError> {
        let mut warnings = Vec::new();
        let mut candidate = self.values.clone();
        for (name, value) in overrides {
            let Some(spec) = self.spec(name) else {
                warnings.push(format!(
                    "parameter override '{name}' ignored: no such parameter"
                ));
                continue;
            };
            self.check_one(spec, value, true).map_err(ConfigError)?;
            candidate.values.insert(name.clone(), value.clone());
        }
        for spec in &self.specs {
            if let Some(v) = candidate.get(&spec.name) {
                check_range(spec, v).map_err(|e| ConfigError(format!("default: {e}")))?;
            }
        }
        if let Some(v) = &self.validator {
            v(&candidate).map_err(|e| ConfigError(format!("parameters refused: {e}")))?;
        }
        self.values = candidate;
        Ok(warnings)
    }

    fn check_one(
        &self,
        spec: &ParamSpec,
        value: &ParamValue,
        at_start: bool,
    ) -> Result<(), String> {
        let name = &spec.name;
        if spec.read_only && !at_start {
            return Err(format!("parameter '{name}' is read-only"));
        }
        if !same_type(&spec.default, value) {
            let hint = match (&spec.default, value) {
                (ParamValue::Double(_), ParamValue::Integer(i)) => {
                    format!(" (write {i}.0 for a double)")
                }
                _ => String::new(),
            };
            return Err(format!(
                "parameter '{name}' is of type {}, setting it to {} is not allowed{hint}",
                spec.default.type_name(),
                value.type_name()
            ));
        }
        check_range(spec, value)
    }

    pub fn spec(&self, name: &str) -> Option<&ParamSpec> {
        self.specs.iter().find(|s| s.name == name)
    }

    pub fn specs(&self) -> &[ParamSpec] {
        &self.specs
    }

    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.values.get(name)
    }

    pub fn values(&self) -> &ParamSet {
        &self.values
    }

    /// Sets all of `changes` or none (`SetParametersAtomically`). `None` as a value asks to
    /// unset the parameter, which declared parameters refuse.
    pub fn set_atomically(
        &mut self,
        changes: &[(String, Option<ParamValue>)],
    ) -> Result<(), String> {
        let mut candidate = self.values.clone();
        for (name, value) in changes {
            let Some(spec) = self.spec(name) else {
                return Err(format!("parameter '{name}' is not declared"));
            };
            let Some(value) = value else {
                return Err(format!(
                    "parameter '{name}' cannot be unset: it is declared with a fixed type"
                ));
            };
            self.check_one(spec, value, false)?;
            candidate.values.insert(name.clone(), value.clone());
        }
        if let Some(v) = &self.validator {
            v(&candidate)?;
        }
        self.values = candidate;
        Ok(())
    }

    /// Sets each change on its own, in order (`SetParameters`): one result per change.
    pub fn set_each(
        &mut self,
        changes: &[(String, Option<ParamValue>)],
    ) -> Vec<Result<(), String>> {
        changes
            .iter()
            .map(|c| self.set_atomically(std::slice::from_ref(c)))
            .collect()
    }

    /// `ListParameters` with rclcpp's semantics: with no prefixes, names with fewer than
    /// `depth` dots (0 = any depth); otherwise names equal to a prefix or under `prefix.`
    /// within `depth` more levels. Also returns the distinct namespaces of the listed names.
    pub fn list(&self, prefixes: &[String], depth: u64) -> (Vec<String>, Vec<String>) {
        let within = |s: &str| depth == 0 || (s.matches('.').count() as u64) < depth;
        let mut names = Vec::new();
        let mut spaces: Vec<String> = Vec::new();
        for name in self.values.values.keys() {
            let all = prefixes.is_empty() && within(name);
            let by_prefix = prefixes.iter().any(|p| {
                name == p
                    || name
                        .strip_prefix(p.as_str())
                        .and_then(|r| r.strip_prefix('.'))
                        .is_some_and(|r| within(&format!(".{r}")))
            });
            if all || by_prefix {
                names.push(name.clone());
                if let Some((ns, _)) = name.rsplit_once('.') {
                    if !spaces.iter().any(|s| s == ns) {
                        spaces.push(ns.to_string());
                    }
                }
            }
        }
        (names, spaces)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> ParamTable {
        let specs = vec![
            ParamSpec::new("rate_hz", ParamValue::Integer(200), "control rate")
                .int_range(1, 1000, 0),
            ParamSpec::new("gait.ts", ParamValue::Double(2.0), "single support time")
                .double_range(0.2, 10.0, 0.0),
            ParamSpec::new("gait.t1", ParamValue::Double(1.0), "hip x split")
                .double_range(0.0, 10.0, 0.0),
            ParamSpec::new("gait.step_mm", ParamValue::Integer(100), "step").int_range(0, 200, 10),
            ParamSpec::new("gains", ParamValue::DoubleArray(vec![0.5]), "gains")
                .double_range(0.0, 1.0, 0.25),
            ParamSpec::new("robot", ParamValue::String("dany".into()), "robot").read_only(),
            ParamSpec::new("use_sim_time", ParamValue::Bool(false), "sim time"),
        ];
        ParamTable::new(
            specs,
            Some(Box::new(|p: &ParamSet| {
                match (p.f64("gait.t1"), p.f64("gait.ts")) {
                    (Some(t1), Some(ts)) if t1 >= ts => Err(format!(
                        "gait.t1 ({t1}) must be shorter than gait.ts ({ts})"
                    )),
                    _ => Ok(()),
                }
            })),
        )
    }

    fn set(t: &mut ParamTable, name: &str, v: ParamValue) -> Result<(), String> {
        t.set_atomically(&[(name.to_string(), Some(v))])
    }

    #[test]
    fn start_applies_overrides_and_reports_unknown() {
        let mut t = table();
        let w = t
            .start(&[
                ("rate_hz".into(), ParamValue::Integer(100)),
                ("robot".into(), ParamValue::String("other".into())),
                ("nope".into(), ParamValue::Bool(true)),
            ])
            .unwrap();
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("nope"));
        assert_eq!(t.get("rate_hz"), Some(&ParamValue::Integer(100)));
        assert_eq!(t.get("robot"), Some(&ParamValue::String("other".into())));
    }

    #[test]
    fn start_refuses_bad_overrides() {
        let e = table()
            .start(&[("rate_hz".into(), ParamValue::Integer(0))])
            .unwrap_err();
        assert!(e.0.contains("outside its range [1, 1000]"), "{e}");
        let e = table()
            .start(&[("gait.ts".into(), ParamValue::Integer(2))])
            .unwrap_err();
        assert!(e.0.contains("write 2.0"), "{e}");
        let e = table()
            .start(&[("gait.t1".into(), ParamValue::Double(3.0))])
            .unwrap_err();
        assert!(e.0.contains("must be shorter"), "{e}");
    }

    #[test]
    fn refusals_keep_old_values_and_say_why() {
        let mut t = table();
        let cases: Vec<(&str, ParamValue, &str)> = vec![
            ("rate_hz", ParamValue::Integer(5000), "outside its range"),
            ("rate_hz", ParamValue::Double(100.0), "of type integer"),
            ("gait.step_mm", ParamValue::Integer(105), "not on its step"),
            ("gains", ParamValue::DoubleArray(vec![0.5, 0.6]), "gains[1]"),
            ("gait.ts", ParamValue::Double(f64::NAN), "NaN"),
            ("robot", ParamValue::String("x".into()), "read-only"),
            ("missing", ParamValue::Bool(true), "not declared"),
            ("gait.t1", ParamValue::Double(2.5), "must be shorter"),
        ];
        for (name, v, want) in cases {
            let before = t.get(name).cloned();
            let e = set(&mut t, name, v).unwrap_err();
            assert!(e.contains(want), "{name}: {e}");
            assert_eq!(t.get(name).cloned(), before);
        }
        let e = t.set_atomically(&[("rate_hz".into(), None)]).unwrap_err();
        assert!(e.contains("cannot be unset"));
    }

    #[test]
    fn accepted_changes() {
        let mut t = table();
        set(&mut t, "rate_hz", ParamValue::Integer(1000)).unwrap();
        set(&mut t, "gait.step_mm", ParamValue::Integer(200)).unwrap();
        set(&mut t, "gait.ts", ParamValue::Double(10.0 + 1e-7)).unwrap(); // tolerance
        set(
            &mut t,
            "gains",
            ParamValue::DoubleArray(vec![0.0, 0.25, 1.0]),
        )
        .unwrap();
        assert_eq!(t.get("rate_hz"), Some(&ParamValue::Integer(1000)));
    }

    #[test]
    fn atomic_vs_each() {
        let mut t = table();
        // Atomically: t1 = 5 is fine only together with ts = 6.
        let both = [
            ("gait.t1".to_string(), Some(ParamValue::Double(5.0))),
            ("gait.ts".to_string(), Some(ParamValue::Double(6.0))),
        ];
        let mut t2 = table();
        let r = t2.set_each(&both);
        assert!(r[0].is_err() && r[1].is_ok());
        t.set_atomically(&both).unwrap();
        assert_eq!(t.get("gait.t1"), Some(&ParamValue::Double(5.0)));
        // One bad one spoils the atomic set.
        let e = t
            .set_atomically(&[
                ("rate_hz".to_string(), Some(ParamValue::Integer(10))),
                ("robot".to_string(), Some(ParamValue::String("x".into()))),
            ])
            .unwrap_err();
        assert!(e.contains("read-only"));
        assert_eq!(t.get("rate_hz"), Some(&ParamValue::Integer(200)));
    }

    #[test]
    fn listing_like_rclcpp() {
        let t = table();
        let (names, spaces) = t.list(&[], 0);
        assert_eq!(names.len(), 7);
        assert_eq!(spaces, vec!["gait".to_string()]);
        let (names, _) = t.list(&[], 1);
        assert_eq!(names, ["gains", "rate_hz", "robot", "use_sim_time"]);
        let (names, _) = t.list(&["gait".to_string()], 0);
        assert_eq!(names, ["gait.step_mm", "gait.t1", "gait.ts"]);
        let (names, _) = t.list(&["gai".to_string()], 0);
        assert!(names.is_empty());
    }
}
