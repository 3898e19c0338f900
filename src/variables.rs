//! The one table of FMI variables. modelDescription.xml, the value references,
//! the start values and the variable documentation are all generated from it,
//! and the FMI layer reads and writes values through it.

use std::sync::OnceLock;

use crate::model::params::{
    JointPath, Parameters, ELBOW_RANGE, JOINT_NAMES, MUSCLE_COUNT, MUSCLE_NAMES, SHOULDER_RANGE,
};
use crate::model::sim::{Inputs, Outputs, StateView};
use crate::model::statics;

pub use crate::fmi::table::{parse_setting, SettingError};
pub use crate::fmi::variable::{Causality, Initial, Unit, VarType, Variability};

use crate::fmi::table::{self as generic, range, Declare, Range};
use crate::LambdaArm;

const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> Unit {
    Unit {
        name,
        kg,
        m,
        s,
        rad,
    }
}

pub const M: Unit = unit("m", 0, 1, 0, 0);
pub const M_PER_S: Unit = unit("m/s", 0, 1, -1, 0);
pub const M_PER_S2: Unit = unit("m/s2", 0, 1, -2, 0);
pub const RAD: Unit = unit("rad", 0, 0, 0, 1);
pub const RAD_PER_S: Unit = unit("rad/s", 0, 0, -1, 1);
pub const RAD_PER_S2: Unit = unit("rad/s2", 0, 0, -2, 1);
pub const S: Unit = unit("s", 0, 0, 1, 0);
pub const KG: Unit = unit("kg", 1, 0, 0, 0);
pub const KG_M2: Unit = unit("kg.m2", 1, 2, 0, 0);
pub const N: Unit = unit("N", 1, 1, -2, 0);
pub const N_PER_S: Unit = unit("N/s", 1, 1, -3, 0);
pub const N_PER_S2: Unit = unit("N/s2", 1, 1, -4, 0);
pub const N_PER_M: Unit = unit("N/m", 1, 0, -2, 0);
pub const N_M: Unit = unit("N.m", 1, 2, -2, 0);
pub const N_M_S_PER_RAD: Unit = unit("N.m.s/rad", 1, 2, -1, -1);
pub const PER_M: Unit = unit("1/m", 0, -1, 0, 0);
pub const S_PER_M: Unit = unit("s/m", 0, -1, 1, 0);
pub const ONE: Unit = unit("1", 0, 0, 0, 0);

/// Every unit the table uses, for UnitDefinitions.
pub const UNITS: [Unit; 18] = [
    M,
    M_PER_S,
    M_PER_S2,
    RAD,
    RAD_PER_S,
    RAD_PER_S2,
    S,
    KG,
    KG_M2,
    N,
    N_PER_S,
    N_PER_S2,
    N_PER_M,
    N_M,
    N_M_S_PER_RAD,
    PER_M,
    S_PER_M,
    ONE,
];

/// Segment fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SegmentField {
    Length,
    Mass,
    ComDistance,
    Inertia,
}

/// What a variable reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    Time,
    Segment(usize, SegmentField),
    Rho(usize),
    PassiveStiffness(usize),
    RestLength(usize),
    PathOrigin(usize, usize),
    PathInsertion(usize, usize),
    PathOriginAngle(usize, usize),
    PathRadius(usize, usize),
    LawC,
    LawMu,
    ReflexDelay,
    ForceTimeConstant,
    ForceVelocity(usize),
    JointViscosity(usize),
    ReferencePosture(usize),
    InitialAngle(usize),
    InitialVelocity(usize),
    Cocontraction,
    Isometric,
    IsometricHand(usize),
    IntegrationStep,
    EquilibriumLambda(usize),
    Lambda(usize),
    ExternalForce(usize),
    /// The arm's kinematic outputs, as every model of the arm has them.
    Arm(ArmOutput),
    HandForce(usize),
    HandForceDerivative(usize),
    HandForceSecondDerivative(usize),
    MuscleLength(usize),
    MuscleVelocity(usize),
    MuscleActivation(usize),
    MuscleForce(usize),
}

/// One FMI variable of the λ model.
pub type Variable = crate::fmi::variable::Variable<Field>;

const XY: [&str; 2] = ["x", "y"];

/// A kinematic output that every model of the arm has, under the same name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArmOutput {
    Angle(usize),
    AngularVelocity(usize),
    AngularAcceleration(usize),
    Torque(usize),
    Hand(usize),
    HandVelocity(usize),
    HandAcceleration(usize),
}

impl ArmOutput {
    /// How many there are: [`ArmOutput::number`] numbers them 0..COUNT.
    pub const COUNT: usize = 14;

    /// Whether it follows from the state alone (no evaluation of the
    /// dynamics): all but the accelerations.
    #[inline]
    pub fn from_state(self) -> bool {
        !matches!(
            self,
            ArmOutput::AngularAcceleration(_) | ArmOutput::HandAcceleration(_)
        )
    }

    /// Its number among the arm's outputs ([`ArmKinematics::kinematic_at`]):
    /// a model numbers its own outputs after these. The hand's position and
    /// velocity come first, numbered as [`crate::model::StateView`] holds
    /// them, so that the Get of a controller's loop reads them after one
    /// comparison.
    #[inline]
    pub fn number(self) -> usize {
        match self {
            ArmOutput::Hand(k) => k,
            ArmOutput::HandVelocity(k) => 2 + k,
            ArmOutput::Angle(j) => 4 + j,
            ArmOutput::AngularVelocity(j) => 6 + j,
            ArmOutput::Torque(j) => 8 + j,
            ArmOutput::AngularAcceleration(j) => 10 + j,
            ArmOutput::HandAcceleration(k) => 12 + k,
        }
    }
}

/// A model's outputs that hold the arm's kinematics under the fields
/// [`ArmOutput`] names (LambdaArm's and FlashArm's both do).
pub trait ArmKinematics {
    /// Kinematic output number `n` ([`ArmOutput::number`]); NaN past
    /// [`ArmOutput::COUNT`] (no slot holds such a number: the shell's
    /// slots are made from `number`).
    fn kinematic_at(&self, n: usize) -> f64;

    #[inline]
    fn kinematic(&self, a: ArmOutput) -> f64 {
        self.kinematic_at(a.number())
    }
}

/// The one reading of [`ArmOutput`]s, for every outputs type that names
/// its fields alike.
macro_rules! arm_kinematics {
    ($($outputs:ty),*) => {$(
        impl ArmKinematics for $outputs {
            #[inline(always)]
            fn kinematic_at(&self, n: usize) -> f64 {
                match n {
                    0..=1 => self.hand[n],
                    2..=3 => self.hand_velocity[n - 2],
                    4..=5 => self.angle[n - 4],
                    6..=7 => self.angular_velocity[n - 6],
                    8..=9 => self.torque[n - 8],
                    10..=11 => self.angular_acceleration[n - 10],
                    12..=13 => self.hand_acceleration[n - 12],
                    _ => f64::NAN,
                }
            }
        }
    )*};
}

arm_kinematics!(Outputs, crate::model::flash::Outputs);

/// The arm's kinematic outputs in table order: per joint its angle,
/// velocity, acceleration and torque (`torque(joint)` describes the
/// model's torque), then the hand's position, velocity and acceleration.
/// LambdaArm and FlashArm declare them alike, as `field(what)`.
pub fn declare_arm_outputs<F: Copy, P>(
    d: &mut Declare<F, P>,
    torque: impl Fn(&str) -> String,
    field: fn(ArmOutput) -> F,
) {
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        let what = if j == 0 {
            "from the +x axis"
        } else {
            "relative to the upper arm, flexion > 0"
        };
        let o = |a| field(a);
        d.output(
            format!("{jn}.angle"),
            RAD,
            format!("{jn} angle, {what}"),
            o(ArmOutput::Angle(j)),
        );
        d.output(
            format!("{jn}.velocity"),
            RAD_PER_S,
            format!("{jn} angular velocity"),
            o(ArmOutput::AngularVelocity(j)),
        );
        d.output(
            format!("{jn}.acceleration"),
            RAD_PER_S2,
            format!("{jn} angular acceleration, from the state derivative"),
            o(ArmOutput::AngularAcceleration(j)),
        );
        d.output(
            format!("{jn}.torque"),
            N_M,
            torque(jn),
            o(ArmOutput::Torque(j)),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        d.output(
            format!("hand.{c}"),
            M,
            format!("Hand position, {c}"),
            field(ArmOutput::Hand(k)),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        d.output(
            format!("hand.velocity.{c}"),
            M_PER_S,
            format!("Hand velocity, {c} (exact, from the state)"),
            field(ArmOutput::HandVelocity(k)),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        d.output(
            format!("hand.acceleration.{c}"),
            M_PER_S2,
            format!("Hand acceleration, {c} (exact, from the state derivative)"),
            field(ArmOutput::HandAcceleration(k)),
        );
    }
}

/// The independent variable, as both models declare it.
pub fn declare_time<F: Copy, P>(d: &mut Declare<F, P>, field: F) {
    d.independent("time", S, "Simulation time", field);
}

/// The external force on the hand, an input of both models.
pub fn declare_hand_force<F: Copy, P>(d: &mut Declare<F, P>, field: fn(usize) -> F) {
    for (k, c) in XY.iter().enumerate() {
        d.input(
            format!("hand.external_force.{c}"),
            N,
            range(-1.0e4, 1.0e4),
            format!("External force on the hand, {c} component"),
            field(k),
        );
    }
}

/// The segments' parameters, as both models declare them; `src` ends each
/// description. Their ranges: what a human arm and the numerics allow,
/// wide enough for any study.
pub fn declare_segments<F: Copy, P>(
    d: &mut Declare<F, P>,
    src: &str,
    field: fn(usize, SegmentField) -> F,
) {
    for (s, sn) in ["upper_arm", "forearm"].iter().enumerate() {
        for (f, suffix, unit, r, what) in [
            (
                SegmentField::Length,
                "length",
                M,
                range(0.01, 2.0),
                format!("Length of the {sn}"),
            ),
            (
                SegmentField::Mass,
                "mass",
                KG,
                range(0.01, 100.0),
                format!("Mass of the {sn}"),
            ),
            (
                SegmentField::ComDistance,
                "com_distance",
                M,
                range(0.0, 2.0),
                format!("Distance of the {sn}'s centre of mass from its proximal joint"),
            ),
            (
                SegmentField::Inertia,
                "inertia",
                KG_M2,
                range(1e-6, 10.0),
                format!("Moment of inertia of the {sn} about its centre of mass"),
            ),
        ] {
            d.parameter(
                format!("{sn}.{suffix}"),
                unit,
                r,
                format!("{what} {src}"),
                field(s, f),
            );
        }
    }
}

/// Each joint's initial angle (in `angle_range(joint)`; `note` ends its
/// description) and angular velocity, as both models declare them.
pub fn declare_initial_state<F: Copy, P>(
    d: &mut Declare<F, P>,
    angle_range: impl Fn(usize) -> Range,
    note: &str,
    angle: fn(usize) -> F,
    velocity: fn(usize) -> F,
) {
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        d.parameter(
            format!("initial.{jn}.angle"),
            RAD,
            angle_range(j),
            format!("Initial {jn} angle {note}"),
            angle(j),
        );
        d.parameter(
            format!("initial.{jn}.velocity"),
            RAD_PER_S,
            range(-100.0, 100.0),
            format!("Initial {jn} angular velocity"),
            velocity(j),
        );
    }
}

/// The longest internal step, as both models declare it: 1 µs to 10 ms.
pub fn declare_integration_step<F: Copy, P>(d: &mut Declare<F, P>, description: &str, field: F) {
    d.parameter(
        "integration.step".into(),
        S,
        range(1e-6, 0.01),
        description.into(),
        field,
    );
}

/// Where segment parameter `f` of segment `s` (0: the upper arm) lives in
/// the parameters `p` of either model, for reading
/// (`segment_place!(p, s, f)`) and writing (`segment_place!(p, s, f, mut)`).
macro_rules! segment_place {
    ($p:ident, $s:expr, $f:expr $(, $m:tt)?) => {{
        let seg = if $s == 0 {
            & $($m)? $p.upper_arm
        } else {
            & $($m)? $p.forearm
        };
        match $f {
            SegmentField::Length => & $($m)? seg.length,
            SegmentField::Mass => & $($m)? seg.mass,
            SegmentField::ComDistance => & $($m)? seg.com_distance,
            SegmentField::Inertia => & $($m)? seg.inertia,
        }
    }};
}
pub(crate) use segment_place;

fn default_input(defaults: &Parameters, field: Field) -> f64 {
    match field {
        Field::Lambda(i) => default_equilibrium_lambda(defaults)[i],
        _ => 0.0,
    }
}

fn default_equilibrium_lambda(p: &Parameters) -> [f64; MUSCLE_COUNT] {
    statics::equilibrium_lambda(p, p.initial_angles)
        .expect("the default posture has an equilibrium λ set")
}

/// LambdaArm's variables, each declared once. Parameter ranges: what a
/// human arm and the model's numerics allow, wide enough for any study (ten
/// times and more beyond the defaults), narrow enough that no value inside
/// makes the plant overflow at the start; values outside are refused by
/// fmi2SetReal.
fn build() -> Vec<Variable> {
    use std::f64::consts::PI;
    let mut d = Declare::new(Parameters::default(), parameter_value, default_input);
    declare_time(&mut d, Field::Time);

    // Inputs.
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        d.input(
            format!("{m}.lambda"),
            M,
            range(0.0, 1.0),
            format!("Central threshold length λ of the {m} (start: holds the default posture)"),
            Field::Lambda(i),
        );
    }
    declare_hand_force(&mut d, Field::ExternalForce);

    // Outputs.
    declare_arm_outputs(
        &mut d,
        |jn| format!("Net muscle torque at the {jn}"),
        Field::Arm,
    );
    for (k, c) in XY.iter().enumerate() {
        d.output(
            format!("hand.force.{c}"),
            N,
            format!(
                "Force the hand exerts on the isometric constraint, {c} (0 when the hand is free)"
            ),
            Field::HandForce(k),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        d.output(
            format!("hand.force_derivative.{c}"),
            N_PER_S,
            format!("Time derivative of the isometric hand force, {c} (exact)"),
            Field::HandForceDerivative(k),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        d.output(
            format!("hand.force_second_derivative.{c}"),
            N_PER_S2,
            format!("Second time derivative of the isometric hand force, {c} (exact)"),
            Field::HandForceSecondDerivative(k),
        );
    }
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        d.output(
            format!("{m}.length"),
            M,
            format!("Length of the {m}"),
            Field::MuscleLength(i),
        );
        d.output(
            format!("{m}.velocity"),
            M_PER_S,
            format!("Lengthening velocity of the {m} (lengthening > 0)"),
            Field::MuscleVelocity(i),
        );
        d.output(
            format!("{m}.activation"),
            M,
            format!("Activation A = [l(t-d) - lambda + mu dl/dt(t-d)]+ of the {m}"),
            Field::MuscleActivation(i),
        );
        d.output(
            format!("{m}.force"),
            N,
            format!("Total force of the {m} (active + passive, never negative)"),
            Field::MuscleForce(i),
        );
    }

    // Calculated parameters.
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        d.calculated(
            format!("{m}.equilibrium_lambda"),
            M,
            format!("λ of the {m} in the set that holds the initial posture at rest with the chosen co-contraction"),
            Field::EquilibriumLambda(i),
        );
    }

    // Parameters: segments.
    declare_segments(
        &mut d,
        "[chosen: Gribble's two-joint arm code]",
        Field::Segment,
    );
    // Muscles.
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        d.parameter(
            format!("{m}.rho"),
            N,
            range(0.0, 1e4),
            format!("Force scale ρ of the {m} [paper]"),
            Field::Rho(i),
        );
        d.parameter(
            format!("{m}.passive_stiffness"),
            N_PER_M,
            range(0.0, 1e6),
            format!("Passive stiffness k of the {m} [paper]"),
            Field::PassiveStiffness(i),
        );
        d.parameter(
            format!("{m}.rest_length"),
            M,
            range(0.01, 2.0),
            format!("Length of the {m} at the reference posture, also its slack length [chosen]"),
            Field::RestLength(i),
        );
        for (j, jn) in JOINT_NAMES.iter().enumerate() {
            match d.defaults().muscles[i].path[j] {
                JointPath::None => {}
                JointPath::Pulley { .. } => d.parameter(
                    format!("{m}.{jn}.radius"),
                    M,
                    range(0.001, 0.2),
                    format!("Constant moment arm (pulley radius) of the {m} at the {jn} [paper]"),
                    Field::PathRadius(i, j),
                ),
                JointPath::Straight { .. } => {
                    d.parameter(
                        format!("{m}.{jn}.origin_distance"),
                        M,
                        range(0.001, 1.0),
                        format!("Distance a of the {m}'s origin from the {jn} [chosen]"),
                        Field::PathOrigin(i, j),
                    );
                    d.parameter(
                        format!("{m}.{jn}.insertion_distance"),
                        M,
                        range(0.001, 1.0),
                        format!("Distance b of the {m}'s insertion from the {jn} [chosen]"),
                        Field::PathInsertion(i, j),
                    );
                    d.parameter(
                        format!("{m}.{jn}.origin_angle"),
                        RAD,
                        range(0.0, 2.0 * PI),
                        format!("Direction θ of the {m}'s origin at the {jn}: interior angle θ − q [chosen]"),
                        Field::PathOriginAngle(i, j),
                    );
                }
            }
        }
    }
    // The shared muscle law.
    d.parameter(
        "muscle.c".into(),
        PER_M,
        // 0.112 /mm = 112 /m; 1 /mm at most.
        range(0.0, 1000.0),
        "Exponential shape c of the force law (0.112 /mm) [paper]".into(),
        Field::LawC,
    );
    d.parameter(
        "muscle.mu".into(),
        S,
        range(0.0, 1.0),
        "Velocity sensitivity μ of the reflex [paper]".into(),
        Field::LawMu,
    );
    d.parameter(
        "muscle.reflex_delay".into(),
        S,
        range(0.0, 1.0),
        "Reflex delay d of length and velocity feedback [paper]; 0 or at least integration.step"
            .into(),
        Field::ReflexDelay,
    );
    d.parameter(
        "muscle.force_time_constant".into(),
        S,
        range(1e-4, 1.0),
        "Time constant of the critically damped force development filter [paper]".into(),
        Field::ForceTimeConstant,
    );
    // atan keeps f bounded for any finite f3, f4: the bounds only keep the
    // factor within tens of the developed force.
    let fv = [(ONE, 10.0), (ONE, 10.0), (ONE, 100.0), (S_PER_M, 1.0e4)];
    for (k, (unit, bound)) in fv.into_iter().enumerate() {
        d.parameter(
            format!("muscle.force_velocity.f{}", k + 1),
            unit,
            range(-bound, bound),
            "Force-velocity factor on the active force, f = f1 + f2 atan(f3 + f4 dl/dt), dl/dt the lengthening velocity in m/s [chosen: Gribble et al. 1998's arm model]".into(),
            Field::ForceVelocity(k),
        );
    }
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        d.parameter(
            format!("{jn}.viscosity"),
            N_M_S_PER_RAD,
            range(0.0, 100.0),
            format!("Passive tissue viscosity at the {jn} [calibrated: the paper's circles' ln K]"),
            Field::JointViscosity(j),
        );
    }
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        d.parameter(
            format!("reference_posture.{jn}"),
            RAD,
            range(-2.0 * PI, 2.0 * PI),
            format!("{jn} angle at which muscles have their rest lengths [chosen]"),
            Field::ReferencePosture(j),
        );
    }
    declare_initial_state(
        &mut d,
        |j| {
            let (lo, hi) = [SHOULDER_RANGE, ELBOW_RANGE][j];
            range(lo, hi)
        },
        "(ignored in isometric mode)",
        Field::InitialAngle,
        Field::InitialVelocity,
    );
    d.parameter(
        "cocontraction".into(),
        M,
        range(0.0, 0.1),
        "Co-contraction of the initial λ set: each muscle's activation if λ = length − cocontraction [chosen]"
            .into(),
        Field::Cocontraction,
    );
    d.boolean_parameter(
        "isometric",
        "Isometric mode: the hand is held at isometric.hand.x/y",
        Field::Isometric,
    );
    for (k, c) in XY.iter().enumerate() {
        d.parameter(
            format!("isometric.hand.{c}"),
            M,
            range(-1.0, 1.0),
            format!("Held hand position in isometric mode, {c}"),
            Field::IsometricHand(k),
        );
    }
    declare_integration_step(
        &mut d,
        "Longest internal integration step: doStep takes equal internal steps no longer than this (second-order Adams-Bashforth, one evaluation per step)",
        Field::IntegrationStep,
    );
    d.finish()
}

/// The table, built once.
#[inline]
pub fn table() -> &'static [Variable] {
    static TABLE: OnceLock<Vec<Variable>> = OnceLock::new();
    TABLE.get_or_init(build)
}

/// Looks a variable up by type and value reference.
pub fn find(var_type: VarType, vr: u32) -> Option<&'static Variable> {
    crate::fmi::variable::lookup(table(), vr).filter(|v| v.var_type == var_type)
}

/// Looks a variable up by name.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    generic::by_name::<LambdaArm>(name)
}

/// Where a parameter field lives in `p`, for reading
/// (`parameter_place!(p, field)`) and writing (`parameter_place!(p, field,
/// mut)`): each parameter's place written once. `None` for other fields, a
/// path field that does not apply to the muscle, and the Boolean
/// `isometric`.
macro_rules! parameter_place {
    ($p:ident, $field:expr $(, $m:tt)?) => {
        match $field {
            Field::Segment(s, f) => Some(segment_place!($p, s, f $(, $m)?)),
            Field::Rho(i) => Some(& $($m)? $p.muscles[i].rho),
            Field::PassiveStiffness(i) => Some(& $($m)? $p.muscles[i].passive_stiffness),
            Field::RestLength(i) => Some(& $($m)? $p.muscles[i].rest_length),
            Field::PathOrigin(i, j) => match & $($m)? $p.muscles[i].path[j] {
                JointPath::Straight { origin, .. } => Some(origin),
                _ => None,
            },
            Field::PathInsertion(i, j) => match & $($m)? $p.muscles[i].path[j] {
                JointPath::Straight { insertion, .. } => Some(insertion),
                _ => None,
            },
            Field::PathOriginAngle(i, j) => match & $($m)? $p.muscles[i].path[j] {
                JointPath::Straight { origin_angle, .. } => Some(origin_angle),
                _ => None,
            },
            Field::PathRadius(i, j) => match & $($m)? $p.muscles[i].path[j] {
                JointPath::Pulley { radius } => Some(radius),
                _ => None,
            },
            Field::LawC => Some(& $($m)? $p.law.c),
            Field::LawMu => Some(& $($m)? $p.law.mu),
            Field::ReflexDelay => Some(& $($m)? $p.law.reflex_delay),
            Field::ForceTimeConstant => Some(& $($m)? $p.law.force_time_constant),
            Field::ForceVelocity(k) => Some(& $($m)? $p.law.force_velocity[k]),
            Field::JointViscosity(j) => Some(& $($m)? $p.joint_viscosity[j]),
            Field::ReferencePosture(j) => Some(& $($m)? $p.reference_posture[j]),
            Field::InitialAngle(j) => Some(& $($m)? $p.initial_angles[j]),
            Field::InitialVelocity(j) => Some(& $($m)? $p.initial_velocities[j]),
            Field::Cocontraction => Some(& $($m)? $p.cocontraction),
            Field::IsometricHand(k) => Some(& $($m)? $p.isometric.hand[k]),
            Field::IntegrationStep => Some(& $($m)? $p.integration_step),
            _ => None,
        }
    };
}

/// The value of a parameter field (Booleans as 0/1); `None` for other fields
/// or a path field that does not apply to the muscle.
pub fn parameter_value(p: &Parameters, field: Field) -> Option<f64> {
    match field {
        Field::Isometric => Some(p.isometric.enabled as u8 as f64),
        f => parameter_place!(p, f).copied(),
    }
}

/// Writes a parameter field. Returns `false` for fields that are not
/// parameters of this muscle layout.
pub fn set_parameter(p: &mut Parameters, field: Field, v: f64) -> bool {
    match field {
        Field::Isometric => {
            p.isometric.enabled = v != 0.0;
            true
        }
        f => parameter_place!(p, f, mut).map(|x| *x = v).is_some(),
    }
}

/// The number of an input field among LambdaArm's inputs: the six λ, then
/// the hand force's x and y.
#[inline]
pub fn input_index(field: Field) -> Option<usize> {
    match field {
        Field::Lambda(i) => Some(i),
        Field::ExternalForce(k) => Some(MUSCLE_COUNT + k),
        _ => None,
    }
}

/// How many inputs [`input_index`] numbers.
pub const INPUT_COUNT: usize = MUSCLE_COUNT + 2;

/// Where input number `i` of [`input_index`] lives.
#[inline]
pub fn input_at_mut(u: &mut Inputs, i: usize) -> &mut f64 {
    if i < MUSCLE_COUNT {
        &mut u.lambda[i]
    } else {
        &mut u.hand_force[i - MUSCLE_COUNT]
    }
}

/// Input number `i` of [`input_index`].
#[inline]
pub fn input_at(u: &Inputs, i: usize) -> f64 {
    if i < MUSCLE_COUNT {
        u.lambda[i]
    } else {
        u.hand_force[i - MUSCLE_COUNT]
    }
}

/// The value of an input field.
#[inline]
pub fn input_value(u: &Inputs, field: Field) -> Option<f64> {
    input_index(field).map(|i| input_at(u, i))
}

/// Writes an input field; `false` if the field is not an input.
#[inline]
pub fn set_input(u: &mut Inputs, field: Field, v: f64) -> bool {
    input_index(field)
        .map(|i| *input_at_mut(u, i) = v)
        .is_some()
}

/// The number of an output field among LambdaArm's outputs: the arm's
/// kinematics ([`ArmOutput::number`]), then the hand force, its two
/// derivatives, and the muscles' lengths, velocities, activations and
/// forces.
#[inline]
pub fn output_index(field: Field) -> Option<usize> {
    const F: usize = ArmOutput::COUNT;
    const L: usize = F + 6;
    Some(match field {
        Field::Arm(a) => a.number(),
        Field::HandForce(k) => F + k,
        Field::HandForceDerivative(k) => F + 2 + k,
        Field::HandForceSecondDerivative(k) => F + 4 + k,
        Field::MuscleLength(i) => L + i,
        Field::MuscleVelocity(i) => L + MUSCLE_COUNT + i,
        Field::MuscleActivation(i) => L + 2 * MUSCLE_COUNT + i,
        Field::MuscleForce(i) => L + 3 * MUSCLE_COUNT + i,
        _ => return None,
    })
}

/// Output number `n` of [`output_index`]; NaN past the last.
#[inline(always)]
pub fn output_at(o: &Outputs, n: usize) -> f64 {
    const F: usize = ArmOutput::COUNT;
    const L: usize = F + 6;
    const M: usize = MUSCLE_COUNT;
    match n {
        0..F => o.kinematic_at(n),
        F..L => match n - F {
            k @ 0..=1 => o.hand_force[k],
            k @ 2..=3 => o.hand_force_derivative[k - 2],
            k => o.hand_force_second_derivative[k - 4],
        },
        _ => {
            let (group, i) = ((n - L) / M, (n - L) % M);
            match group {
                0 => o.muscle_length[i],
                1 => o.muscle_velocity[i],
                2 => o.muscle_activation[i],
                3 => o.muscle_force[i],
                _ => f64::NAN,
            }
        }
    }
}

/// Output number `n` of [`output_index`] among the outputs that follow from
/// the state alone ([`follows_from_state`]), read from `v`; NaN for the
/// others. The hand first: what a controller's loop reads.
#[inline(always)]
pub fn state_output_at(v: &StateView<'_>, n: usize) -> f64 {
    const L: usize = ArmOutput::COUNT + 6;
    const M: usize = MUSCLE_COUNT;
    // Position then velocity, numbered as the view holds them.
    if let Some(&x) = v.hand_state().get(n) {
        return x;
    }
    match n {
        4..=5 => v.angle()[n - 4],
        6..=7 => v.angular_velocity()[n - 6],
        8..=9 => v.torque()[n - 8],
        _ if (L..L + M).contains(&n) => v.muscle_length()[n - L],
        _ if (L + M..L + 2 * M).contains(&n) => v.muscle_velocity()[n - L - M],
        _ if (L + 3 * M..L + 4 * M).contains(&n) => v.muscle_force()[n - L - 3 * M],
        _ => f64::NAN,
    }
}

/// The value of an output field.
#[inline]
pub fn output_value(o: &Outputs, field: Field) -> Option<f64> {
    output_index(field).map(|n| output_at(o, n))
}

/// Whether an output follows from the state alone (the fields of
/// [`crate::model::Simulator::state_outputs`]).
#[inline]
pub fn follows_from_state(field: Field) -> bool {
    match field {
        Field::Arm(a) => a.from_state(),
        Field::MuscleLength(_) | Field::MuscleVelocity(_) | Field::MuscleForce(_) => true,
        _ => false,
    }
}

/// The default inputs: the equilibrium λ set of the default posture, no
/// external force. These are the inputs' start values.
pub fn default_inputs() -> Inputs {
    let mut u = Inputs {
        lambda: [0.0; MUSCLE_COUNT],
        hand_force: [0.0; 2],
    };
    for v in table().iter().filter(|v| v.causality == Causality::Input) {
        set_input(&mut u, v.field, v.start.unwrap_or(0.0));
    }
    u
}

/// The parameter names closest to `name` (edit distance, at most `n`).
pub fn closest_parameter_names(name: &str, n: usize) -> Vec<&'static str> {
    generic::closest_parameter_names::<LambdaArm>(name, n)
}

/// Sets the parameter called `name`, with the checks fmi2SetReal makes:
/// the name must be a parameter of the table, the value finite and inside
/// its declared range. On error `p` is unchanged.
pub fn set_parameter_by_name(
    p: &mut Parameters,
    name: &str,
    value: f64,
) -> Result<&'static Variable, SettingError> {
    generic::set_parameter_by_name::<LambdaArm>(p, name, value)
}

/// The parameters whose values in `p` differ from the defaults, in table
/// order, with their values (for reports).
pub fn non_default_parameters(p: &Parameters) -> Vec<(&'static Variable, f64)> {
    generic::non_default_parameters::<LambdaArm>(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::Model;

    /// Outputs whose every value is its own: field k, element j holds
    /// 100 k + j.
    fn numbered_outputs() -> Outputs {
        let mut o = Outputs::default();
        let fields: [&mut [f64]; 14] = [
            &mut o.angle,
            &mut o.angular_velocity,
            &mut o.angular_acceleration,
            &mut o.torque,
            &mut o.hand,
            &mut o.hand_velocity,
            &mut o.hand_acceleration,
            &mut o.hand_force,
            &mut o.hand_force_derivative,
            &mut o.hand_force_second_derivative,
            &mut o.muscle_length,
            &mut o.muscle_velocity,
            &mut o.muscle_activation,
            &mut o.muscle_force,
        ];
        for (k, f) in fields.into_iter().enumerate() {
            for (j, x) in f.iter_mut().enumerate() {
                *x = (100 * k + j) as f64;
            }
        }
        o
    }

    /// The output numbers read every output from the field its variable
    /// names (the reading by field written out, as it was before outputs
    /// were numbered), and no two outputs share a number.
    #[test]
    fn every_output_is_read_from_its_own_field() {
        let o = numbered_outputs();
        let mut numbers = Vec::new();
        for v in LambdaArm::table() {
            let by_field = match v.field {
                Field::Arm(ArmOutput::Angle(j)) => o.angle[j],
                Field::Arm(ArmOutput::AngularVelocity(j)) => o.angular_velocity[j],
                Field::Arm(ArmOutput::AngularAcceleration(j)) => o.angular_acceleration[j],
                Field::Arm(ArmOutput::Torque(j)) => o.torque[j],
                Field::Arm(ArmOutput::Hand(k)) => o.hand[k],
                Field::Arm(ArmOutput::HandVelocity(k)) => o.hand_velocity[k],
                Field::Arm(ArmOutput::HandAcceleration(k)) => o.hand_acceleration[k],
                Field::HandForce(k) => o.hand_force[k],
                Field::HandForceDerivative(k) => o.hand_force_derivative[k],
                Field::HandForceSecondDerivative(k) => o.hand_force_second_derivative[k],
                Field::MuscleLength(i) => o.muscle_length[i],
                Field::MuscleVelocity(i) => o.muscle_velocity[i],
                Field::MuscleActivation(i) => o.muscle_activation[i],
                Field::MuscleForce(i) => o.muscle_force[i],
                _ => {
                    assert_eq!(output_index(v.field), None, "{}", v.name);
                    assert_ne!(v.causality, Causality::Output, "{}", v.name);
                    continue;
                }
            };
            assert_eq!(v.causality, Causality::Output, "{}", v.name);
            assert_eq!(output_value(&o, v.field), Some(by_field), "{}", v.name);
            numbers.push(output_index(v.field).unwrap());
        }
        let count = numbers.len();
        numbers.sort();
        numbers.dedup();
        assert_eq!(numbers.len(), count);
        assert!(output_at(&o, count).is_nan());
        // FlashArm's kinematic outputs by the same numbers.
        let f = crate::model::flash::Outputs {
            angle: o.angle,
            angular_velocity: o.angular_velocity,
            angular_acceleration: o.angular_acceleration,
            torque: o.torque,
            hand: o.hand,
            hand_velocity: o.hand_velocity,
            hand_acceleration: o.hand_acceleration,
        };
        for n in 0..ArmOutput::COUNT {
            assert_eq!(f.kinematic_at(n), o.kinematic_at(n));
            assert_eq!(output_at(&o, n), o.kinematic_at(n));
        }
        assert!(f.kinematic_at(ArmOutput::COUNT).is_nan());
    }

    #[test]
    fn a_parameter_is_set_by_its_fmi_name() {
        let mut p = Parameters::default();
        let v = set_parameter_by_name(&mut p, "muscle.reflex_delay", 0.04).unwrap();
        assert_eq!(v.name, "muscle.reflex_delay");
        assert_eq!(p.law.reflex_delay, 0.04);
        let changed = non_default_parameters(&p);
        assert_eq!(changed.len(), 1);
        assert_eq!(
            (changed[0].0.name.as_str(), changed[0].1),
            ("muscle.reflex_delay", 0.04)
        );
    }

    #[test]
    fn unknown_names_get_the_closest_valid_ones() {
        let mut p = Parameters::default();
        let e = set_parameter_by_name(&mut p, "muscle.reflex_dealy", 0.04).unwrap_err();
        match &e {
            SettingError::Unknown { closest, .. } => assert_eq!(closest[0], "muscle.reflex_delay"),
            other => panic!("{other:?}"),
        }
        assert!(
            e.to_string().contains("closest: muscle.reflex_delay"),
            "{e}"
        );
        assert_eq!(p, Parameters::default());
    }

    #[test]
    fn out_of_range_values_and_non_parameters_are_refused() {
        let mut p = Parameters::default();
        let e = set_parameter_by_name(&mut p, "cocontraction", 5.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cocontraction = 5 is outside its range [0, 0.1]"
        );
        let e = set_parameter_by_name(&mut p, "cocontraction", f64::NAN).unwrap_err();
        assert_eq!(e.to_string(), "cocontraction = NaN is not finite");
        let e = set_parameter_by_name(&mut p, "hand.x", 0.1).unwrap_err();
        assert!(matches!(e, SettingError::NotAParameter { .. }), "{e:?}");
        assert_eq!(p, Parameters::default());
    }

    #[test]
    fn settings_are_read_as_name_equals_value() {
        assert_eq!(
            parse_setting("muscle.mu = 0.07").unwrap(),
            ("muscle.mu".to_string(), 0.07)
        );
        assert_eq!(parse_setting("isometric=true").unwrap().1, 1.0);
        assert!(parse_setting("muscle.mu").is_err());
        assert!(parse_setting("muscle.mu=fast").is_err());
    }
}
