//! Building the [`RobotModel`] from a URDF: the link tree in parent-first order, the two legs
//! the parameters name (checked to be the 5-DOF chains the closed-form IK solves), their
//! lengths, joint limits, and the sole and force-sensor geometry.

use super::leg::LegGeometry;
use super::model::{Attachment, JointInfo, Leg, Link, ModelError, RobotModel, SoleRect};
use crate::config::Params;
use crate::frames::Side;
use nalgebra::{Rotation3, Vector3};
use std::path::Path;
use std::sync::Arc;

/// Geometric tolerance for the structural checks of the legs [m].
const GEOMETRY_TOL: f64 = 1e-6;
/// Tolerance for the direction checks of joint axes.
const AXIS_TOL: f64 = 1e-6;

impl RobotModel {
    pub fn from_urdf_file(path: &Path, params: &Params) -> Result<RobotModel, ModelError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Io {
            file: file.clone(),
            source,
        })?;
        Self::from_urdf_str(&text, &file, params)
    }

    pub fn from_urdf_str(
        text: &str,
        file: &str,
        params: &Params,
    ) -> Result<RobotModel, ModelError> {
        let urdf = urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse {
            file: file.to_string(),
            reason: e.to_string(),
        })?;
        Builder {
            file,
            urdf: &urdf,
            params,
        }
        .build()
    }
}

struct Builder<'a> {
    file: &'a str,
    urdf: &'a urdf_rs::Robot,
    params: &'a Params,
}

fn v3(v: &urdf_rs::Vec3) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

fn rot(rpy: &urdf_rs::Vec3) -> Rotation3<f64> {
    // URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z.
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

impl Builder<'_> {
    fn tree_err(&self, reason: String) -> ModelError {
        ModelError::Tree {
            file: self.file.to_string(),
            reason,
        }
    }

    fn build(self) -> Result<RobotModel, ModelError> {
        let file = self.file.to_string();
        let p = &self.params.robot;
        // Every link once, every joint connecting known links, one parent per link.
        let mut names: Vec<&str> = Vec::new();
        for l in &self.urdf.links {
            if names.contains(&l.name.as_str()) {
                return Err(self.tree_err(format!("link {:?} is defined twice", l.name)));
            }
            names.push(&l.name);
        }
        let mut parent_joint: Vec<Option<usize>> = vec![None; names.len()];
        for (ji, j) in self.urdf.joints.iter().enumerate() {
            let Some(c) = names.iter().position(|n| *n == j.child.link) else {
                return Err(self.tree_err(format!(
                    "joint {:?} has an unknown child link {:?}",
                    j.name, j.child.link
                )));
            };
            if !names.contains(&j.parent.link.as_str()) {
                return Err(self.tree_err(format!(
                    "joint {:?} has an unknown parent link {:?}",
                    j.name, j.parent.link
                )));
            }
            if parent_joint[c].is_some() {
                return Err(self.tree_err(format!("link {:?} has two parent joints", j.child.link)));
            }
            parent_joint[c] = Some(ji);
        }
        let roots: Vec<usize> = (0..names.len())
            .filter(|&i| parent_joint[i].is_none())
            .collect();
        if roots.len() != 1 {
            return Err(self.tree_err(format!("expected one root link, found {}", roots.len())));
        }
        let root = roots[0];
        if names[root] != p.base_link {
            if !names.contains(&p.base_link.as_str()) {
                return Err(ModelError::MissingLink {
                    file,
                    link: p.base_link.clone(),
                    role: "robot.base_link",
                });
            }
            return Err(ModelError::Root {
                file,
                expected: p.base_link.clone(),
                found: names[root].to_string(),
            });
        }

        // The driven joints: both legs, in parameter order.
        let mut driven: Vec<&urdf_rs::Joint> = Vec::with_capacity(10);
        for name in p.left_leg_joints.iter().chain(&p.right_leg_joints) {
            let Some(j) = self.urdf.joints.iter().find(|j| &j.name == name) else {
                return Err(ModelError::MissingJoint {
                    file,
                    joint: name.clone(),
                    role: "leg joint",
                });
            };
            if driven.iter().any(|d| d.name == j.name) {
                return Err(ModelError::Joint {
                    file,
                    joint: name.clone(),
                    reason: "listed twice in the leg joints".into(),
                });
            }
            self.check_joint(j)?;
            driven.push(j);
        }

        // Links in breadth-first order from the root.
        let mut order: Vec<usize> = vec![root];
        let mut i = 0;
        while i < order.len() {
            let parent_name = names[order[i]];
            for (c, pj) in parent_joint.iter().enumerate() {
                if let Some(ji) = pj {
                    if self.urdf.joints[*ji].parent.link == parent_name {
                        order.push(c);
                    }
                }
            }
            i += 1;
        }
        if order.len() != names.len() {
            return Err(self.tree_err("the links do not form one tree".into()));
        }
        let index_of = |urdf_index: usize| order.iter().position(|&o| o == urdf_index);
        let mut links = Vec::with_capacity(order.len());
        for &ui in &order {
            let l = &self.urdf.links[ui];
            let (parent, origin_xyz, origin_rot, attachment) = match parent_joint[ui] {
                None => (
                    None,
                    Vector3::zeros(),
                    Rotation3::identity(),
                    Attachment::Fixed,
                ),
                Some(ji) => {
                    let j = &self.urdf.joints[ji];
                    let parent = names
                        .iter()
                        .position(|n| *n == j.parent.link)
                        .and_then(index_of);
                    let attachment = match driven.iter().position(|d| d.name == j.name) {
                        Some(k) => {
                            let axis = v3(&j.axis.xyz);
                            let n = axis.norm();
                            if !(n > 0.0 && n.is_finite()) {
                                return Err(ModelError::Joint {
                                    file,
                                    joint: j.name.clone(),
                                    reason: "its axis is zero".into(),
                                });
                            }
                            Attachment::Revolute {
                                joint: k,
                                axis: axis / n,
                            }
                        }
                        None => Attachment::Fixed,
                    };
                    (parent, v3(&j.origin.xyz), rot(&j.origin.rpy), attachment)
                }
            };
            let mass = l.inertial.mass.value;
            if !(mass.is_finite() && mass >= 0.0) {
                return Err(ModelError::Link {
                    file,
                    link: l.name.clone(),
                    reason: format!("mass {mass} is not a non-negative number"),
                });
            }
            // The inertial origin's rotation does not move the centre of mass.
            links.push(Link {
                name: Arc::from(l.name.as_str()),
                parent,
                origin_xyz,
                origin_rot,
                attachment,
                mass,
                com: v3(&l.inertial.origin.xyz),
            });
        }
        let total_mass: f64 = links.iter().map(|l| l.mass).sum();
        if total_mass <= 0.0 {
            return Err(self.tree_err("the robot has no mass".into()));
        }

        let joints: Vec<JointInfo> = driven
            .iter()
            .map(|j| {
                let link = names
                    .iter()
                    .position(|n| *n == j.child.link)
                    .and_then(index_of)
                    .unwrap_or(0);
                JointInfo {
                    name: Arc::from(j.name.as_str()),
                    lower: j.limit.lower,
                    upper: j.limit.upper,
                    velocity: j.limit.velocity,
                    effort: j.limit.effort,
                    link,
                }
            })
            .collect();

        let mut model = RobotModel {
            name: self.urdf.name.clone(),
            source: file.clone(),
            links,
            joints,
            legs: [placeholder_leg(Side::Left), placeholder_leg(Side::Right)],
            total_mass,
        };
        for side in Side::BOTH {
            let leg = self.build_leg(&model, side)?;
            model.legs[side.index()] = leg;
        }
        Ok(model)
    }

    fn check_joint(&self, j: &urdf_rs::Joint) -> Result<(), ModelError> {
        let err = |reason: String| ModelError::Joint {
            file: self.file.to_string(),
            joint: j.name.clone(),
            reason,
        };
        if j.joint_type != urdf_rs::JointType::Revolute {
            return Err(err(format!("it is {:?}", j.joint_type).to_lowercase()));
        }
        let l = &j.limit;
        if !(l.lower.is_finite() && l.upper.is_finite() && l.lower < l.upper) {
            return Err(err(format!(
                "position limits [{}, {}] are not a finite, non-empty range",
                l.lower, l.upper
            )));
        }
        if !(l.velocity.is_finite() && l.velocity > 0.0) {
            return Err(err(format!(
                "velocity limit {} is not positive",
                l.velocity
            )));
        }
        Ok(())
    }

    /// Checks the leg's structure against what the analytic IK assumes and extracts its lengths.
    fn build_leg(&self, model: &RobotModel, side: Side) -> Result<Leg, ModelError> {
        let p = self.params;
        let (sole_name, sensor_names) = match side {
            Side::Left => (&p.robot.left_sole_frame, &p.sensors.left_frames),
            Side::Right => (&p.robot.right_sole_frame, &p.sensors.right_frames),
        };
        let leg_err = |reason: String| ModelError::Leg {
            file: self.file.to_string(),
            leg: side,
            reason,
        };
        let Some(sole_link) = model.link_index(sole_name) else {
            return Err(ModelError::MissingLink {
                file: self.file.to_string(),
                link: sole_name.clone(),
                role: "sole frame",
            });
        };
        let joints: [usize; 5] = std::array::from_fn(|k| side.index() * 5 + k);
        // Zero-pose frames of every link, in the base frame.
        let frames = zero_pose(model);
        // The chain from the sole up to the base: its driven joints must be exactly this leg's,
        // in order pelvis to foot.
        let mut chain = Vec::new();
        let mut at = Some(sole_link);
        while let Some(li) = at {
            if let Attachment::Revolute { joint, .. } = model.links[li].attachment {
                chain.push(joint);
            }
            at = model.links[li].parent;
        }
        chain.reverse();
        if chain != joints {
            let names: Vec<&str> = chain.iter().map(|&j| &*model.joints[j].name).collect();
            return Err(leg_err(format!(
                "the driven joints between {} and {} are {:?}; expected the 5 leg joints in order",
                p.robot.base_link, sole_name, names
            )));
        }
        let joint_point = |k: usize| frames[model.joints[joints[k]].link].0;
        let joint_axis = |k: usize| {
            let li = model.joints[joints[k]].link;
            match model.links[li].attachment {
                Attachment::Revolute { axis, .. } => frames[li].1 * axis,
                Attachment::Fixed => Vector3::zeros(),
            }
        };
        const ROLES: [&str; 5] = ["hip roll", "hip pitch", "knee", "ankle pitch", "ankle roll"];
        let expected = [
            Vector3::x(),
            Vector3::y(),
            Vector3::y(),
            Vector3::y(),
            Vector3::x(),
        ];
        let mut signs = [0.0; 5];
        for k in 0..5 {
            let a = joint_axis(k);
            let d = a.dot(&expected[k]);
            if (d.abs() - 1.0).abs() > AXIS_TOL {
                return Err(leg_err(format!(
                    "{} joint {:?} must turn about the base's {} axis in the zero pose, its axis is ({:.4}, {:.4}, {:.4})",
                    ROLES[k],
                    &*model.joints[joints[k]].name,
                    if k == 0 || k == 4 { "x" } else { "y" },
                    a.x, a.y, a.z
                )));
            }
            signs[k] = d.signum();
        }
        let hip = joint_point(0);
        let same_point = |a: usize, b: usize, what: &str| -> Result<(), ModelError> {
            let d = (joint_point(a) - joint_point(b)).norm();
            if d > GEOMETRY_TOL {
                return Err(leg_err(format!(
                    "the {} and {} axes must meet in one point ({what}); they are {d:.6} m apart",
                    ROLES[a], ROLES[b]
                )));
            }
            Ok(())
        };
        same_point(0, 1, "the hip")?;
        same_point(3, 4, "the ankle")?;
        let below = |from: Vector3<f64>, to: Vector3<f64>, what: &str| -> Result<f64, ModelError> {
            let d = to - from;
            if d.x.abs() > GEOMETRY_TOL || d.y.abs() > GEOMETRY_TOL || d.z >= -GEOMETRY_TOL {
                return Err(leg_err(format!(
                    "{what} must lie straight below in the zero pose; offset ({:.6}, {:.6}, {:.6})",
                    d.x, d.y, d.z
                )));
            }
            Ok(-d.z)
        };
        let thigh = below(hip, joint_point(2), "the knee (from the hip)")?;
        let shank = below(joint_point(2), joint_point(3), "the ankle (from the knee)")?;
        let (sole_pos, sole_rot) = frames[sole_link];
        let ankle_height = below(joint_point(3), sole_pos, "the sole frame (from the ankle)")?;
        if (sole_rot.matrix() - nalgebra::Matrix3::identity()).norm() > AXIS_TOL {
            return Err(leg_err(format!(
                "the sole frame {sole_name:?} must be parallel to {} in the zero pose",
                p.robot.base_link
            )));
        }
        let sole = self.sole_rect(model, &frames, sole_link, side)?;
        let mut sensors = Vec::with_capacity(sensor_names.len());
        for s in sensor_names {
            let Some(si) = model.link_index(s) else {
                return Err(ModelError::MissingLink {
                    file: self.file.to_string(),
                    link: s.clone(),
                    role: "force sensor frame",
                });
            };
            if moving_ancestor(model, si) != moving_ancestor(model, sole_link) {
                return Err(leg_err(format!(
                    "sensor frame {s:?} is not rigidly attached to the sole frame {sole_name:?}"
                )));
            }
            let rel = sole_rot.inverse() * (frames[si].0 - sole_pos);
            sensors.push(crate::frames::Point3::from_coords(rel));
        }
        Ok(Leg {
            side,
            joints,
            geometry: LegGeometry {
                hip,
                thigh,
                shank,
                ankle_height,
                signs,
            },
            sole_link,
            sole,
            sensors,
        })
    }

    /// The sole rectangle: the collision box of the link the sole frame is fixed to, whose
    /// bottom face must lie in the sole plane.
    fn sole_rect(
        &self,
        model: &RobotModel,
        frames: &[(Vector3<f64>, Rotation3<f64>)],
        sole_link: usize,
        side: Side,
    ) -> Result<SoleRect, ModelError> {
        let foot = moving_ancestor(model, sole_link);
        let (sole_pos, _) = frames[sole_link];
        let foot_name = &*model.links[foot].name;
        let mut rigid: Vec<usize> = (0..model.links.len())
            .filter(|&i| moving_ancestor(model, i) == foot)
            .collect();
        rigid.sort_unstable();
        for li in rigid {
            let Some(ul) = self
                .urdf
                .links
                .iter()
                .find(|l| *l.name == *model.links[li].name)
            else {
                continue;
            };
            for c in &ul.collision {
                if let urdf_rs::Geometry::Box { size } = &c.geometry {
                    let r = rot(&c.origin.rpy);
                    if (r.matrix() - nalgebra::Matrix3::identity()).norm() > AXIS_TOL {
                        continue;
                    }
                    let (lp, lr) = frames[li];
                    let centre = lp + lr * v3(&c.origin.xyz) - sole_pos;
                    let half = Vector3::new(size[0], size[1], size[2]) * 0.5;
                    if (centre.z - half.z).abs() > 1e-3 {
                        continue;
                    }
                    return Ok(SoleRect {
                        min_x: centre.x - half.x,
                        max_x: centre.x + half.x,
                        min_y: centre.y - half.y,
                        max_y: centre.y + half.y,
                    });
                }
            }
        }
        Err(ModelError::Link {
            file: self.file.to_string(),
            link: foot_name.to_string(),
            reason: format!(
                "no axis-aligned collision box whose bottom face is the {side} sole plane: the support polygon cannot be known"
            ),
        })
    }
}

fn placeholder_leg(side: Side) -> Leg {
    Leg {
        side,
        joints: [0; 5],
        geometry: LegGeometry {
            hip: Vector3::zeros(),
            thigh: 0.0,
            shank: 0.0,
            ankle_height: 0.0,
            signs: [1.0; 5],
        },
        sole_link: 0,
        sole: SoleRect {
            min_x: 0.0,
            max_x: 0.0,
            min_y: 0.0,
            max_y: 0.0,
        },
        sensors: Vec::new(),
    }
}

/// The nearest link at or above `li` that a driven joint moves (the root if none).
fn moving_ancestor(model: &RobotModel, li: usize) -> usize {
    let mut at = li;
    loop {
        match (model.links[at].attachment, model.links[at].parent) {
            (Attachment::Revolute { .. }, _) | (_, None) => return at,
            (Attachment::Fixed, Some(p)) => at = p,
        }
    }
}

/// Every link's frame in the base frame with all joints at zero.
fn zero_pose(model: &RobotModel) -> Vec<(Vector3<f64>, Rotation3<f64>)> {
    let mut out: Vec<(Vector3<f64>, Rotation3<f64>)> = Vec::with_capacity(model.links.len());
    for l in &model.links {
        let (pp, pr) = match l.parent {
            Some(p) => out[p],
            None => (Vector3::zeros(), Rotation3::identity()),
        };
        out.push((pp + pr * l.origin_xyz, pr * l.origin_rot));
    }
    out
}
