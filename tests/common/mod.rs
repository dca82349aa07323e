//! Helpers shared by the integration tests. Deliberately independent of pta_core's robot model:
//! the forward kinematics here is written from the URDF text with urdf-rs and nalgebra only,
//! so it checks the crate's kinematics rather than repeating them.
#![allow(dead_code)]

pub mod cdr;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// The bundled URDF's text (a path relative to this file: the node crate's tests and
/// pta_core's property tests both include this module).
pub const URDF_TEXT: &str = include_str!("../../urdf/dany_walker.urdf");

/// A URDF read independently of the crate.
pub struct Urdf {
    pub robot: urdf_rs::Robot,
}

impl Urdf {
    pub fn bundled() -> Urdf {
        Urdf {
            robot: urdf_rs::read_from_string(URDF_TEXT).expect("bundled URDF parses"),
        }
    }

    pub fn joint(&self, name: &str) -> &urdf_rs::Joint {
        self.robot
            .joints
            .iter()
            .find(|j| j.name == name)
            .unwrap_or_else(|| panic!("joint {name}"))
    }

    fn parent_joint(&self, link: &str) -> Option<&urdf_rs::Joint> {
        self.robot.joints.iter().find(|j| j.child.link == link)
    }

    /// Pose of `link` in odom for a base pose (upright, translated) and joint values by name.
    pub fn pose(&self, base: Vector3<f64>, q: &HashMap<String, f64>, link: &str) -> Isometry3<f64> {
        let mut chain = Vec::new();
        let mut at = link.to_string();
        while let Some(j) = self.parent_joint(&at) {
            chain.push(j);
            at = j.parent.link.clone();
        }
        let mut x = Isometry3::from_parts(Translation3::from(base), UnitQuaternion::identity());
        for j in chain.iter().rev() {
            let o = &j.origin;
            let origin = Isometry3::from_parts(
                Translation3::new(o.xyz[0], o.xyz[1], o.xyz[2]),
                UnitQuaternion::from_euler_angles(o.rpy[0], o.rpy[1], o.rpy[2]),
            );
            x *= origin;
            if j.joint_type == urdf_rs::JointType::Revolute {
                let v = q.get(&j.name).copied().unwrap_or(0.0);
                let axis = nalgebra::Unit::new_normalize(Vector3::new(
                    j.axis.xyz[0],
                    j.axis.xyz[1],
                    j.axis.xyz[2],
                ));
                x *= UnitQuaternion::from_axis_angle(&axis, v);
            }
        }
        x
    }

    /// Whole-robot centre of mass in odom.
    pub fn centre_of_mass(&self, base: Vector3<f64>, q: &HashMap<String, f64>) -> Vector3<f64> {
        let mut s = Vector3::zeros();
        let mut m = 0.0;
        for l in &self.robot.links {
            let mass = l.inertial.mass.value;
            let c = l.inertial.origin.xyz;
            let p = self.pose(base, q, &l.name) * nalgebra::Point3::new(c[0], c[1], c[2]);
            s += p.coords * mass;
            m += mass;
        }
        s / m
    }

    pub fn total_mass(&self) -> f64 {
        self.robot.links.iter().map(|l| l.inertial.mass.value).sum()
    }
}
