//! The one table of FMI variables. modelDescription.xml, the value references,
//! the start values and the variable documentation are all generated from it,
//! and the FMI layer reads and writes values through it.

use std::sync::OnceLock;

use crate::model::params::{JointPath, Parameters, JOINT_NAMES, MUSCLE_COUNT, MUSCLE_NAMES};
use crate::model::sim::{Inputs, Outputs};
use crate::model::statics;

pub use crate::fmi::variable::{Causality, Initial, Unit, VarType, Variability};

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
    Angle(usize),
    AngularVelocity(usize),
    AngularAcceleration(usize),
    Torque(usize),
    Hand(usize),
    HandVelocity(usize),
    HandAcceleration(usize),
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

struct Builder {
    vars: Vec<Variable>,
    defaults: Parameters,
}

impl Builder {
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        name: String,
        var_type: VarType,
        causality: Causality,
        unit: Option<Unit>,
        range: (Option<f64>, Option<f64>),
        description: String,
        field: Field,
    ) {
        let (variability, initial) = match causality {
            Causality::Parameter => (Variability::Fixed, Initial::Exact),
            Causality::CalculatedParameter => (Variability::Fixed, Initial::Calculated),
            Causality::Input => (Variability::Continuous, Initial::None),
            Causality::Output => (Variability::Continuous, Initial::Calculated),
            Causality::Independent => (Variability::Continuous, Initial::None),
        };
        let start = match causality {
            Causality::Parameter => parameter_value(&self.defaults, field),
            Causality::Input => Some(default_input(&self.defaults, field)),
            _ => None,
        };
        // One counter for every type: FMI 3.0 requires value references
        // unique across types, and both FMUs use the same numbers.
        let vr = self.vars.len() as u32;
        self.vars.push(Variable {
            name,
            value_reference: vr,
            var_type,
            causality,
            variability,
            initial,
            unit,
            description,
            min: range.0,
            max: range.1,
            start,
            field,
        });
    }

    /// A Real parameter; its range comes from [`parameter_range`].
    fn param(&mut self, name: String, u: Unit, d: String, f: Field) {
        let range = parameter_range(f);
        self.push(
            name,
            VarType::Real,
            Causality::Parameter,
            Some(u),
            range,
            d,
            f,
        );
    }

    fn real(
        &mut self,
        name: String,
        c: Causality,
        u: Unit,
        range: (Option<f64>, Option<f64>),
        d: String,
        f: Field,
    ) {
        self.push(name, VarType::Real, c, Some(u), range, d, f);
    }
}

const FREE: (Option<f64>, Option<f64>) = (None, None);

/// Declared [min, max] of each parameter: what a human arm and the model's
/// numerics allow, wide enough for any study (ten times and more beyond the
/// defaults), narrow enough that no value inside makes the plant overflow at
/// the start. Values outside are refused by fmi2SetReal.
fn parameter_range(field: Field) -> (Option<f64>, Option<f64>) {
    use std::f64::consts::PI;
    let r = |lo: f64, hi: f64| (Some(lo), Some(hi));
    match field {
        Field::Segment(_, SegmentField::Length) => r(0.01, 2.0),
        Field::Segment(_, SegmentField::Mass) => r(0.01, 100.0),
        Field::Segment(_, SegmentField::ComDistance) => r(0.0, 2.0),
        Field::Segment(_, SegmentField::Inertia) => r(1e-6, 10.0),
        Field::Rho(_) => r(0.0, 1e4),
        Field::PassiveStiffness(_) => r(0.0, 1e6),
        Field::RestLength(_) => r(0.01, 2.0),
        Field::PathOrigin(..) | Field::PathInsertion(..) => r(0.001, 1.0),
        Field::PathOriginAngle(..) => r(0.0, 2.0 * PI),
        Field::PathRadius(..) => r(0.001, 0.2),
        // 0.112 /mm = 112 /m; 1 /mm at most.
        Field::LawC => r(0.0, 1000.0),
        Field::LawMu => r(0.0, 1.0),
        Field::ReflexDelay => r(0.0, 1.0),
        Field::ForceTimeConstant => r(1e-4, 1.0),
        // atan keeps f bounded for any finite f3, f4: the bounds only keep
        // the factor within tens of the developed force.
        Field::ForceVelocity(k) => {
            let bound = [10.0, 10.0, 100.0, 1.0e4][k];
            r(-bound, bound)
        }
        Field::JointViscosity(_) => r(0.0, 100.0),
        Field::ReferencePosture(_) => r(-2.0 * PI, 2.0 * PI),
        Field::InitialAngle(j) => {
            let range = if j == 0 {
                crate::model::params::SHOULDER_RANGE
            } else {
                crate::model::params::ELBOW_RANGE
            };
            r(range.0, range.1)
        }
        Field::InitialVelocity(_) => r(-100.0, 100.0),
        Field::Cocontraction => r(0.0, 0.1),
        Field::IsometricHand(_) => r(-1.0, 1.0),
        Field::IntegrationStep => r(1e-6, 0.01),
        _ => FREE,
    }
}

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

fn build() -> Vec<Variable> {
    use Causality::*;
    let mut b = Builder {
        vars: Vec::new(),
        defaults: Parameters::default(),
    };
    b.push(
        "time".into(),
        VarType::Real,
        Independent,
        Some(S),
        FREE,
        "Simulation time".into(),
        Field::Time,
    );

    // Inputs.
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        b.real(
            format!("{m}.lambda"),
            Input,
            M,
            (Some(0.0), Some(1.0)),
            format!("Central threshold length λ of the {m} (start: holds the default posture)"),
            Field::Lambda(i),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        b.real(
            format!("hand.external_force.{c}"),
            Input,
            N,
            (Some(-1.0e4), Some(1.0e4)),
            format!("External force on the hand, {c} component"),
            Field::ExternalForce(k),
        );
    }

    // Outputs.
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        let what = if j == 0 {
            "from the +x axis"
        } else {
            "relative to the upper arm, flexion > 0"
        };
        b.real(
            format!("{jn}.angle"),
            Output,
            RAD,
            FREE,
            format!("{jn} angle, {what}"),
            Field::Angle(j),
        );
        b.real(
            format!("{jn}.velocity"),
            Output,
            RAD_PER_S,
            FREE,
            format!("{jn} angular velocity"),
            Field::AngularVelocity(j),
        );
        b.real(
            format!("{jn}.acceleration"),
            Output,
            RAD_PER_S2,
            FREE,
            format!("{jn} angular acceleration, from the state derivative"),
            Field::AngularAcceleration(j),
        );
        b.real(
            format!("{jn}.torque"),
            Output,
            N_M,
            FREE,
            format!("Net muscle torque at the {jn}"),
            Field::Torque(j),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        b.real(
            format!("hand.{c}"),
            Output,
            M,
            FREE,
            format!("Hand position, {c}"),
            Field::Hand(k),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        b.real(
            format!("hand.velocity.{c}"),
            Output,
            M_PER_S,
            FREE,
            format!("Hand velocity, {c} (exact, from the state)"),
            Field::HandVelocity(k),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        b.real(
            format!("hand.acceleration.{c}"),
            Output,
            M_PER_S2,
            FREE,
            format!("Hand acceleration, {c} (exact, from the state derivative)"),
            Field::HandAcceleration(k),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        b.real(
            format!("hand.force.{c}"),
            Output,
            N,
            FREE,
            format!(
                "Force the hand exerts on the isometric constraint, {c} (0 when the hand is free)"
            ),
            Field::HandForce(k),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        b.real(
            format!("hand.force_derivative.{c}"),
            Output,
            N_PER_S,
            FREE,
            format!("Time derivative of the isometric hand force, {c} (exact)"),
            Field::HandForceDerivative(k),
        );
    }
    for (k, c) in XY.iter().enumerate() {
        b.real(
            format!("hand.force_second_derivative.{c}"),
            Output,
            N_PER_S2,
            FREE,
            format!("Second time derivative of the isometric hand force, {c} (exact)"),
            Field::HandForceSecondDerivative(k),
        );
    }
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        b.real(
            format!("{m}.length"),
            Output,
            M,
            FREE,
            format!("Length of the {m}"),
            Field::MuscleLength(i),
        );
        b.real(
            format!("{m}.velocity"),
            Output,
            M_PER_S,
            FREE,
            format!("Lengthening velocity of the {m} (lengthening > 0)"),
            Field::MuscleVelocity(i),
        );
        b.real(
            format!("{m}.activation"),
            Output,
            M,
            FREE,
            format!("Activation A = [l(t-d) - lambda + mu dl/dt(t-d)]+ of the {m}"),
            Field::MuscleActivation(i),
        );
        b.real(
            format!("{m}.force"),
            Output,
            N,
            FREE,
            format!("Total force of the {m} (active + passive, never negative)"),
            Field::MuscleForce(i),
        );
    }

    // Calculated parameters.
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        b.real(
            format!("{m}.equilibrium_lambda"),
            CalculatedParameter,
            M,
            FREE,
            format!("λ of the {m} in the set that holds the initial posture at rest with the chosen co-contraction"),
            Field::EquilibriumLambda(i),
        );
    }

    // Parameters: segments.
    for (s, sn) in ["upper_arm", "forearm"].iter().enumerate() {
        let src = "[chosen: Gribble's two-joint arm code]";
        b.param(
            format!("{sn}.length"),
            M,
            format!("Length of the {sn} {src}"),
            Field::Segment(s, SegmentField::Length),
        );
        b.param(
            format!("{sn}.mass"),
            KG,
            format!("Mass of the {sn} {src}"),
            Field::Segment(s, SegmentField::Mass),
        );
        b.param(
            format!("{sn}.com_distance"),
            M,
            format!("Distance of the {sn}'s centre of mass from its proximal joint {src}"),
            Field::Segment(s, SegmentField::ComDistance),
        );
        b.param(
            format!("{sn}.inertia"),
            KG_M2,
            format!("Moment of inertia of the {sn} about its centre of mass {src}"),
            Field::Segment(s, SegmentField::Inertia),
        );
    }
    // Muscles.
    for (i, m) in MUSCLE_NAMES.iter().enumerate() {
        b.param(
            format!("{m}.rho"),
            N,
            format!("Force scale ρ of the {m} [paper]"),
            Field::Rho(i),
        );
        b.param(
            format!("{m}.passive_stiffness"),
            N_PER_M,
            format!("Passive stiffness k of the {m} [paper]"),
            Field::PassiveStiffness(i),
        );
        b.param(
            format!("{m}.rest_length"),
            M,
            format!("Length of the {m} at the reference posture, also its slack length [chosen]"),
            Field::RestLength(i),
        );
        for (j, jn) in JOINT_NAMES.iter().enumerate() {
            match b.defaults.muscles[i].path[j] {
                JointPath::None => {}
                JointPath::Pulley { .. } => b.param(
                    format!("{m}.{jn}.radius"),
                    M,
                    format!("Constant moment arm (pulley radius) of the {m} at the {jn} [paper]"),
                    Field::PathRadius(i, j),
                ),
                JointPath::Straight { .. } => {
                    b.param(
                        format!("{m}.{jn}.origin_distance"),
                        M,
                        format!("Distance a of the {m}'s origin from the {jn} [chosen]"),
                        Field::PathOrigin(i, j),
                    );
                    b.param(
                        format!("{m}.{jn}.insertion_distance"),
                        M,
                        format!("Distance b of the {m}'s insertion from the {jn} [chosen]"),
                        Field::PathInsertion(i, j),
                    );
                    b.param(
                        format!("{m}.{jn}.origin_angle"),
                        RAD,
                        format!("Direction θ of the {m}'s origin at the {jn}: interior angle θ − q [chosen]"),
                        Field::PathOriginAngle(i, j),
                    );
                }
            }
        }
    }
    // The shared muscle law.
    b.param(
        "muscle.c".into(),
        PER_M,
        "Exponential shape c of the force law (0.112 /mm) [paper]".into(),
        Field::LawC,
    );
    b.param(
        "muscle.mu".into(),
        S,
        "Velocity sensitivity μ of the reflex [paper]".into(),
        Field::LawMu,
    );
    b.param(
        "muscle.reflex_delay".into(),
        S,
        "Reflex delay d of length and velocity feedback [paper]; 0 or at least integration.step"
            .into(),
        Field::ReflexDelay,
    );
    b.param(
        "muscle.force_time_constant".into(),
        S,
        "Time constant of the critically damped force development filter [paper]".into(),
        Field::ForceTimeConstant,
    );
    let fv_units = [ONE, ONE, ONE, S_PER_M];
    for (k, unit) in fv_units.into_iter().enumerate() {
        b.param(
            format!("muscle.force_velocity.f{}", k + 1),
            unit,
            "Force-velocity factor on the active force, f = f1 + f2 atan(f3 + f4 dl/dt), dl/dt the lengthening velocity in m/s [chosen: Gribble et al. 1998's arm model]".into(),
            Field::ForceVelocity(k),
        );
    }
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        b.param(
            format!("{jn}.viscosity"),
            N_M_S_PER_RAD,
            format!("Passive tissue viscosity at the {jn} [chosen]"),
            Field::JointViscosity(j),
        );
    }
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        b.param(
            format!("reference_posture.{jn}"),
            RAD,
            format!("{jn} angle at which muscles have their rest lengths [chosen]"),
            Field::ReferencePosture(j),
        );
    }
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        b.param(
            format!("initial.{jn}.angle"),
            RAD,
            format!("Initial {jn} angle (ignored in isometric mode)"),
            Field::InitialAngle(j),
        );
        b.param(
            format!("initial.{jn}.velocity"),
            RAD_PER_S,
            format!("Initial {jn} angular velocity"),
            Field::InitialVelocity(j),
        );
    }
    b.param(
        "cocontraction".into(),
        M,
        "Co-contraction of the initial λ set: each muscle's activation if λ = length − cocontraction [chosen]"
            .into(),
        Field::Cocontraction,
    );
    b.push(
        "isometric".into(),
        VarType::Boolean,
        Parameter,
        None,
        FREE,
        "Isometric mode: the hand is held at isometric.hand.x/y".into(),
        Field::Isometric,
    );
    for (k, c) in XY.iter().enumerate() {
        b.param(
            format!("isometric.hand.{c}"),
            M,
            format!("Held hand position in isometric mode, {c}"),
            Field::IsometricHand(k),
        );
    }
    b.param(
        "integration.step".into(),
        S,
        "Longest internal integration step: doStep takes equal internal steps no longer than this (second-order Adams-Bashforth, one evaluation per step)"
            .into(),
        Field::IntegrationStep,
    );
    b.vars
}

/// The table, built once.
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
    table().iter().find(|v| v.name == name)
}

fn segment(p: &Parameters, s: usize) -> &crate::model::params::Segment {
    if s == 0 {
        &p.upper_arm
    } else {
        &p.forearm
    }
}

/// The value of a parameter field (Booleans as 0/1); `None` for other fields
/// or a path field that does not apply to the muscle.
pub fn parameter_value(p: &Parameters, field: Field) -> Option<f64> {
    use SegmentField::*;
    Some(match field {
        Field::Segment(s, f) => {
            let seg = segment(p, s);
            match f {
                Length => seg.length,
                Mass => seg.mass,
                ComDistance => seg.com_distance,
                Inertia => seg.inertia,
            }
        }
        Field::Rho(i) => p.muscles[i].rho,
        Field::PassiveStiffness(i) => p.muscles[i].passive_stiffness,
        Field::RestLength(i) => p.muscles[i].rest_length,
        Field::PathOrigin(i, j) => match p.muscles[i].path[j] {
            JointPath::Straight { origin, .. } => origin,
            _ => return None,
        },
        Field::PathInsertion(i, j) => match p.muscles[i].path[j] {
            JointPath::Straight { insertion, .. } => insertion,
            _ => return None,
        },
        Field::PathOriginAngle(i, j) => match p.muscles[i].path[j] {
            JointPath::Straight { origin_angle, .. } => origin_angle,
            _ => return None,
        },
        Field::PathRadius(i, j) => match p.muscles[i].path[j] {
            JointPath::Pulley { radius } => radius,
            _ => return None,
        },
        Field::LawC => p.law.c,
        Field::LawMu => p.law.mu,
        Field::ReflexDelay => p.law.reflex_delay,
        Field::ForceTimeConstant => p.law.force_time_constant,
        Field::ForceVelocity(k) => p.law.force_velocity[k],
        Field::JointViscosity(j) => p.joint_viscosity[j],
        Field::ReferencePosture(j) => p.reference_posture[j],
        Field::InitialAngle(j) => p.initial_angles[j],
        Field::InitialVelocity(j) => p.initial_velocities[j],
        Field::Cocontraction => p.cocontraction,
        Field::Isometric => p.isometric.enabled as u8 as f64,
        Field::IsometricHand(k) => p.isometric.hand[k],
        Field::IntegrationStep => p.integration_step,
        _ => return None,
    })
}

/// Writes a parameter field. Returns `false` for fields that are not
/// parameters of this muscle layout.
pub fn set_parameter(p: &mut Parameters, field: Field, v: f64) -> bool {
    use SegmentField::*;
    let slot: &mut f64 = match field {
        Field::Segment(s, f) => {
            let seg = if s == 0 {
                &mut p.upper_arm
            } else {
                &mut p.forearm
            };
            match f {
                Length => &mut seg.length,
                Mass => &mut seg.mass,
                ComDistance => &mut seg.com_distance,
                Inertia => &mut seg.inertia,
            }
        }
        Field::Rho(i) => &mut p.muscles[i].rho,
        Field::PassiveStiffness(i) => &mut p.muscles[i].passive_stiffness,
        Field::RestLength(i) => &mut p.muscles[i].rest_length,
        Field::PathOrigin(i, j) => match &mut p.muscles[i].path[j] {
            JointPath::Straight { origin, .. } => origin,
            _ => return false,
        },
        Field::PathInsertion(i, j) => match &mut p.muscles[i].path[j] {
            JointPath::Straight { insertion, .. } => insertion,
            _ => return false,
        },
        Field::PathOriginAngle(i, j) => match &mut p.muscles[i].path[j] {
            JointPath::Straight { origin_angle, .. } => origin_angle,
            _ => return false,
        },
        Field::PathRadius(i, j) => match &mut p.muscles[i].path[j] {
            JointPath::Pulley { radius } => radius,
            _ => return false,
        },
        Field::LawC => &mut p.law.c,
        Field::LawMu => &mut p.law.mu,
        Field::ReflexDelay => &mut p.law.reflex_delay,
        Field::ForceTimeConstant => &mut p.law.force_time_constant,
        Field::ForceVelocity(k) => &mut p.law.force_velocity[k],
        Field::JointViscosity(j) => &mut p.joint_viscosity[j],
        Field::ReferencePosture(j) => &mut p.reference_posture[j],
        Field::InitialAngle(j) => &mut p.initial_angles[j],
        Field::InitialVelocity(j) => &mut p.initial_velocities[j],
        Field::Cocontraction => &mut p.cocontraction,
        Field::Isometric => {
            p.isometric.enabled = v != 0.0;
            return true;
        }
        Field::IsometricHand(k) => &mut p.isometric.hand[k],
        Field::IntegrationStep => &mut p.integration_step,
        _ => return false,
    };
    *slot = v;
    true
}

/// The value of an input field.
pub fn input_value(u: &Inputs, field: Field) -> Option<f64> {
    match field {
        Field::Lambda(i) => Some(u.lambda[i]),
        Field::ExternalForce(k) => Some(u.hand_force[k]),
        _ => None,
    }
}

/// Writes an input field; `false` if the field is not an input.
pub fn set_input(u: &mut Inputs, field: Field, v: f64) -> bool {
    match field {
        Field::Lambda(i) => u.lambda[i] = v,
        Field::ExternalForce(k) => u.hand_force[k] = v,
        _ => return false,
    }
    true
}

/// The value of an output field.
pub fn output_value(o: &Outputs, field: Field) -> Option<f64> {
    Some(match field {
        Field::Angle(j) => o.angle[j],
        Field::AngularVelocity(j) => o.angular_velocity[j],
        Field::AngularAcceleration(j) => o.angular_acceleration[j],
        Field::Torque(j) => o.torque[j],
        Field::Hand(k) => o.hand[k],
        Field::HandVelocity(k) => o.hand_velocity[k],
        Field::HandAcceleration(k) => o.hand_acceleration[k],
        Field::HandForce(k) => o.hand_force[k],
        Field::HandForceDerivative(k) => o.hand_force_derivative[k],
        Field::HandForceSecondDerivative(k) => o.hand_force_second_derivative[k],
        Field::MuscleLength(i) => o.muscle_length[i],
        Field::MuscleVelocity(i) => o.muscle_velocity[i],
        Field::MuscleActivation(i) => o.muscle_activation[i],
        Field::MuscleForce(i) => o.muscle_force[i],
        _ => return None,
    })
}

/// Whether an output follows from the state alone (the fields of
/// [`crate::model::Simulator::state_outputs`]).
pub fn follows_from_state(field: Field) -> bool {
    matches!(
        field,
        Field::Angle(_)
            | Field::AngularVelocity(_)
            | Field::Torque(_)
            | Field::Hand(_)
            | Field::HandVelocity(_)
            | Field::MuscleLength(_)
            | Field::MuscleVelocity(_)
            | Field::MuscleForce(_)
    )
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

/// Why a parameter could not be set by name.
#[derive(Clone, Debug, PartialEq)]
pub enum SettingError {
    /// No variable has this name; the closest parameter names, best first.
    Unknown {
        name: String,
        closest: Vec<&'static str>,
    },
    /// The variable exists but is not a parameter (an input, an output, ...).
    NotAParameter { name: String },
    /// Not finite, or outside the declared range (the FMU's own message).
    OutOfRange {
        name: String,
        value: f64,
        range: String,
    },
    /// `NAME=VALUE` could not be read.
    Syntax(String),
}

impl std::fmt::Display for SettingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SettingError::Unknown { name, closest } => {
                write!(f, "unknown parameter `{name}`")?;
                if !closest.is_empty() {
                    write!(f, "; closest: {}", closest.join(", "))?;
                }
                Ok(())
            }
            SettingError::NotAParameter { name } => write!(
                f,
                "`{name}` is not a parameter (only parameters can be set; inputs are driven by the run)"
            ),
            SettingError::OutOfRange { name, value, range } => {
                if value.is_finite() {
                    write!(f, "{name} = {value} is outside its range {range}")
                } else {
                    write!(f, "{name} = {value} is not finite")
                }
            }
            SettingError::Syntax(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for SettingError {}

/// The parameter names closest to `name` (edit distance, at most `n`).
pub fn closest_parameter_names(name: &str, n: usize) -> Vec<&'static str> {
    let mut scored: Vec<(usize, &'static str)> = table()
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .map(|v| (strsim::levenshtein(name, &v.name), v.name.as_str()))
        .collect();
    scored.sort();
    scored.into_iter().take(n).map(|(_, s)| s).collect()
}

/// Reads `NAME=VALUE` (Booleans as true/false or 1/0).
pub fn parse_setting(text: &str) -> Result<(String, f64), SettingError> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| SettingError::Syntax(format!("`{text}` is not NAME=VALUE")))?;
    let (name, value) = (name.trim(), value.trim());
    let number = match value {
        "true" => Ok(1.0),
        "false" => Ok(0.0),
        v => v.parse::<f64>(),
    }
    .map_err(|_| SettingError::Syntax(format!("{name}: `{value}` is not a number")))?;
    Ok((name.to_string(), number))
}

/// Sets the parameter called `name`, with the checks fmi2SetReal makes:
/// the name must be a parameter of the table, the value finite and inside
/// its declared range. On error `p` is unchanged.
pub fn set_parameter_by_name(
    p: &mut Parameters,
    name: &str,
    value: f64,
) -> Result<&'static Variable, SettingError> {
    let v = by_name(name).ok_or_else(|| SettingError::Unknown {
        name: name.to_string(),
        closest: closest_parameter_names(name, 3),
    })?;
    if v.causality != Causality::Parameter {
        return Err(SettingError::NotAParameter {
            name: name.to_string(),
        });
    }
    if !v.in_range(value) {
        return Err(SettingError::OutOfRange {
            name: name.to_string(),
            value,
            range: v.range_text(),
        });
    }
    set_parameter(p, v.field, value);
    Ok(v)
}

/// The parameters whose values in `p` differ from the defaults, in table
/// order, with their values (for reports).
pub fn non_default_parameters(p: &Parameters) -> Vec<(&'static Variable, f64)> {
    let d = Parameters::default();
    table()
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| {
            let x = parameter_value(p, v.field)?;
            (parameter_value(&d, v.field) != Some(x)).then_some((v, x))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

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
