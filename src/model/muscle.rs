//! The λ-model muscle law: activation, steady-state force, force–velocity,
//! passive elasticity.

use super::kernels;
use super::params::{Muscle, MuscleLaw, MUSCLE_COUNT};

/// Activation A = [l(t−d) − λ + μ l̇(t−d)]⁺ (m).
#[inline(always)]
pub fn activation(law: &MuscleLaw, delayed_length: f64, delayed_velocity: f64, lambda: f64) -> f64 {
    excitation(law, delayed_length, delayed_velocity, lambda).max(0.0)
}

/// l(t−d) − λ + μ l̇(t−d) (m): the activation before it is cut at zero,
/// which tells how far an inactive muscle is from its threshold.
#[inline(always)]
pub fn excitation(law: &MuscleLaw, delayed_length: f64, delayed_velocity: f64, lambda: f64) -> f64 {
    delayed_length - lambda + law.mu * delayed_velocity
}

/// Steady-state active force M̃ = ρ (exp(c A) − 1) (N).
#[inline]
pub fn steady_force(law: &MuscleLaw, m: &Muscle, activation: f64) -> f64 {
    m.rho * (law.c * activation).exp_m1()
}

/// [`steady_force`] of the six muscles at once (one vectorized expm1).
#[inline(always)]
pub fn steady_forces(
    law: &MuscleLaw,
    muscles: &[Muscle; MUSCLE_COUNT],
    activation: &[f64; MUSCLE_COUNT],
) -> [f64; MUSCLE_COUNT] {
    let e = kernels::expm1_6(activation.map(|a| law.c * a));
    std::array::from_fn(|i| muscles[i].rho * e[i])
}

/// Force–velocity factor f(l̇) = f1 + f2 atan(f3 + f4 l̇), l̇ the lengthening
/// velocity (m/s, lengthening positive).
#[inline]
pub fn force_velocity(law: &MuscleLaw, velocity: f64) -> f64 {
    let [f1, f2, _, _] = law.force_velocity;
    f1 + f2 * kernels::atan(force_velocity_argument(law, velocity))
}

/// [`force_velocity`] of the six muscles at once (one vectorized atan).
#[inline(always)]
pub fn force_velocities(law: &MuscleLaw, velocity: &[f64; MUSCLE_COUNT]) -> [f64; MUSCLE_COUNT] {
    let [f1, f2, _, _] = law.force_velocity;
    kernels::atan6(velocity.map(|v| force_velocity_argument(law, v))).map(|a| f1 + f2 * a)
}

/// f3 + f4 l̇, the force–velocity law's argument of atan (written once for
/// [`force_velocity`] and [`force_velocities`]).
#[inline(always)]
fn force_velocity_argument(law: &MuscleLaw, velocity: f64) -> f64 {
    let [_, _, f3, f4] = law.force_velocity;
    f3 + f4 * velocity
}

/// df/dl̇ (s/m): the intrinsic damping the force–velocity law gives per
/// newton of developed force.
#[inline]
pub fn force_velocity_slope(law: &MuscleLaw, velocity: f64) -> f64 {
    let [_, f2, f3, f4] = law.force_velocity;
    let x = f3 + f4 * velocity;
    f2 * f4 / (1.0 + x * x)
}

/// Passive elastic force k (l − l_slack)⁺, slack at the reference posture.
#[inline(always)]
pub fn passive_force(m: &Muscle, length: f64) -> f64 {
    m.passive_stiffness * (length - m.rest_length).max(0.0)
}

/// Total muscle force: developed force scaled by force–velocity, plus passive;
/// never negative because a muscle cannot push.
#[inline]
pub fn total_force(law: &MuscleLaw, m: &Muscle, developed: f64, length: f64, velocity: f64) -> f64 {
    total_force_with(m, developed, force_velocity(law, velocity), length)
}

/// [`total_force`] with the force–velocity factor `fv` already worked out
/// (by [`force_velocities`], for the six muscles at once).
#[inline(always)]
pub fn total_force_with(m: &Muscle, developed: f64, fv: f64, length: f64) -> f64 {
    (developed * fv + passive_force(m, length)).max(0.0)
}
