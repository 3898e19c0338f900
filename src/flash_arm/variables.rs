//! FlashArm's table of FMI variables: the one source of its
//! modelDescription.xml, value references, start values, ranges and
//! documentation, built with the same machinery as LambdaArm's
//! ([`crate::fmi::table::Declare`], one value-reference counter).

use std::sync::OnceLock;

use crate::fmi::table::{range, Declare};
use crate::fmi::variable::Unit;
use crate::model::flash::{Inputs, Outputs, Parameters, ANGLE_RANGE, ENTRY_NAMES};
use crate::model::params::JOINT_NAMES;
use crate::variables::{
    declare_arm_outputs, declare_hand_force, declare_initial_state, declare_integration_step,
    declare_segments, declare_time, segment_place, ArmKinematics, ArmOutput, SegmentField,
    N_M_S_PER_RAD, RAD, RAD_PER_S,
};

/// N m/rad, the unit of joint stiffness (LambdaArm has none).
pub const N_M_PER_RAD: Unit = Unit {
    name: "N.m/rad",
    kg: 1,
    m: 2,
    s: -2,
    rad: -1,
};

/// What a variable of FlashArm reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Field {
    Time,
    EquilibriumAngle(usize),
    EquilibriumVelocity(usize),
    ExternalForce(usize),
    /// The arm's kinematic outputs, as LambdaArm has them.
    Arm(ArmOutput),
    Segment(usize, SegmentField),
    /// K_ij: torque at joint i per rad of joint j's displacement.
    Stiffness(usize, usize),
    /// B_ij, laid out like K.
    Viscosity(usize, usize),
    InitialAngle(usize),
    InitialVelocity(usize),
    IntegrationStep,
}

/// One FMI variable of FlashArm.
pub type Variable = crate::fmi::variable::Variable<Field>;

/// Where a parameter field lives in `p`, for reading
/// (`parameter_place!(p, field)`) and writing (`parameter_place!(p, field,
/// mut)`): each parameter's place written once.
macro_rules! parameter_place {
    ($p:ident, $field:expr $(, $m:tt)?) => {
        match $field {
            Field::Segment(s, f) => Some(segment_place!($p, s, f $(, $m)?)),
            Field::Stiffness(i, j) => Some(& $($m)? $p.stiffness[i][j]),
            Field::Viscosity(i, j) => Some(& $($m)? $p.viscosity[i][j]),
            Field::InitialAngle(j) => Some(& $($m)? $p.initial_angles[j]),
            Field::InitialVelocity(j) => Some(& $($m)? $p.initial_velocities[j]),
            Field::IntegrationStep => Some(& $($m)? $p.integration_step),
            _ => None,
        }
    };
}

/// The value of a parameter field; `None` for other fields.
pub fn parameter_value(p: &Parameters, field: Field) -> Option<f64> {
    parameter_place!(p, field).copied()
}

/// Writes a parameter field; `false` if the field is not a parameter.
pub fn set_parameter(p: &mut Parameters, field: Field, v: f64) -> bool {
    parameter_place!(p, field, mut).map(|x| *x = v).is_some()
}

/// The number of an input field among FlashArm's inputs: the equilibrium
/// angles, their velocities, then the hand force's x and y.
#[inline]
pub fn input_index(field: Field) -> Option<usize> {
    match field {
        Field::EquilibriumAngle(j) => Some(j),
        Field::EquilibriumVelocity(j) => Some(2 + j),
        Field::ExternalForce(k) => Some(4 + k),
        _ => None,
    }
}

/// How many inputs [`input_index`] numbers.
pub const INPUT_COUNT: usize = 6;

/// Where input number `i` of [`input_index`] lives.
#[inline]
pub fn input_at_mut(u: &mut Inputs, i: usize) -> &mut f64 {
    match i {
        0 | 1 => &mut u.angle[i],
        2 | 3 => &mut u.velocity[i - 2],
        _ => &mut u.hand_force[i - 4],
    }
}

/// Input number `i` of [`input_index`].
#[inline]
pub fn input_at(u: &Inputs, i: usize) -> f64 {
    match i {
        0 | 1 => u.angle[i],
        2 | 3 => u.velocity[i - 2],
        _ => u.hand_force[i - 4],
    }
}

pub fn input_value(u: &Inputs, field: Field) -> Option<f64> {
    input_index(field).map(|i| input_at(u, i))
}

/// The number of an output field among FlashArm's outputs: the arm's
/// kinematics, numbered as LambdaArm numbers them ([`ArmOutput::number`]).
#[inline]
pub fn output_index(field: Field) -> Option<usize> {
    match field {
        Field::Arm(a) => Some(a.number()),
        _ => None,
    }
}

/// Output number `n` of [`output_index`]; NaN past the last.
#[inline(always)]
pub fn output_at(o: &Outputs, n: usize) -> f64 {
    o.kinematic_at(n)
}

pub fn output_value(o: &Outputs, field: Field) -> Option<f64> {
    output_index(field).map(|n| output_at(o, n))
}

/// The inputs' start values: the equilibrium at the initial posture, at
/// rest, no force, so an FMU left alone stays still.
pub fn default_inputs() -> Inputs {
    Inputs::at_rest(Parameters::default().initial_angles)
}

/// An input's start value: the equilibrium at the initial posture, at rest,
/// no force.
fn input_start(p: &Parameters, field: Field) -> f64 {
    input_value(&Inputs::at_rest(p.initial_angles), field).unwrap_or(0.0)
}

/// FlashArm's variables, each declared once. Parameter ranges: what a
/// human arm and the integrator allow, wide enough for any study, refused
/// outside by the FMU's set functions.
fn build() -> Vec<Variable> {
    let mut d = Declare::new(Parameters::default(), parameter_value, input_start);
    declare_time(&mut d, Field::Time);

    // Inputs: the equilibrium trajectory (angle and velocity), a hand force.
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        d.input(
            format!("equilibrium.{jn}.angle"),
            RAD,
            range(ANGLE_RANGE.0, ANGLE_RANGE.1),
            format!("Equilibrium {jn} angle q_eq of the stiffness K (start: the initial posture)"),
            Field::EquilibriumAngle(j),
        );
    }
    for (j, jn) in JOINT_NAMES.iter().enumerate() {
        d.input(
            format!("equilibrium.{jn}.velocity"),
            RAD_PER_S,
            range(-100.0, 100.0),
            format!(
                "Equilibrium {jn} angular velocity dq_eq/dt of the viscosity B: an input of its own, \
                 not the derivative of equilibrium.{jn}.angle"
            ),
            Field::EquilibriumVelocity(j),
        );
    }
    declare_hand_force(&mut d, Field::ExternalForce);

    // Outputs: the same names as LambdaArm's.
    declare_arm_outputs(
        &mut d,
        |jn| format!("Joint torque at the {jn}, K (q_eq - q) + B (dq_eq/dt - dq/dt)"),
        Field::Arm,
    );

    // Parameters: the segments (LambdaArm's), K, B, the start, the step.
    declare_segments(
        &mut d,
        "[chosen: Gribble's two-joint arm code, as LambdaArm]",
        Field::Segment,
    );
    // Hundreds of times the measured human values either way; negative
    // entries are allowed for studies of unstable or curl fields.
    for (matrix, unit, symbol, r, per, src) in [
        (
            "stiffness",
            N_M_PER_RAD,
            "K",
            range(-1e4, 1e4),
            "displacement",
            "[chosen: Shadmehr & Mussa-Ivaldi 1994, from measured human arm stiffness]",
        ),
        (
            "viscosity",
            N_M_S_PER_RAD,
            "B",
            range(-1e3, 1e3),
            "velocity difference",
            "[chosen: Shadmehr & Mussa-Ivaldi 1994]",
        ),
    ] {
        for i in 0..2 {
            for j in 0..2 {
                let field = if matrix == "stiffness" {
                    Field::Stiffness(i, j)
                } else {
                    Field::Viscosity(i, j)
                };
                d.parameter(
                    format!("{matrix}.{}", ENTRY_NAMES[i][j]),
                    unit,
                    r,
                    format!(
                        "{symbol}{}{}: {} torque per unit {jn} {per} from the equilibrium {src}",
                        i + 1,
                        j + 1,
                        JOINT_NAMES[i],
                        jn = JOINT_NAMES[j],
                    ),
                    field,
                );
            }
        }
    }
    declare_initial_state(
        &mut d,
        |_| range(ANGLE_RANGE.0, ANGLE_RANGE.1),
        "[chosen: LambdaArm's start posture]",
        Field::InitialAngle,
        Field::InitialVelocity,
    );
    declare_integration_step(
        &mut d,
        "Fixed internal integration step (RK4); doStep sub-steps with steps no longer than this",
        Field::IntegrationStep,
    );
    d.finish()
}

/// The table, built once.
pub fn table() -> &'static [Variable] {
    static TABLE: OnceLock<Vec<Variable>> = OnceLock::new();
    TABLE.get_or_init(build)
}

/// Every unit the table uses, in order of first use, for UnitDefinitions.
pub fn units() -> &'static [Unit] {
    static UNITS: OnceLock<Vec<Unit>> = OnceLock::new();
    UNITS.get_or_init(|| {
        let mut out: Vec<Unit> = Vec::new();
        for u in table().iter().filter_map(|v| v.unit) {
            if !out.contains(&u) {
                out.push(u);
            }
        }
        out
    })
}

/// Looks a variable up by name.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    crate::fmi::table::by_name::<crate::FlashArm>(name)
}
