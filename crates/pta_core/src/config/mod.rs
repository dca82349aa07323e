//! The walker's configuration: typed, nested, validated, with no ROS in it.
//!
//! Every setting has one entry in [`DESCRIPTORS`]: its key (the dotted path of the nested
//! struct, e.g. `gait.step_length`), type, range and description. Whatever reads settings from
//! outside (the node's parameter table, a parameter file, a live parameter service) goes through
//! [`Params::set`], so a value is checked the same way wherever it comes from. Checks that need
//! the robot model (reachability, joint limits over a whole step) are
//! [`crate::check_params`]'s, on top of [`Params::validate`].

mod checks;
mod table;
mod types;
mod value;

pub use table::{descriptor, DESCRIPTORS};
pub use types::{
    CommandParams, ContactParams, ControlParams, FallParams, FeedbackParams, GaitParams, Generator,
    MarkerParams, OdometryParams, Params, PushParams, RobotParams, SensorParams, ServoParams,
};
pub use value::{ConfigError, Descriptor, Value, ValueKind};

/// Most force sensors one sole may have (fixed-size buffers keep the tick allocation-free).
pub const MAX_SENSORS: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_refuses_out_of_range_and_keeps_old_value() {
        let mut p = crate::testing::bundled_params().expect("bundled");
        let before = p.clone();
        let e = p
            .set("gait.single_support_duration", &Value::Double(0.01))
            .unwrap_err();
        assert!(e.reason.contains("below the minimum"), "{e}");
        let e = p
            .set("control.rate_hz", &Value::String("fast".into()))
            .unwrap_err();
        assert!(e.reason.contains("expected a double"), "{e}");
        let e = p
            .set("gait.hip_height", &Value::Double(f64::NAN))
            .unwrap_err();
        assert!(e.reason.contains("finite"), "{e}");
        assert!(p.set("no.such", &Value::Bool(true)).is_err());
        assert_eq!(p, before);
        let e = p
            .set("gait.single_support_duration", &Value::Integer(3))
            .unwrap_err();
        assert!(e.reason.contains("write 3.0 for a double"), "{e}");
    }

    #[test]
    fn cross_checks() {
        let mut p = crate::testing::bundled_params().expect("bundled");
        p.contact.release_force = p.contact.touchdown_force;
        assert_eq!(p.validate().unwrap_err().key, "contact.release_force");
        let mut p = crate::testing::bundled_params().expect("bundled");
        p.robot.left_leg_joints.pop();
        assert_eq!(p.validate().unwrap_err().key, "robot.left_leg_joints");
    }
}
