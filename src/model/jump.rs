//! The six muscles' part of the jump criterion ([`super::sim`]'s
//! `Simulator::rebased`, whose comment derives the bound): the previous
//! derivative's force rates re-based onto the new λ, whether a change is
//! beyond the linearization, and the bound's torque.
//!
//! Two builds of the same operations in the same order: [`MuscleJump::terms`]
//! in plain Rust (the baseline), and [`MuscleJump::terms_wide`] in AVX
//! intrinsics for the AVX2 and FMA build of the step, where the compiler
//! kept the plain loop scalar, with a branch per select (the re-basing and
//! its bound took about 340 instructions a step, 160 now: docs/
//! performance.md, issue 16). Both give the same bits (the test below, on
//! random inputs).

use super::params::{MuscleLaw, Parameters, MUSCLE_COUNT};

/// The largest c |Δλ| the re-basing linearizes across: beyond it (a λ
/// change of more than 1/c, about 9 mm at the default c) the step restarts
/// whatever the bound says, and the bound's series for e^x needs x ≤ 1.
pub(super) const LARGEST_LINEARIZED_CHANGE: f64 = 1.0;

/// e − 5/2, rounded up: e^x − 1 − x ≤ x² (1/2 + this x) for 0 ≤ x ≤ 1 (the
/// series' remainder).
const KEPT_ON_CUBIC: f64 = 0.2183;

/// e − 2, rounded up: e^x − 1 ≤ x (1 + this x) for 0 ≤ x ≤ 1.
const SWITCHED_ON_SQUARE: f64 = 0.7183;

/// What the criterion takes from the parameters, worked out once per
/// simulator (derived from them, never serialized).
#[derive(Clone, Copy, Debug)]
pub(super) struct JumpConstants {
    /// Each muscle's ρ (N).
    rho: [f64; MUSCLE_COUNT],
    /// c (1/m), τ² (s²) of the force filter, and the force–velocity
    /// factor's largest value f1 + |f2| π/2.
    c: f64,
    tau2: f64,
    largest_force_velocity: f64,
}

impl JumpConstants {
    pub(super) fn new(p: &Parameters) -> JumpConstants {
        JumpConstants::of(&p.law, std::array::from_fn(|i| p.muscles[i].rho))
    }

    fn of(law: &MuscleLaw, rho: [f64; MUSCLE_COUNT]) -> JumpConstants {
        let [f1, f2, _, _] = law.force_velocity;
        JumpConstants {
            rho,
            c: law.c,
            tau2: law.force_time_constant * law.force_time_constant,
            largest_force_velocity: f1.abs() + f2.abs() * std::f64::consts::FRAC_PI_2,
        }
    }
}

/// What the criterion takes from one step, per muscle.
pub(super) struct MuscleJump<'a> {
    /// λ at the step's start, and where the previous step's ramp ended.
    pub lambda: &'a [f64; MUSCLE_COUNT],
    pub end_lambda: &'a [f64; MUSCLE_COUNT],
    /// The reflex drive at the step's start, with `lambda`: the activation
    /// before its cut at zero, the activation and the steady force M̃.
    pub excitation: &'a [f64; MUSCLE_COUNT],
    pub activation: &'a [f64; MUSCLE_COUNT],
    pub target: &'a [f64; MUSCLE_COUNT],
    pub moment_arm: &'a [[f64; 2]; MUSCLE_COUNT],
    /// The previous derivative's force rates Ṁ.
    pub force_rate: &'a [f64; MUSCLE_COUNT],
}

/// The criterion's per-muscle results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct JumpTerms {
    /// `force_rate` re-based onto `lambda`.
    pub force_rate: [f64; MUSCLE_COUNT],
    /// Whether some c |Δλ| exceeds [`LARGEST_LINEARIZED_CHANGE`].
    pub beyond_linear: bool,
    /// Σ (|r₁| + |r₂|) f_max e over the muscles, in their order (N m).
    pub torque: f64,
}

impl MuscleJump<'_> {
    /// The terms in plain Rust. A muscle whose λ did not change adds exact
    /// zeros (its slope times 0, and a missed force of 0).
    #[inline(always)]
    pub(super) fn terms(&self, k: &JumpConstants) -> JumpTerms {
        let (c, tau2, largest_force_velocity) = (k.c, k.tau2, k.largest_force_velocity);
        let mut force_rate = *self.force_rate;
        let mut contribution = [0.0; MUSCLE_COUNT];
        let mut beyond_linear = false;
        for i in 0..MUSCLE_COUNT {
            let delta = self.lambda[i] - self.end_lambda[i];
            let x = c * delta.abs();
            beyond_linear |= x > LARGEST_LINEARIZED_CHANGE;
            let (a, target, rho) = (self.activation[i], self.target[i], k.rho[i]);
            let active = a > 0.0;
            let slope = c * (target + rho);
            force_rate[i] -= if active { slope * delta / tau2 } else { 0.0 };
            let kept_on = (target + rho) * x * x * (0.5 + KEPT_ON_CUBIC * x);
            let switched_off = slope * delta.abs();
            // Off now, its activation with the previous λ was
            // excitation + Δλ (0 < it ≤ Δλ when it was on).
            let x_before = c * (self.excitation[i] + delta).max(0.0);
            let switched_on = rho * x_before * (1.0 + SWITCHED_ON_SQUARE * x_before);
            let on = if a + delta >= 0.0 {
                kept_on
            } else {
                switched_off
            };
            let off = if delta > 0.0 { switched_on } else { 0.0 };
            let missed = if active { on } else { off };
            let r = self.moment_arm[i];
            contribution[i] = (r[0].abs() + r[1].abs()) * largest_force_velocity * missed;
        }
        JumpTerms {
            force_rate,
            beyond_linear,
            torque: contribution.iter().fold(0.0, |sum, c| sum + c),
        }
    }

    /// [`MuscleJump::terms`] in AVX: muscles 0–3 in one register, 4–5 in
    /// the low half of another (its high half zero, whose results are
    /// dropped). The same IEEE operations on each muscle, no fused
    /// multiply–add, every comparison ordered and quiet as Rust's (false on
    /// NaN), `max(v, 0)` giving 0 for a NaN v as `f64::max` does, and the
    /// torque summed in muscle order: the same bits.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    pub(super) fn terms_wide(&self, constants: &JumpConstants) -> JumpTerms {
        use std::arch::x86_64::*;
        let k = Constants {
            c: _mm256_set1_pd(constants.c),
            tau2: _mm256_set1_pd(constants.tau2),
            largest_force_velocity: _mm256_set1_pd(constants.largest_force_velocity),
        };
        let low = |a: &[f64; MUSCLE_COUNT]| {
            // SAFETY: elements 0–3 of a six-element array.
            unsafe { _mm256_loadu_pd(a.as_ptr()) }
        };
        let high = |a: &[f64; MUSCLE_COUNT]| {
            // SAFETY: elements 4–5 of a six-element array.
            _mm256_zextpd128_pd256(unsafe { _mm_loadu_pd(a.as_ptr().add(4)) })
        };
        let sign = _mm256_set1_pd(-0.0);
        // |r₁| + |r₂| per muscle: the arms lie muscle by muscle, two by two.
        let arms = self.moment_arm.as_ptr().cast::<f64>();
        // SAFETY: the twelve arms lie contiguous in `[[f64; 2]; 6]`.
        let (r01, r23, r45) = unsafe {
            (
                _mm256_loadu_pd(arms),
                _mm256_loadu_pd(arms.add(4)),
                _mm256_loadu_pd(arms.add(8)),
            )
        };
        let (r01, r23, r45) = (
            _mm256_andnot_pd(sign, r01),
            _mm256_andnot_pd(sign, r23),
            _mm256_andnot_pd(sign, r45),
        );
        // [r0 + r0', r2 + r2', r1 + r1', r3 + r3'], put in order.
        let arm_low = _mm256_permute4x64_pd::<0b11_01_10_00>(_mm256_hadd_pd(r01, r23));
        let r45 = _mm_hadd_pd(_mm256_castpd256_pd128(r45), _mm256_extractf128_pd::<1>(r45));
        let arm_high = _mm256_zextpd128_pd256(r45);
        let first = k.block(
            &Lanes {
                lambda: low(self.lambda),
                end_lambda: low(self.end_lambda),
                excitation: low(self.excitation),
                activation: low(self.activation),
                target: low(self.target),
                rho: low(&constants.rho),
                arm: arm_low,
                force_rate: low(self.force_rate),
            },
            sign,
        );
        let second = k.block(
            &Lanes {
                lambda: high(self.lambda),
                end_lambda: high(self.end_lambda),
                excitation: high(self.excitation),
                activation: high(self.activation),
                target: high(self.target),
                rho: high(&constants.rho),
                arm: arm_high,
                force_rate: high(self.force_rate),
            },
            sign,
        );
        let mut force_rate = [0.0; MUSCLE_COUNT];
        let mut contribution = [0.0; 8];
        // SAFETY: four and two elements of six, four and four of eight.
        unsafe {
            _mm256_storeu_pd(force_rate.as_mut_ptr(), first.force_rate);
            _mm_storeu_pd(
                force_rate.as_mut_ptr().add(4),
                _mm256_castpd256_pd128(second.force_rate),
            );
            _mm256_storeu_pd(contribution.as_mut_ptr(), first.contribution);
            _mm256_storeu_pd(contribution.as_mut_ptr().add(4), second.contribution);
        }
        let beyond = _mm256_or_pd(first.beyond_linear, second.beyond_linear);
        JumpTerms {
            force_rate,
            beyond_linear: _mm256_movemask_pd(beyond) != 0,
            torque: contribution[..MUSCLE_COUNT]
                .iter()
                .fold(0.0, |sum, c| sum + c),
        }
    }
}

/// The law's constants in every lane.
#[cfg(target_arch = "x86_64")]
struct Constants {
    c: std::arch::x86_64::__m256d,
    tau2: std::arch::x86_64::__m256d,
    largest_force_velocity: std::arch::x86_64::__m256d,
}

/// Four muscles' inputs (see [`MuscleJump`]; `arm`: |r₁| + |r₂|).
#[cfg(target_arch = "x86_64")]
struct Lanes {
    lambda: std::arch::x86_64::__m256d,
    end_lambda: std::arch::x86_64::__m256d,
    excitation: std::arch::x86_64::__m256d,
    activation: std::arch::x86_64::__m256d,
    target: std::arch::x86_64::__m256d,
    rho: std::arch::x86_64::__m256d,
    arm: std::arch::x86_64::__m256d,
    force_rate: std::arch::x86_64::__m256d,
}

/// Four muscles' results: the re-based force rates, a mask of those
/// beyond the linearization, and their contributions to the torque.
#[cfg(target_arch = "x86_64")]
struct LaneTerms {
    force_rate: std::arch::x86_64::__m256d,
    beyond_linear: std::arch::x86_64::__m256d,
    contribution: std::arch::x86_64::__m256d,
}

#[cfg(target_arch = "x86_64")]
impl Constants {
    /// The loop body of [`MuscleJump::terms`] on four muscles (`sign`:
    /// −0 in every lane, the sign bit).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn block(&self, m: &Lanes, sign: std::arch::x86_64::__m256d) -> LaneTerms {
        use std::arch::x86_64::*;
        let zero = _mm256_setzero_pd();
        let delta = _mm256_sub_pd(m.lambda, m.end_lambda);
        let delta_abs = _mm256_andnot_pd(sign, delta);
        let x = _mm256_mul_pd(self.c, delta_abs);
        let beyond_linear =
            _mm256_cmp_pd::<_CMP_GT_OQ>(x, _mm256_set1_pd(LARGEST_LINEARIZED_CHANGE));
        let active = _mm256_cmp_pd::<_CMP_GT_OQ>(m.activation, zero);
        let target_rho = _mm256_add_pd(m.target, m.rho);
        let slope = _mm256_mul_pd(self.c, target_rho);
        let rebase = _mm256_div_pd(_mm256_mul_pd(slope, delta), self.tau2);
        let force_rate = _mm256_sub_pd(m.force_rate, _mm256_and_pd(active, rebase));
        let kept_on = _mm256_mul_pd(
            _mm256_mul_pd(_mm256_mul_pd(target_rho, x), x),
            _mm256_add_pd(
                _mm256_set1_pd(0.5),
                _mm256_mul_pd(_mm256_set1_pd(KEPT_ON_CUBIC), x),
            ),
        );
        let switched_off = _mm256_mul_pd(slope, delta_abs);
        // maxpd returns its second operand when either is NaN: 0, as
        // f64::max(NaN, 0.0).
        let x_before = _mm256_mul_pd(
            self.c,
            _mm256_max_pd(_mm256_add_pd(m.excitation, delta), zero),
        );
        let switched_on = _mm256_mul_pd(
            _mm256_mul_pd(m.rho, x_before),
            _mm256_add_pd(
                _mm256_set1_pd(1.0),
                _mm256_mul_pd(_mm256_set1_pd(SWITCHED_ON_SQUARE), x_before),
            ),
        );
        let still_on = _mm256_cmp_pd::<_CMP_GE_OQ>(_mm256_add_pd(m.activation, delta), zero);
        let on = _mm256_blendv_pd(switched_off, kept_on, still_on);
        let off = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(delta, zero), switched_on);
        let missed = _mm256_blendv_pd(off, on, active);
        LaneTerms {
            force_rate,
            beyond_linear,
            contribution: _mm256_mul_pd(_mm256_mul_pd(m.arm, self.largest_force_velocity), missed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A xorshift generator (no dependency for a test's random numbers).
    struct Random(u64);

    impl Random {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
        /// Uniform in [−1, 1).
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    /// A λ change of every kind the criterion meets: none, ±0 from a −0 λ,
    /// rounding-sized, small, near and beyond the linearization (1/c is
    /// 9 mm at the default c), and NaN or infinite.
    fn lambda_pair(r: &mut Random) -> (f64, f64) {
        let end = 0.3 * (1.0 + 0.2 * r.unit());
        let delta = match r.below(20) {
            0 | 1 => 0.0,
            2 => return (-0.0, 0.0),
            3 | 4 => 1e-13 * r.unit(),
            5..=8 => 1e-5 * r.unit(),
            9..=12 => 1e-3 * r.unit(),
            13 | 14 => 1e-2 * r.unit(),
            15 => 0.03 * r.unit(),
            16 => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][r.below(3) as usize],
            _ => 1e-4 * r.unit(),
        };
        (end + delta, end)
    }

    /// An activation before the cut (excitation) around 0, from far below
    /// the threshold to well above it, sometimes exactly at it; the
    /// activation is its positive part, as in the model.
    fn excitation_sample(r: &mut Random) -> f64 {
        match r.below(6) {
            0 => 0.0,
            1 => -0.0,
            2 => 1e-4 * r.unit(),
            3 => f64::NAN,
            _ => 0.02 * r.unit(),
        }
    }

    /// How many muscles met each case of the bound: kept on, switched off,
    /// switched on, off with both, brought exactly to the threshold.
    type Cases = [u32; 5];

    fn compare(law: &MuscleLaw, r: &mut Random, cases: &mut Cases) -> (JumpTerms, JumpTerms) {
        let mut lambda = [0.0; MUSCLE_COUNT];
        let mut end_lambda = [0.0; MUSCLE_COUNT];
        let mut excitation = [0.0; MUSCLE_COUNT];
        let mut activation = [0.0; MUSCLE_COUNT];
        let mut target = [0.0; MUSCLE_COUNT];
        let mut rho = [0.0; MUSCLE_COUNT];
        let mut moment_arm = [[0.0; 2]; MUSCLE_COUNT];
        let mut force_rate = [0.0; MUSCLE_COUNT];
        for i in 0..MUSCLE_COUNT {
            (lambda[i], end_lambda[i]) = lambda_pair(r);
            excitation[i] = excitation_sample(r);
            let delta = lambda[i] - end_lambda[i];
            if delta < 0.0 && r.below(8) == 0 {
                // A change that brings the muscle exactly to its threshold.
                excitation[i] = -delta;
            }
            activation[i] = excitation[i].max(0.0);
            rho[i] = [0.0, 5.0, 40.0 * (1.5 + r.unit())][r.below(3) as usize];
            target[i] = rho[i] * (law.c * activation[i]).exp_m1();
            moment_arm[i] = [
                0.04 * r.unit(),
                [0.0, -0.0, 0.03 * r.unit()][r.below(3) as usize],
            ];
            force_rate[i] = [0.0, -0.0, 1e3 * r.unit()][r.below(3) as usize];
            let case = match (activation[i] > 0.0, activation[i] + delta) {
                (true, 0.0) => 4,
                (true, a) if a >= 0.0 => 0,
                (true, _) => 1,
                (false, _) if excitation[i] + delta > 0.0 => 2,
                (false, _) => 3,
            };
            cases[case] += 1;
        }
        let m = MuscleJump {
            lambda: &lambda,
            end_lambda: &end_lambda,
            excitation: &excitation,
            activation: &activation,
            target: &target,
            moment_arm: &moment_arm,
            force_rate: &force_rate,
        };
        let k = JumpConstants::of(law, rho);
        // SAFETY: called only where the CPU has AVX2 and FMA.
        (m.terms(&k), unsafe { m.terms_wide(&k) })
    }

    /// The bits of the terms, any NaN as one: which NaN an operation
    /// returns (an input's, or the CPU's default for 0 × ∞) depends on the
    /// order of its operands, which the compiler may swap. A NaN anywhere
    /// makes the step restart (a NaN torque fails the bound; a NaN force
    /// rate comes with one), so only that it is NaN matters.
    fn bits(t: &JumpTerms) -> ([u64; MUSCLE_COUNT], bool, u64) {
        let bits = |v: f64| {
            if v.is_nan() {
                f64::NAN.to_bits()
            } else {
                v.to_bits()
            }
        };
        (t.force_rate.map(bits), t.beyond_linear, bits(t.torque))
    }

    /// Both builds of the terms agree bit for bit on random inputs: muscles
    /// off, on and switching either way, Δλ = 0, ±0, NaN and infinite,
    /// changes up to beyond the linearization.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn both_builds_of_the_terms_agree_bit_for_bit() {
        if !super::super::sim::wide_vectors() {
            eprintln!("this CPU lacks AVX2 and FMA: only the baseline build runs here");
            return;
        }
        let mut law = super::super::params::Parameters::default().law;
        let mut r = Random(0x9e37_79b9_7f4a_7c15);
        let mut cases = [0; 5];
        let (mut beyond, mut nan) = (0, 0);
        for n in 0..200_000 {
            if n % 1000 == 0 {
                // Other laws too (c from half to twice the default).
                law.c = 112.0 * (1.25 + 0.75 * r.unit());
                law.force_time_constant = 0.015 * (1.5 + 0.5 * r.unit());
            }
            let (plain, wide) = compare(&law, &mut r, &mut cases);
            assert_eq!(
                bits(&plain),
                bits(&wide),
                "case {n}: {plain:?} and {wide:?}"
            );
            beyond += plain.beyond_linear as u32;
            nan += plain.torque.is_nan() as u32;
        }
        // The inputs reached every case of the bound.
        eprintln!("cases {cases:?}, {beyond} beyond the linearization, {nan} NaN torques");
        assert!(cases.iter().all(|&n| n > 5_000), "{cases:?}");
        assert!(beyond > 1000 && nan > 1000);
    }
}
