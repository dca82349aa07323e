//! QoS profiles of the node's interface (design.md §5), always given explicitly: ros2-client's
//! defaults (best effort depth 1 for subscriptions, reliable depth 1 for publishers) match
//! neither rclpy's defaults nor the interface table.
//!
//! Reliable writers never block here (`WhenFull::Fail`): RustDDS bounds a reliable writer's
//! unacknowledged samples by its history depth and blocks `publish` when that window is full,
//! which would stall the control loop. A sample refused that way is counted and dropped.

use std::time::Duration;

use ros2_client::qos::{Durability, History, QosProfile, Reliability, WhenFull};

/// Reliable, volatile, keep last `depth`, non-blocking.
pub const fn reliable(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// Best effort, volatile, keep last `depth`.
pub const fn best_effort(depth: usize) -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::BestEffort)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth })
}

/// `joint_trajectory` out: reliable, volatile, keep last 10.
pub const JOINT_TRAJECTORY: QosProfile = reliable(10);
/// `~/state` out: reliable, keep last 10.
pub const STATE: QosProfile = reliable(10);
/// `~/zmp` out: reliable.
pub const ZMP: QosProfile = reliable(10);
/// `/diagnostics` out: reliable (rclpy's default depth 10).
pub const DIAGNOSTICS: QosProfile = reliable(10);
/// `foot_pressure/*` in: best effort, volatile, keep last 5.
pub const FOOT_PRESSURE: QosProfile = best_effort(5);
/// `cmd_vel` in: reliable, volatile, keep last 10.
pub const CMD_VEL: QosProfile = reliable(10);
/// `/clock` in: best effort (matches both best-effort and reliable clock publishers).
pub const CLOCK: QosProfile = best_effort(1);
/// `/tf` out: reliable, volatile, keep last 100 (tf2's TransformListener subscribes so).
pub const TF: QosProfile = reliable(100);
/// `odom` out: reliable, keep last 10.
pub const ODOM: QosProfile = reliable(10);
/// `~/markers` out: reliable, keep last 10.
pub const MARKERS: QosProfile = reliable(10);
/// `joint_states` in: best effort (matches best-effort and reliable publishers), keep last 10.
pub const JOINT_STATES: QosProfile = best_effort(10);
/// `imu` in: best effort (matches best-effort and reliable publishers), keep last 10.
pub const IMU: QosProfile = best_effort(10);
/// `foot_wrench/*` in: best effort, volatile, keep last 5 (as foot_pressure).
pub const FOOT_WRENCH: QosProfile = best_effort(5);

/// `robot_description` out, as robot_state_publisher: reliable, transient local, keep last 1,
/// so that a subscriber that comes later still gets the URDF.
pub const fn latched() -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Parameter services (rclpy: `qos_profile_services_default`, reliable keep last 10).
pub const SERVICES: QosProfile = reliable(10);

/// `/parameter_events` out, as rcl: reliable, volatile, keep last 1000.
pub const PARAMETER_EVENTS: QosProfile = reliable(1000);

/// `/rosout` out, as rcl: reliable, transient local, keep last 1000, lifespan 10 s.
/// ros2-client's own rosout writer has depth 1, so with RustDDS's window rule a burst of log
/// lines loses all but the first while a reliable reader is matched; the node uses this one.
pub const fn rosout() -> QosProfile {
    QosProfile::subscription_default()
        .reliability(Reliability::Reliable {
            when_full: WhenFull::Fail,
        })
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1000 })
        .lifespan(Some(Duration::from_secs(10)))
}
