//! The three elementary functions of every evaluation, inlined: `atan` (the
//! force–velocity law, six per evaluation: [`atan6`] does them at once),
//! `expm1` (the steady-state force, six per reflex drive: [`expm1_6`]) and
//! `sin_cos` (the two joint angles: [`sin_cos2`]).
//!
//! Each is the algorithm of musl's libm (FreeBSD's msun, as ported to Rust by
//! the `libm` crate), written without its early returns so that it inlines,
//! and (`atan6`, `expm1_6`) so that the compiler vectorizes it over the six
//! muscles (two lanes with x86-64's baseline SSE2): glibc's versions are
//! calls that also save and restore the rounding mode (about 68
//! instructions per atan, 65 per expm1, 120 per sincos).
//!
//! Accuracy (tests below, over the arguments the plant meets and well beyond:
//! 0, ±subnormal, every power of two, random doubles of every exponent,
//! ±inf, NaN):
//! - `atan` and `atan6` return exactly what musl's atan does, bit for bit
//!   (musl documents it as below 1 ulp), and are within 1 ulp of std's
//!   (glibc's);
//! - `expm1_6` returns exactly musl's expm1 when all six arguments lie in
//!   [0, 56 ln 2) (it is then vectorized; the plant's c A always do) and
//!   std's `exp_m1` otherwise: within 1 ulp of std's throughout;
//! - `sin_cos` uses musl's reduction by π/2 (in three parts, to 151 bits
//!   where cancellation needs it) and its kernels, within 1 ulp of std's;
//!   beyond |x| = 2^20 π/2 it calls std's. `sin_cos2` is the same bit for
//!   bit.
//!
//! Rounding mode: round to nearest, as everywhere in Rust.
//!
//! These kernels are derived from FreeBSD's msun (fdlibm) as carried by musl
//! and the `libm` crate, whose notice for these functions is reproduced here
//! as its terms require:
//!
//! > Copyright (C) 1993 by Sun Microsystems, Inc. All rights reserved.
//! >
//! > Developed at SunPro, a Sun Microsystems, Inc. business.
//! > Permission to use, copy, modify, and distribute this
//! > software is freely granted, provided that this notice
//! > is preserved.

// The coefficients and constants are musl's, digit for digit (each decimal
// names one double exactly), so that they can be checked against its source;
// some of them are, to the last bit, π/2, π/4 or 2/π.
#![allow(clippy::excessive_precision, clippy::approx_constant)]

/// atan(c) in two parts (high, low), for the reduction points c = 0 (no
/// reduction), 0.5, 1, 1.5 and ∞.
const ATAN_HI: [f64; 5] = [
    0.0,
    4.63647609000806093515e-01,
    7.85398163397448278999e-01,
    9.82793723247329054082e-01,
    1.57079632679489655800e+00,
];
const ATAN_LO: [f64; 5] = [
    0.0,
    2.26987774529616870924e-17,
    3.06161699786838301793e-17,
    1.39033110312309984516e-17,
    6.12323399573676603587e-17,
];
/// musl's odd polynomial for atan on |t| < 7/16, in even and odd halves.
const ATAN_POLY: [f64; 11] = [
    3.33333333333329318027e-01,
    -1.99999999998764832476e-01,
    1.42857142725034663711e-01,
    -1.11111104054623557880e-01,
    9.09088713343650656196e-02,
    -7.69187620504482999495e-02,
    6.66107313738753120669e-02,
    -5.83357013379057348645e-02,
    4.97687799461593236017e-02,
    -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
];

/// t (s1 + s2): the polynomial part of atan(t) − t for the reduced t.
#[inline(always)]
fn atan_series(t: f64) -> f64 {
    const AT: [f64; 11] = ATAN_POLY;
    let z = t * t;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    t * (s1 + s2)
}

/// atan(x), musl's algorithm without branches: |x| is reduced to |t| < 7/16
/// by atan(|x|) = atan(c) + atan((|x| − c)/(1 + c|x|)) for c = 0.5, 1, 1.5
/// (or π/2 − atan(1/|x|) from 2.4375), then an odd polynomial.
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    let a = x.abs();
    // musl's interval boundaries (7/16, 11/16, 19/16, 39/16).
    let id = (a >= 0.4375) as usize
        + (a >= 0.6875) as usize
        + (a >= 1.1875) as usize
        + (a >= 2.4375) as usize;
    let c = 0.5 * (id as f64);
    // (a − c)/(1 + c a) is exactly musl's (2a − 1)/(2 + a) for c = 0.5 and
    // a itself for c = 0 (a power of two scales without rounding).
    let t = if id == 4 {
        -1.0 / a
    } else {
        (a - c) / (1.0 + c * a)
    };
    // For id = 0 this is −((t s − 0) − t) = t − t s, musl's small case.
    let r = ATAN_HI[id] - ((atan_series(t) - ATAN_LO[id]) - t);
    r.copysign(x)
}

/// [`atan`] of six values at once, in a form the compiler vectorizes: the
/// reduction's table lookups become selects (the same values, so the same
/// results bit for bit).
#[inline(always)]
pub fn atan6(x: [f64; 6]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for i in 0..6 {
        let a = x[i].abs();
        let (b1, b2, b3, b4) = (a >= 0.4375, a >= 0.6875, a >= 1.1875, a >= 2.4375);
        let c = if b3 {
            1.5
        } else if b2 {
            1.0
        } else if b1 {
            0.5
        } else {
            0.0
        };
        let hi = if b4 {
            ATAN_HI[4]
        } else if b3 {
            ATAN_HI[3]
        } else if b2 {
            ATAN_HI[2]
        } else if b1 {
            ATAN_HI[1]
        } else {
            0.0
        };
        let lo = if b4 {
            ATAN_LO[4]
        } else if b3 {
            ATAN_LO[3]
        } else if b2 {
            ATAN_LO[2]
        } else if b1 {
            ATAN_LO[1]
        } else {
            0.0
        };
        let num = if b4 { -1.0 } else { a - c };
        let den = if b4 { a } else { 1.0 + c * a };
        let t = num / den;
        let r = hi - ((atan_series(t) - lo) - t);
        out[i] = r.copysign(x[i]);
    }
    out
}

/// expm1(x) = eˣ − 1 of six values at once: musl's algorithm, vectorized
/// when all six lie in [0, 56 ln 2) (the steady-state force's c A always
/// does: A ≥ 0), std's `exp_m1` for each otherwise. Bit for bit musl's.
#[inline(always)]
pub fn expm1_6(x: [f64; 6]) -> [f64; 6] {
    const LN2_HI: f64 = 6.93147180369123816490e-01;
    const LN2_LO: f64 = 1.90821492927058770002e-10;
    const INVLN2: f64 = 1.44269504088896338700e+00;
    const Q1: f64 = -3.33333333333331316428e-02;
    const Q2: f64 = 1.58730158725481460165e-03;
    const Q3: f64 = -7.93650757867487942473e-05;
    const Q4: f64 = 4.00821782732936239552e-06;
    const Q5: f64 = -2.01099218183624371326e-07;
    // 1.5 · 2^52: adding it to a whole number k puts k in the low bits.
    const TO_INT: f64 = 6755399441055744.0;
    // musl's thresholds on the high word: 0.5 ln 2, 1.5 ln 2, 56 ln 2.
    let half_ln2 = f64::from_bits(0x3fd6_2e43_0000_0000);
    let three_half_ln2 = f64::from_bits(0x3ff0_a2b2_0000_0000);
    let limit = f64::from_bits(0x4043_687a_0000_0000);
    if !x.iter().all(|&x| (0.0..limit).contains(&x)) {
        return x.map(f64::exp_m1);
    }
    let mut out = [0.0; 6];
    for i in 0..6 {
        let x = x[i];
        // k = 0 below 0.5 ln 2, 1 below 1.5 ln 2, else ⌊x/ln 2 + 1/2⌋.
        let kt = ((INVLN2 * x + 0.5) as i32) as f64;
        let kf = if x < half_ln2 {
            0.0
        } else if x < three_half_ln2 {
            1.0
        } else {
            kt
        };
        let hi = x - kf * LN2_HI; // exact
        let lo = kf * LN2_LO;
        let r = hi - lo;
        let c = (hi - r) - lo;
        let hfx = 0.5 * r;
        let hxs = r * hfx;
        let r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
        let t = 3.0 - r1 * hfx;
        let e = hxs * ((r1 - t) / (6.0 - r * t));
        // For k = 0 (c = 0) the forms below are musl's r − (r e − hxs).
        let e = (r * (e - c) - c) - hxs;
        // 2^k and 2^-k from the low bits of kf + TO_INT (0 ≤ k ≤ 56).
        let kbits = (kf + TO_INT).to_bits();
        let twopk = f64::from_bits(kbits.wrapping_add(0x3ff) << 52);
        let uf = f64::from_bits(0x3ffu64.wrapping_sub(kbits) << 52);
        let small_k = (r - e + (1.0 - uf)) * twopk;
        let large_k = (r - (e + uf) + 1.0) * twopk;
        let k1_low = -2.0 * (e - (r + 0.5));
        let y = if kf == 1.0 && r < -0.25 {
            k1_low
        } else if kf < 20.0 {
            // For k = 0 and 1 the same as musl's special forms (scaling by
            // a power of two commutes with rounding).
            small_k
        } else {
            large_k
        };
        // Keeps −0 (expm1 has the sign of x).
        out[i] = y.copysign(x);
    }
    out
}

/// (sin x, cos x): musl's reduction by π/2 and its kernels on [−π/4, π/4];
/// std's beyond |x| = 2^20 π/2 (where musl switches to Payne–Hanek) and for
/// inf and NaN.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    const TO_INT: f64 = 1.5 / f64::EPSILON;
    const INV_PIO2: f64 = 6.36619772367581382433e-01;
    const PIO2_1: f64 = 1.57079632673412561417e+00;
    const PIO2_1T: f64 = 6.07710050650619224932e-11;
    const PIO2_2: f64 = 6.07710050630396597660e-11;
    const PIO2_2T: f64 = 2.02226624879595063154e-21;
    const PIO2_3: f64 = 2.02226624871116645580e-21;
    const PIO2_3T: f64 = 8.47842766036889956997e-32;
    let ix = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    if ix >= 0x4139_21fb {
        return x.sin_cos();
    }
    // x = n π/2 + (y0 + y1), |y0 + y1| ≤ π/4 (n = 0 and y0 = x below π/4).
    let f_n = (x * INV_PIO2 + TO_INT) - TO_INT;
    let n = f_n as i32;
    let mut r = x - f_n * PIO2_1;
    let mut w = f_n * PIO2_1T; // good to 85 bits
    let mut y0 = r - w;
    let ex = (ix >> 20) as i32;
    let exponent = |y: f64| (y.to_bits() >> 52) as i32 & 0x7ff;
    if ex - exponent(y0) > 16 {
        // x is close to a multiple of π/2: 118 bits, then 151 if needed.
        let t = r;
        w = f_n * PIO2_2;
        r = t - w;
        w = f_n * PIO2_2T - ((t - r) - w);
        y0 = r - w;
        if ex - exponent(y0) > 49 {
            let t = r;
            w = f_n * PIO2_3;
            r = t - w;
            w = f_n * PIO2_3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    let s = k_sin(y0, y1);
    let c = k_cos(y0, y1);
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// [`sin_cos`] of two angles at once (the arm's joints), in a form the
/// compiler vectorizes: the same arithmetic, so the same results bit for
/// bit. When either angle lies within 2^-16 of its size of a multiple of π/2
/// (its reduction needs more bits) or beyond 2^20 π/2, each goes through
/// [`sin_cos`].
#[inline(always)]
pub fn sin_cos2(x: [f64; 2]) -> ([f64; 2], [f64; 2]) {
    const TO_INT: f64 = 1.5 / f64::EPSILON;
    const INV_PIO2: f64 = 6.36619772367581382433e-01;
    const PIO2_1: f64 = 1.57079632673412561417e+00;
    const PIO2_1T: f64 = 6.07710050650619224932e-11;
    let high = |x: f64| (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    let exponent = |y: f64| (y.to_bits() >> 52) as i32 & 0x7ff;
    let scalar = |x: [f64; 2]| {
        let (a, b) = (sin_cos(x[0]), sin_cos(x[1]));
        ([a.0, b.0], [a.1, b.1])
    };
    if high(x[0]) >= 0x4139_21fb || high(x[1]) >= 0x4139_21fb {
        return scalar(x);
    }
    let f_n = x.map(|x| (x * INV_PIO2 + TO_INT) - TO_INT);
    let r = [x[0] - f_n[0] * PIO2_1, x[1] - f_n[1] * PIO2_1];
    let w = f_n.map(|f| f * PIO2_1T);
    let y0 = [r[0] - w[0], r[1] - w[1]];
    if (0..2).any(|i| ((high(x[i]) >> 20) as i32) - exponent(y0[i]) > 16) {
        return scalar(x);
    }
    let mut sin = [0.0; 2];
    let mut cos = [0.0; 2];
    for i in 0..2 {
        let y1 = (r[i] - y0[i]) - w[i];
        let s = k_sin(y0[i], y1);
        let c = k_cos(y0[i], y1);
        // Quadrant n mod 4: odd swaps sin and cos; sin is negated in
        // quadrants 2 and 3, cos in 1 and 2.
        let n = f_n[i] as i32;
        let swap = n & 1 != 0;
        let (a, b) = if swap { (c, s) } else { (s, c) };
        sin[i] = if n & 2 != 0 { -a } else { a };
        cos[i] = if (n + 1) & 2 != 0 { -b } else { b };
    }
    (sin, cos)
}

/// sin(x + y) on [−π/4, π/4], y the tail of the reduced argument (musl's
/// __sin with iy = 1).
#[inline(always)]
fn k_sin(x: f64, y: f64) -> f64 {
    const S1: f64 = -1.66666666666666324348e-01;
    const S2: f64 = 8.33333333332248946124e-03;
    const S3: f64 = -1.98412698298579493134e-04;
    const S4: f64 = 2.75573137070700676789e-06;
    const S5: f64 = -2.50507602534068634195e-08;
    const S6: f64 = 1.58969099521155010221e-10;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) on [−π/4, π/4] (musl's __cos).
#[inline(always)]
fn k_cos(x: f64, y: f64) -> f64 {
    const C1: f64 = 4.16666666666666019037e-02;
    const C2: f64 = -1.38888888888741095749e-03;
    const C3: f64 = 2.48015872894767294178e-05;
    const C4: f64 = -2.75573143513906633035e-07;
    const C5: f64 = 2.08757232129817482790e-09;
    const C6: f64 = -1.13596475577881948265e-11;
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place (0 for equal values, including
    /// two NaNs and ±0); `u64::MAX` when exactly one is NaN.
    fn ulps(a: f64, b: f64) -> u64 {
        if a.is_nan() || b.is_nan() {
            return if a.is_nan() && b.is_nan() {
                0
            } else {
                u64::MAX
            };
        }
        // Map the bit patterns onto a line on which adjacent doubles are
        // adjacent integers (−0 and +0 both at 0).
        let key = |x: f64| {
            let b = x.to_bits() as i64;
            if b < 0 {
                i64::MIN - b
            } else {
                b
            }
        };
        key(a).abs_diff(key(b))
    }

    /// A deterministic spread of arguments: the special values, every power
    /// of two from the smallest subnormal to the largest double and its
    /// neighbours, log-uniform magnitudes over the whole range, both signs,
    /// and a dense uniform sweep of `[lo, hi]` (the plant's range).
    fn arguments(lo: f64, hi: f64, extra: &[f64]) -> Vec<f64> {
        let mut xs = vec![
            0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            f64::from_bits(1),
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
            f64::EPSILON,
            1.0,
        ];
        xs.extend_from_slice(extra);
        for e in -1074..1024 {
            let p = 2f64.powi(e.max(-1022)) * if e < -1022 { 2f64.powi(e + 1022) } else { 1.0 };
            xs.extend([
                p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits() - 1),
            ]);
        }
        // xorshift64*: reproducible without a dependency.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            state.wrapping_mul(0x2545_f491_4f6c_dd1d)
        };
        for _ in 0..300_000 {
            // Any finite double with a uniformly random exponent.
            let bits = next() & 0x7fef_ffff_ffff_ffff;
            xs.push(f64::from_bits(bits));
        }
        for _ in 0..300_000 {
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            xs.push(lo + (hi - lo) * u);
        }
        // Both signs of everything.
        let negated: Vec<f64> = xs.iter().map(|x| -x).collect();
        xs.extend(negated);
        xs
    }

    /// The largest ulp distance of `f` from `reference` over `xs`, and where.
    fn worst(xs: &[f64], f: impl Fn(f64) -> f64, reference: impl Fn(f64) -> f64) -> (u64, f64) {
        xs.iter()
            .map(|&x| (ulps(f(x), reference(x)), x))
            .max_by_key(|&(d, _)| d)
            .unwrap()
    }

    #[test]
    fn atan_is_musls_and_within_an_ulp_of_std() {
        // The plant's arguments f3 + f4 l̇ lie within a few units of 0; the
        // reduction's interval boundaries are probed on both sides.
        let edges = [
            0.4375,
            0.6875,
            1.1875,
            2.4375,
            2f64.powi(-27),
            2f64.powi(66),
        ];
        let around: Vec<f64> = edges
            .iter()
            .flat_map(|&e: &f64| {
                (-3i64..=3).map(move |d| f64::from_bits((e.to_bits() as i64 + d) as u64))
            })
            .collect();
        let xs = arguments(-20.0, 20.0, &around);
        let (d, x) = worst(&xs, atan, libm::atan);
        assert_eq!(d, 0, "atan({x:e}) is not musl's");
        for lanes in xs.chunks_exact(6) {
            let lanes: [f64; 6] = lanes.try_into().unwrap();
            let six = atan6(lanes);
            for (x, y) in lanes.iter().zip(six) {
                assert_eq!(ulps(y, atan(*x)), 0, "atan6 differs from atan at {x:e}");
            }
        }
        let (d, x) = worst(&xs, atan, f64::atan);
        assert!(d <= 1, "atan({x:e}) is {d} ulp from std's");
        assert!(atan(f64::NAN).is_nan());
        assert_eq!(atan(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(atan(f64::NEG_INFINITY), -std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn expm1_6_is_musls_and_within_an_ulp_of_std() {
        // The plant's arguments c A ≥ 0 are a few units; musl's thresholds
        // (0.5 ln 2, 1.5 ln 2, 56 ln 2 on the high word, the switches at
        // k = 20 and r = −0.25) are probed on both sides.
        let ln2 = std::f64::consts::LN_2;
        let mut edges = vec![0.5 * ln2, 1.5 * ln2, 56.0 * ln2, 709.78, 2f64.powi(-54)];
        edges.extend((0..60).map(|k| (k as f64 + 0.5) * ln2));
        edges.extend([ln2 - 0.25, 19.5 * ln2, 20.5 * ln2]);
        let around: Vec<f64> = edges
            .iter()
            .flat_map(|&e: &f64| {
                (-3i64..=3).map(move |d| f64::from_bits((e.to_bits() as i64 + d) as u64))
            })
            .collect();
        let xs = arguments(-45.0, 45.0, &around);
        // Six at a time, in groups that take the vectorized path (all in
        // [0, 56 ln 2)) and groups that do not.
        let limit = 56.0 * ln2;
        let fast: Vec<f64> = xs
            .iter()
            .copied()
            .filter(|x| (0.0..limit).contains(x))
            .collect();
        let expm1_each = |xs: &[f64]| -> Vec<f64> {
            xs.chunks(6)
                .flat_map(|c| {
                    let mut six = [0.0; 6];
                    six[..c.len()].copy_from_slice(c);
                    expm1_6(six)[..c.len()].to_vec()
                })
                .collect()
        };
        for (x, y) in fast.iter().zip(expm1_each(&fast)) {
            assert_eq!(ulps(y, libm::expm1(*x)), 0, "expm1({x:e}) is not musl's");
        }
        let mut worst = (0, 0.0);
        for (x, y) in xs.iter().zip(expm1_each(&xs)) {
            let d = ulps(y, x.exp_m1());
            if d > worst.0 {
                worst = (d, *x);
            }
        }
        assert!(
            worst.0 <= 1,
            "expm1({:e}) is {} ulp from std's",
            worst.1,
            worst.0
        );
        let special = expm1_6([
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-310,
        ]);
        assert_eq!(special[0].to_bits(), 0);
        assert_eq!(special[1].to_bits(), (-0.0f64).to_bits());
        assert_eq!(special[2], f64::INFINITY);
        assert_eq!(special[3], -1.0);
        assert!(special[4].is_nan());
        assert_eq!(special[5], 1e-310);
        assert_eq!(expm1_6([-0.0; 6])[0].to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn sin_cos_within_an_ulp_of_std() {
        // Joint angles lie in [−π, π]; multiples of π/2 (where the
        // reduction cancels) are probed closely.
        let mut edges: Vec<f64> = (-64..=64)
            .map(|k| k as f64 * std::f64::consts::FRAC_PI_2)
            .collect();
        edges.extend([
            std::f64::consts::FRAC_PI_4,
            1.0e6,
            2f64.powi(20) * 1.5707963267948966,
        ]);
        let around: Vec<f64> = edges
            .iter()
            .flat_map(|&e: &f64| {
                (-5i64..=5).map(move |d| f64::from_bits((e.to_bits() as i64 + d) as u64))
            })
            .collect();
        let xs = arguments(-7.0, 7.0, &around);
        for pair in xs.chunks_exact(2) {
            let (s2, c2) = sin_cos2([pair[0], pair[1]]);
            for (i, &x) in pair.iter().enumerate() {
                let (s, c) = sin_cos(x);
                assert_eq!(
                    (ulps(s2[i], s), ulps(c2[i], c)),
                    (0, 0),
                    "sin_cos2 at {x:e}"
                );
            }
        }
        let (d, x) = worst(&xs, |x| sin_cos(x).0, f64::sin);
        assert!(d <= 1, "sin({x:e}) is {d} ulp from std's");
        let (d, x) = worst(&xs, |x| sin_cos(x).1, f64::cos);
        assert!(d <= 1, "cos({x:e}) is {d} ulp from std's");
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
