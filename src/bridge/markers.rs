//! `~/markers`: what the walker does, as a visualization_msgs/MarkerArray in the odometry
//! frame, for RViz and Foxglove. No DDS; built from the walker's status, its planned phases
//! and the latest sole forces.
//!
//! | ns | type | what |
//! |---|---|---|
//! | `support_polygon` | LINE_STRIP (closed) | the stance sole's rectangle in single support, the hull of both in double support |
//! | `zmp_model`, `zmp_measured` | SPHERE | the model ZMP and the measured one (the CoP of all loaded sensors); DELETE when there is none |
//! | `cop` | SPHERE, id 0 left / 1 right | each sole's centre of pressure; DELETE when the sole is unloaded |
//! | `sensors` | SPHERE_LIST, id 0 left / 1 right | each sole's loaded sensors (force >= sensors.min_force) |
//! | `footsteps` | CUBE, ids 0.. | the footholds of the planned phases (each sole where a phase leaves it), unused ids DELETE |
//! | `hip_path` | LINE_STRIP, id 0 planned / 1 walked | the hip target over the planned phases, and where it went |

use crate::msgs::{
    ColorRGBA, Duration as RosDuration, Header, Marker, MarkerArray, Point, Pose, Time, Vector3,
};
use pta_core::{CopAccumulator, Point2, Polygon, RobotModel, Side, Status, Support, Timeline};

/// Most footstep markers: two soles for each phase the walker plans at once (at most four).
pub const MAX_FOOTSTEPS: usize = 8;
/// Points of the walked hip path kept (the newest).
pub const HIP_HISTORY: usize = 600;
/// Samples of the planned hip path per planned phase.
const HIP_SAMPLES_PER_PHASE: usize = 12;

/// The sole forces the markers show: the newest accepted reading per sole.
#[derive(Clone, Copy, Debug, Default)]
pub struct SoleForces {
    pub forces: [[f64; pta_core::MAX_SENSORS]; 2],
    pub n: [usize; 2],
}

impl SoleForces {
    pub fn set(&mut self, side: Side, forces: &[f64]) {
        let i = side.index();
        let n = forces.len().min(pta_core::MAX_SENSORS);
        self.forces[i] = [0.0; pta_core::MAX_SENSORS];
        self.forces[i][..n].copy_from_slice(&forces[..n]);
        self.n[i] = n;
    }

    pub fn get(&self, side: Side) -> &[f64] {
        let i = side.index();
        &self.forces[i][..self.n[i]]
    }
}

const fn rgba(r: f32, g: f32, b: f32, a: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a }
}

const SUPPORT: ColorRGBA = rgba(0.1, 0.7, 0.2, 1.0);
const ZMP_MODEL: ColorRGBA = rgba(0.1, 0.3, 1.0, 1.0);
const ZMP_MEASURED: ColorRGBA = rgba(0.0, 0.0, 0.0, 1.0);
const COP: ColorRGBA = rgba(1.0, 0.5, 0.0, 1.0);
const SENSOR: ColorRGBA = rgba(0.9, 0.1, 0.1, 1.0);
const FOOT: [ColorRGBA; 2] = [rgba(0.2, 0.4, 0.9, 0.35), rgba(0.9, 0.2, 0.2, 0.35)];
const HIP_PLANNED: ColorRGBA = rgba(0.6, 0.2, 0.8, 1.0);
const HIP_WALKED: ColorRGBA = rgba(0.4, 0.4, 0.4, 1.0);

fn point(x: f64, y: f64, z: f64) -> Point {
    Point { x, y, z }
}

/// Builds the marker arrays; keeps the walked hip path between them.
#[derive(Debug, Default)]
pub struct MarkerBuilder {
    hip_walked: std::collections::VecDeque<Point>,
}

impl MarkerBuilder {
    /// Forgets the walked path (the walker restarted).
    pub fn reset(&mut self) {
        self.hip_walked.clear();
    }

    /// The array for this tick, in `frame`, stamped `now`.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        &mut self,
        now: Time,
        frame: &str,
        model: &RobotModel,
        status: &Status,
        timeline: &Timeline,
        forces: &SoleForces,
        min_force: f64,
    ) -> MarkerArray {
        let header = Header {
            stamp: now,
            frame_id: frame.to_string(),
        };
        let base = |ns: &str, id: i32, kind: i32, color: ColorRGBA, scale: f64| Marker {
            header: header.clone(),
            ns: ns.to_string(),
            id,
            kind,
            action: Marker::ADD,
            pose: Pose::default(),
            scale: Vector3 {
                x: scale,
                y: scale,
                z: scale,
            },
            color,
            lifetime: RosDuration::default(),
            ..Marker::default()
        };
        let sphere = |ns: &str, id: i32, at: Option<Point>, color: ColorRGBA, size: f64| {
            let mut m = base(ns, id, Marker::SPHERE, color, size);
            match at {
                Some(p) => m.pose.position = p,
                None => m.action = Marker::DELETE,
            }
            m
        };
        let feet = &status.targets.feet;
        let ground = match status.support {
            Support::Single(side) => feet[side.index()].p.z(),
            Support::Both => 0.5 * (feet[0].p.z() + feet[1].p.z()),
        };
        let mut out = Vec::with_capacity(12 + MAX_FOOTSTEPS);

        // support polygon
        let sole_poly = |i: usize| Polygon::sole(&model.legs[i].sole, feet[i].p.xy());
        let poly = match status.support {
            Support::Single(side) => sole_poly(side.index()),
            Support::Both => Polygon::hull_of(&sole_poly(0), &sole_poly(1)),
        };
        let mut m = base("support_polygon", 0, Marker::LINE_STRIP, SUPPORT, 0.003);
        m.points = poly
            .vertices()
            .map(|v| point(v.x(), v.y(), ground + 0.001))
            .collect();
        if let Some(first) = m.points.first().copied() {
            m.points.push(first);
        }
        out.push(m);

        // ZMPs
        let at = |z: Option<Point2<pta_core::Odom>>| z.map(|p| point(p.x(), p.y(), ground));
        out.push(sphere(
            "zmp_model",
            0,
            at(status.zmp_model),
            ZMP_MODEL,
            0.012,
        ));
        out.push(sphere(
            "zmp_measured",
            0,
            at(status.zmp_measured),
            ZMP_MEASURED,
            0.012,
        ));

        // each sole's CoP and loaded sensors
        for side in Side::BOTH {
            let i = side.index();
            let leg = &model.legs[i];
            let (fx, fy, fz) = (feet[i].p.x(), feet[i].p.y(), feet[i].p.z());
            let mut acc = CopAccumulator::default();
            let mut loaded = base("sensors", i as i32, Marker::SPHERE_LIST, SENSOR, 0.008);
            for (s, &f) in leg.sensors.iter().zip(forces.get(side)) {
                acc.add(Point2::new(fx + s.x(), fy + s.y()), f, min_force);
                if f >= min_force && f > 0.0 {
                    loaded
                        .points
                        .push(point(fx + s.x(), fy + s.y(), fz + 0.002));
                }
            }
            let cop = acc.cop().map(|c| point(c.at.x(), c.at.y(), fz + 0.003));
            out.push(sphere("cop", i as i32, cop, COP, 0.009));
            out.push(loaded);
        }

        // planned footholds: where each planned phase leaves each sole (duplicates dropped)
        let mut steps: Vec<(usize, [f64; 3])> = Vec::with_capacity(MAX_FOOTSTEPS);
        for k in 0..timeline.len() {
            let ph = &timeline.get(k).phase;
            for (i, traj) in ph.feet.iter().enumerate() {
                let e = traj.end().p;
                let p = [e.x(), e.y(), e.z()];
                let seen = steps.iter().any(|(j, q)| {
                    *j == i && (q[0] - p[0]).abs() < 1e-6 && (q[1] - p[1]).abs() < 1e-6
                });
                if !seen && steps.len() < MAX_FOOTSTEPS {
                    steps.push((i, p));
                }
            }
        }
        for id in 0..MAX_FOOTSTEPS {
            let mut m = base("footsteps", id as i32, Marker::CUBE, FOOT[0], 1.0);
            match steps.get(id) {
                Some(&(i, p)) => {
                    let rect = &model.legs[i].sole;
                    let (cx, cy) = rect.centre();
                    m.color = FOOT[i];
                    m.pose.position = point(p[0] + cx, p[1] + cy, p[2] + 0.001);
                    m.scale = Vector3 {
                        x: 2.0 * rect.half_length(),
                        y: 2.0 * rect.half_width(),
                        z: 0.002,
                    };
                }
                None => m.action = Marker::DELETE,
            }
            out.push(m);
        }

        // hip path: planned over the timeline, and walked
        let mut planned = base("hip_path", 0, Marker::LINE_STRIP, HIP_PLANNED, 0.002);
        for k in 0..timeline.len() {
            let s = timeline.get(k);
            for j in 0..=HIP_SAMPLES_PER_PHASE {
                let tau = s.phase.duration * j as f64 / HIP_SAMPLES_PER_PHASE as f64;
                let h = s.phase.hip.eval(tau).p;
                planned.points.push(point(h.x(), h.y(), h.z()));
            }
        }
        out.push(planned);
        let hip = status.targets.hip.p;
        if self.hip_walked.len() == HIP_HISTORY {
            self.hip_walked.pop_front();
        }
        self.hip_walked.push_back(point(hip.x(), hip.y(), hip.z()));
        let mut walked = base("hip_path", 1, Marker::LINE_STRIP, HIP_WALKED, 0.002);
        walked.points = self.hip_walked.iter().copied().collect();
        out.push(walked);

        MarkerArray { markers: out }
    }
}
