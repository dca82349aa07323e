//! Static joint torques: what each driven joint must deliver to hold the robot's pose against
//! gravity, given how the ground carries it. A position servo of finite stiffness k sags by
//! tau / k under that load; commanding q + tau / k puts the joint where the plan wants it.
//!
//! For a joint j with the links distal to it S_j (its child subtree, which holds the foot of
//! its leg), the moment balance of S_j about the joint axis a_j at p_j gives the motor torque
//!
//! tau_j = -a_j . ( sum over i in S_j of (c_i - p_j) x m_i g  +  (r - p_j) x R )
//!
//! with g = (0, 0, -9.81), c_i the links' centres of mass, and R = (0, 0, F) the vertical ground
//! reaction on that leg's sole at r: the sole's planned share of the weight (a swing foot
//! none, a stance foot all; in double support the plan moves it over, see
//! [`crate::gait::trajectory::Phase::load_at`]) at the CoM's projection kept within the sole.
//! Double support is statically indeterminate; the planned shares make the compensation
//! continuous in value and rate through it.

use super::kinematics::Kinematics;
use super::model::RobotModel;
use super::DRIVEN_JOINTS;
use crate::frames::GRAVITY;
use nalgebra::Vector3;

/// Precomputed link sets of the driven joints.
#[derive(Clone, Debug)]
pub struct Statics {
    /// For each driven joint, the massive links of its child subtree.
    distal: Vec<Vec<usize>>,
    /// For each driven joint, the leg (0 left, 1 right) it belongs to.
    leg: [usize; DRIVEN_JOINTS],
}

impl Statics {
    pub fn new(model: &RobotModel) -> Statics {
        let n = model.links.len();
        let distal = model
            .joints
            .iter()
            .map(|j| {
                // Links whose chain to the root passes through the joint's child link.
                (0..n)
                    .filter(|&i| model.links[i].mass > 0.0)
                    .filter(|&i| {
                        let mut at = Some(i);
                        while let Some(k) = at {
                            if k == j.link {
                                return true;
                            }
                            at = model.links[k].parent;
                        }
                        false
                    })
                    .collect()
            })
            .collect();
        let mut leg = [0; DRIVEN_JOINTS];
        for l in &model.legs {
            for &j in &l.joints {
                leg[j] = l.side.index();
            }
        }
        Statics { distal, leg }
    }

    /// Motor torques for the pose in `kin` (positions of every massive link and joint, from
    /// [`Kinematics::update`]), with the soles at `soles` (odom) carrying the shares `load`
    /// (left, right; summing to 1) of the weight.
    pub fn torques(
        &self,
        model: &RobotModel,
        kin: &Kinematics,
        soles: &[Vector3<f64>; 2],
        load: [f64; 2],
        out: &mut [f64; DRIVEN_JOINTS],
    ) {
        let com = kin.centre_of_mass(model);
        let weight = model.total_mass * GRAVITY;
        // Vertical reaction and its point, per sole.
        // Each sole's share of the weight, at the CoM's projection kept within that sole.
        let reaction: [(f64, Vector3<f64>); 2] = std::array::from_fn(|i| {
            let rect = &model.legs[i].sole;
            let f = soles[i];
            let p = Vector3::new(
                com.x.clamp(f.x + rect.min_x, f.x + rect.max_x),
                com.y.clamp(f.y + rect.min_y, f.y + rect.max_y),
                f.z,
            );
            (load[i] * weight, p)
        });
        for (j, info) in model.joints.iter().enumerate() {
            let f = &kin.frames[info.link];
            let p = f.p;
            let axis = match model.links[info.link].attachment {
                super::model::Attachment::Revolute { axis, .. } => f.r * axis,
                super::model::Attachment::Fixed => Vector3::zeros(),
            };
            let mut m = Vector3::zeros();
            for &i in &self.distal[j] {
                let g = Vector3::new(0.0, 0.0, -model.links[i].mass * GRAVITY);
                m += (kin.frames[i].com - p).cross(&g);
            }
            let (fz, at) = reaction[self.leg[j]];
            m += (at - p).cross(&Vector3::new(0.0, 0.0, fz));
            out[j] = -axis.dot(&m);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Motion;

    fn setup() -> (RobotModel, Kinematics, Statics) {
        let p = crate::testing::bundled_params().expect("params");
        let m = crate::testing::bundled_model(&p).expect("model");
        let k = Kinematics::for_dynamics(&m);
        let s = Statics::new(&m);
        (m, k, s)
    }

    #[test]
    fn a_swing_leg_hanging_straight_needs_no_torque_and_a_bent_one_does() {
        let (m, mut k, s) = setup();
        let q = [0.0; 10];
        k.update_positions(&m, Vector3::new(0.0, 0.0, 0.25), &q);
        let soles = [
            Vector3::new(0.0, 0.056, 0.0),
            Vector3::new(0.0, -0.056, 0.0),
        ];
        let mut tau = [0.0; 10];
        s.torques(&m, &k, &soles, [1.0, 0.0], &mut tau);
        for (j, t) in tau.iter().enumerate().skip(5) {
            assert!(t.abs() < 1e-12, "right joint {j}: {t}");
        }
        // Hip pitch of the swinging right leg, leg swung forward by 0.5 rad: gravity pulls it
        // back, the motor must push it forward (negative pitch): the torque is m g d < 0.
        let mut q = [0.0; 10];
        q[6] = -0.5;
        k.update_positions(&m, Vector3::new(0.0, 0.0, 0.25), &q);
        s.torques(&m, &k, &soles, [1.0, 0.0], &mut tau);
        // Distal mass 0.3 + 0.3 + 0.002 + 0.2 kg; each at its distance below the hip.
        let leg = &m.legs[1];
        let dist = |link: &str| {
            let i = m.link_index(link).expect("link");
            (k.frames[i].com - k.frames[m.joints[leg.joints[1]].link].p).x
        };
        let expected = -GRAVITY
            * (0.3 * dist("r_thigh")
                + 0.3 * dist("r_shank")
                + 0.002 * dist("r_ankle_link")
                + 0.2 * dist("r_foot"));
        assert!(
            (tau[6] - expected).abs() < 1e-12,
            "{} vs {expected}",
            tau[6]
        );
        assert!(tau[6] < 0.0);
    }

    #[test]
    fn the_stance_ankle_carries_the_body_and_torques_balance() {
        let (m, mut k, s) = setup();
        // A pose with the CoM ahead of the stance ankle: the stance ankle pitch must hold the
        // body from tipping forward, and the total about the sole's y axis balances.
        let base = Motion {
            p: crate::frames::Point3::new(0.02, 0.05, 0.2),
            ..Motion::default()
        };
        let soles = [
            Motion {
                p: crate::frames::Point3::new(0.0, 0.056, 0.0),
                ..Motion::default()
            },
            Motion {
                p: crate::frames::Point3::new(0.0, -0.056, 0.03),
                ..Motion::default()
            },
        ];
        let j = m.solve_legs(&base, &soles).expect("pose");
        k.update_positions(&m, base.p.coords, &j.q);
        let mut tau = [0.0; 10];
        let sole_pos = [soles[0].p.coords, soles[1].p.coords];
        s.torques(&m, &k, &sole_pos, [1.0, 0.0], &mut tau);
        // Whole-robot equilibrium (the reaction at the CoM's projection balances gravity), so
        // the motor torque computed from the foot's side must equal the gravity moment of
        // everything on the pelvis side of the ankle pitch axis: a different sum.
        let ankle_link = m.joints[m.legs[0].joints[3]].link;
        let ankle = k.frames[ankle_link].p;
        let axis = k.frames[ankle_link].r * Vector3::y();
        let foot_side = ["l_foot", "l_ankle_link", "l_sole"];
        let mut proximal = Vector3::zeros();
        for (i, l) in m.links.iter().enumerate() {
            if l.mass == 0.0 || foot_side.contains(&&*l.name) {
                continue;
            }
            proximal += (k.frames[i].com - ankle).cross(&Vector3::new(0.0, 0.0, -l.mass * GRAVITY));
        }
        let expected = axis.dot(&proximal);
        assert!((tau[3] - expected).abs() < 1e-9, "{} vs {expected}", tau[3]);
        assert!(tau[3].abs() > 0.1, "the ankle carries {}", tau[3]);
    }
}
