//! The walker's settings as nested structs, one per concern.

use crate::frames::Side;

/// Robot structure: which URDF elements the walker drives.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotParams {
    pub urdf_path: String,
    pub base_link: String,
    pub left_leg_joints: Vec<String>,
    pub right_leg_joints: Vec<String>,
    pub left_sole_frame: String,
    pub right_sole_frame: String,
}

/// Foot force sensors.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorParams {
    pub left_frames: Vec<String>,
    pub right_frames: Vec<String>,
    pub timeout: f64,
    pub min_force: f64,
    /// Where the sole forces come from: `foot_pressure` (one force per sensor frame) or
    /// `wrench` (a 6-axis force/torque sensor per sole).
    pub force_input: String,
    /// Height of the force/torque sensor's origin above the middle of the sole [m].
    pub wrench_height: f64,
}

/// The control loop.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlParams {
    pub rate_hz: f64,
    pub window_points: u32,
    /// The bound on every published joint acceleration [rad/s^2] (the URDF has none).
    pub max_joint_acceleration: f64,
}

/// The PTA gait (paper section 4), plus the double support the paper leaves open.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitParams {
    /// Ts: single-support duration [s].
    pub single_support_duration: f64,
    /// Td: double-support duration [s]; the step period is T = Ts + Td.
    pub double_support_duration: f64,
    /// Duration of the first weight shift from a stand [s].
    pub start_duration: f64,
    /// Ls: step length [m] used when walking without cmd_vel (and by `plan`).
    pub step_length: f64,
    /// Lateral step [m] used when walking without cmd_vel (positive: to the left).
    pub lateral_step: f64,
    /// Swing apex height above the higher of lift-off and landing height [m] (z_fm).
    pub swing_height: f64,
    /// Tv / Ts, with T1 = Tm = Tv (paper section 4.6: close to 1/2).
    pub tv_ratio: f64,
    /// Height above the landing where the swing's slow vertical approach begins [m]; 0: none.
    pub approach_height: f64,
    /// Downward speed of the approach [m/s] (raised where it would take more than half the
    /// descent from the apex).
    pub approach_speed: f64,
    /// v_xhs = v_xhe: hip velocity along the walking direction at the single-support boundaries [m/s].
    pub hip_velocity_x: f64,
    /// Share of the step length the hip travels during single support (the rest in double
    /// support).
    pub hip_travel_ratio: f64,
    /// a0: hip acceleration along the walking direction at single-support start [m/s^2].
    pub hip_acceleration_x: f64,
    /// v_yhs: outward hip velocity at single-support start [m/s].
    pub hip_velocity_y: f64,
    /// base_link origin above the stance sole [m].
    pub hip_height: f64,
    /// Upper bound of the planner's lateral hip shift over the stance foot [m].
    pub lateral_shift_max: f64,
    /// Upper bound of the planner's lateral sway y_he - y_hs [m].
    pub lateral_sway_max: f64,
    /// Stance side of the first step.
    pub first_support: Side,
    /// Least knee bend the planner allows [rad]: the leg IK is singular at a straight knee.
    pub knee_bend_min: f64,
    /// Headroom the planner keeps inside every joint's limits [rad], for what run time adds
    /// to the plan (servo compensation, ZMP feedback).
    pub joint_limit_margin: f64,
    /// The hip pattern generator: PTA or one of the paper's comparison systems.
    pub generator: Generator,
    /// Height of the comparison generators' pendulum or cart [m]; 0: the mass model's own
    /// (see [`Generator`]).
    pub pendulum_height: f64,
    /// Lateral distance of the pendulum (IPM generators) or of the oscillator's extreme
    /// (Van der Pol) from the stance foot at the single-support boundaries [m].
    pub pendulum_offset_y: f64,
    /// How far inside the stance sole's centre, towards the other foot, the mass-model
    /// generators put their reference ZMP (`kajita_preview`) or pivot (`park_gcipm`) [m].
    pub zmp_inset_y: f64,
    /// The robot's centre of mass ahead of the hip at the rest pose [m], for the comparison
    /// generators (their models place the mass point this far ahead of the hip).
    pub com_offset_x: f64,
    /// Mass of one leg over the robot's mass, for the comparison generators' mass models.
    pub leg_mass_share: f64,
    /// Preview horizon of `kajita_preview` [s].
    pub preview_horizon: f64,
    /// Van der Pol nonlinearity mu / omega (dimensionless) of `vanderpol`.
    pub vanderpol_mu: f64,
}

/// Touchdown detection and terrain adaptation from the sole forces.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactParams {
    pub touchdown_force: f64,
    pub release_force: f64,
    pub min_swing_fraction: f64,
    pub late_descent_speed: f64,
    pub late_descent_max: f64,
    pub settle_time: f64,
    /// Share of a touchdown's height error that the landing bias learns (0: off).
    pub landing_bias_gain: f64,
    /// Largest touchdown height error taken as the robot's (larger ones are terrain) [m].
    pub landing_bias_max: f64,
    /// Judge each landed sole before trusting it with the weight (and re-place it if only part
    /// of it is supported).
    pub foothold_check: bool,
    /// Only a touchdown this much higher or lower than its planned ground is judged [m].
    pub foothold_height: f64,
    /// The landed sole's CoP more than this far ahead of or behind its centre: only the toe or
    /// the heel is supported [m].
    pub foothold_cop_x: f64,
    /// The landed sole's CoP more than this far to either side of its centre: only one edge is
    /// supported [m].
    pub foothold_cop_y: f64,
    /// The ellipse's centre lies this far inward of the sole's centre: where a fully
    /// supported sole's CoP is as the double support loads it (the inner edges carry it) [m].
    pub foothold_cop_inward: f64,
    /// How long the CoP must stay beyond those bounds to reject the foothold [s].
    pub foothold_time: f64,
    /// Share of the robot's weight on the landed sole at which the foothold is accepted.
    pub foothold_load: f64,
    /// Re-placements of one foot before a foothold is kept as it is.
    pub foothold_retries: u32,
    /// Clearance the re-placed sole keeps from where the rejected one was supported [m].
    pub foothold_margin: f64,
}

/// Measured-ZMP feedback onto the hip.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackParams {
    pub enabled: bool,
    pub zmp_gain: f64,
    pub max_hip_shift: f64,
    pub settle_time: f64,
}

/// The joints' position servos.
#[derive(Clone, Debug, PartialEq)]
pub struct ServoParams {
    /// Position-servo stiffness [N m/rad]: a servo holding torque tau sits tau / stiffness
    /// short of its setpoint; the walker adds that much to every published setpoint (static
    /// gravity torques from the URDF's masses). 0: stiff actuators, no compensation.
    pub stiffness: f64,
}

/// What cmd_vel may ask for, and walking without it.
#[derive(Clone, Debug, PartialEq)]
pub struct CommandParams {
    pub max_step_length: f64,
    pub max_lateral_step: f64,
    pub walk_on_start: bool,
    pub steps: u32,
}

/// Legged odometry (`odom -> base_link`) and the frames it names (REP 105).
#[derive(Clone, Debug, PartialEq)]
pub struct OdometryParams {
    pub enabled: bool,
    pub odom_frame: String,
    pub base_frame: String,
    /// Also the walker's planned sole targets as frames (`<sole frame>_target`).
    pub sole_target_frames: bool,
}

/// Fall prediction and the safe halt (see the walker's `fall` module).
#[derive(Clone, Debug, PartialEq)]
pub struct FallParams {
    /// Predict falls and halt; false: walk on whatever the trunk and the soles say.
    pub enabled: bool,
    /// The pelvis tilted this far from upright (IMU), now or `horizon` ahead at its present
    /// rate: a fall [rad].
    pub tilt: f64,
    /// How far ahead the tilt is extrapolated with the gyro's rate [s].
    pub horizon: f64,
    /// Without a live IMU: the measured ZMP this close to the support polygon's edge
    /// (or beyond it) ... [m]
    pub edge_margin: f64,
    /// ... for this long: the robot tips over that edge [s]; 0: no sole-based prediction.
    pub edge_time: f64,
    /// How far the halt lowers the hip [m].
    pub crouch: f64,
    /// Duration of the halt: feet down, hip lowered, weight onto both feet [s].
    pub halt_duration: f64,
    /// IMU samples older than this are not used [s].
    pub imu_timeout: f64,
}

/// Push recognition and the catch step (see `walker::push`, `walker::capture`).
#[derive(Clone, Debug, PartialEq)]
pub struct PushParams {
    /// Recognise pushes from the imu input and catch them with a step; false: a push is
    /// walked through like any other disturbance.
    pub enabled: bool,
    /// The pelvis's lean rate (gyro) that marks a push [1/s]; the walk's own stays below a
    /// tenth of the default.
    pub lean_rate: f64,
    /// A lean rate that rose from below a quarter of `lean_rate` to beyond it within this
    /// time [s] is a push (a blow from outside); one that rose more slowly is the pelvis
    /// tipping over what supports the stance sole (terrain, or a step's aftermath).
    pub rise_time: f64,
    /// Duration of the catch step: the swing foot to the capture point, on the ground [s].
    pub step_time: f64,
    /// The catch step lands this far beyond the estimated capture point [m].
    pub margin: f64,
    /// Duration of the double support after the catch: the hip between the feet, at rest [s].
    pub settle_time: f64,
}

/// The visualisation markers.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerParams {
    /// Marker arrays per second; 0: none.
    pub rate_hz: f64,
}

/// Everything the node is configured with.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    pub robot: RobotParams,
    pub sensors: SensorParams,
    pub control: ControlParams,
    pub gait: GaitParams,
    pub contact: ContactParams,
    pub feedback: FeedbackParams,
    pub servo: ServoParams,
    pub command: CommandParams,
    pub odometry: OdometryParams,
    pub markers: MarkerParams,
    pub fall: FallParams,
    pub push: PushParams,
}

/// Which hip pattern generator plans the walk.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Generator {
    /// The Polynomial Trajectory Algorithm (paper section 4).
    #[default]
    Pta,
    /// Ohishi et al. 1997: 3-D inverted pendulum mode.
    OhishiIpm,
    /// Kajita et al. 2003: preview control of the ZMP.
    KajitaPreview,
    /// Park & Kim: gravity-compensated inverted pendulum mode.
    ParkGcipm,
    /// Katoh & Mori: Van der Pol oscillator.
    VanDerPol,
}

impl Generator {
    pub const ALL: [Generator; 5] = [
        Generator::Pta,
        Generator::OhishiIpm,
        Generator::KajitaPreview,
        Generator::ParkGcipm,
        Generator::VanDerPol,
    ];
    pub const NAMES: [&'static str; 5] = [
        "pta",
        "ohishi_ipm",
        "kajita_preview",
        "park_gcipm",
        "vanderpol",
    ];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    pub fn from_name(s: &str) -> Option<Generator> {
        Self::NAMES
            .iter()
            .position(|n| *n == s)
            .map(|i| Self::ALL[i])
    }
}
