//! The fixed-step scheme both plants advance with: a communication step h
//! split into the fewest equal sub-steps no longer than the internal step,
//! the last one ending exactly at t0 + h (so the plant's time never drifts
//! from the master's by rounding), inputs ramping linearly from their values
//! at t0.
//!
//! The λ plant's `Simulator::advance` (`sim.rs`) does the same arithmetic
//! inline; `substeps` states it once for the plants that come after it.

/// The number of sub-steps of a step of length `h` with internal step `dt`:
/// `⌈h/dt⌉` (a step a hair over a multiple of `dt`, by rounding, does not get
/// an extra sliver), at least 1. At most one internal step, the usual case,
/// is told without `ceil` (a library call on x86-64 without SSE4.1); the
/// result is the same.
#[inline]
pub fn substep_count(h: f64, dt: f64) -> u64 {
    let x = (h / dt) * (1.0 - 1e-12);
    if x <= 1.0 {
        1
    } else {
        x.ceil().max(1.0) as u64
    }
}

/// The sub-steps of a step of length `h` from `t0` with internal step `dt`:
/// `(start, end)` pairs, `n = ⌈h/dt⌉` of them (a step a hair over a multiple
/// of `dt`, by rounding, does not get an extra sliver), each `h/n` long, the
/// last ending at `t0 + h` exactly.
pub fn substeps(t0: f64, h: f64, dt: f64) -> impl Iterator<Item = (f64, f64)> {
    let n = substep_count(h, dt);
    let sub = h / n as f64;
    (0..n).map(move |k| {
        let ta = t0 + k as f64 * sub;
        let tb = if k + 1 == n {
            t0 + h
        } else {
            t0 + (k + 1) as f64 * sub
        };
        (ta, tb)
    })
}

/// One input ramping from `start` at `t0` with slope `rate`.
#[inline]
pub fn ramp(start: f64, rate: f64, t0: f64, t: f64) -> f64 {
    start + rate * (t - t0)
}

/// A simulator whose step can be taken back, exactly and without a copy of
/// it (both plants: a caller undoes a step that diverged, or that it
/// decides against).
pub trait Undo {
    /// Marks the start of a step that can be taken back: until the mark is
    /// dropped, [`Undo::undo_to_mark`] brings the simulator back to exactly
    /// this point, whatever setting its inputs and advancing did since. A
    /// new mark replaces the previous one; a copy of the simulator starts
    /// unmarked.
    fn mark_step_start(&mut self);
    /// Takes the simulator back to its mark and drops the mark: afterwards
    /// it equals the simulator at the mark, serializes to the same bytes and
    /// continues bit for bit as it would have. `false`, and nothing changes,
    /// when no step is marked.
    fn undo_to_mark(&mut self) -> bool;
    /// Forgets the mark: the steps since stay.
    fn drop_mark(&mut self);
}

/// Where a step that can be taken back started (both plants' [`Undo`]).
/// The mark belongs to the simulator it was made on and is no part of its
/// state: a copy of the simulator starts
/// unmarked (so an FMU state saved or restored never carries one), `==` and
/// `Debug` ignore it, and it is never serialized.
#[derive(Default)]
pub(crate) struct StepMark<T: Default>(pub(crate) T);

impl<T: Default> Clone for StepMark<T> {
    fn clone(&self) -> StepMark<T> {
        StepMark::default()
    }
}

impl<T: Default> PartialEq for StepMark<T> {
    fn eq(&self, _: &StepMark<T>) -> bool {
        true
    }
}

impl<T: Default> std::fmt::Debug for StepMark<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("(step mark)")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sub_steps_cover_the_step_exactly_and_are_no_longer_than_dt() {
        let s: Vec<_> = substeps(1.0, 0.01, 0.002).collect();
        assert_eq!(s.len(), 5);
        assert_eq!(s[0].0, 1.0);
        assert_eq!(s[4].1, 1.0 + 0.01);
        for w in s.windows(2) {
            assert_eq!(w[0].1, w[1].0);
        }
        assert!(s.iter().all(|(a, b)| b - a <= 0.002 * (1.0 + 1e-12)));
        // Shorter than dt: one sub-step; 0.003 with dt 0.002: two of 1.5 ms.
        assert_eq!(substeps(0.0, 0.0005, 0.002).count(), 1);
        let two: Vec<_> = substeps(0.0, 0.003, 0.002).collect();
        assert_eq!(two.len(), 2);
        assert!((two[0].1 - 0.0015).abs() < 1e-18);
        // 0.001 / 0.0005 is 2 up to rounding, not 3.
        assert_eq!(substeps(0.0, 0.001, 0.0005).count(), 2);
    }

    #[test]
    fn substep_count_is_the_ceiling_formula() {
        let formula = |h: f64, dt: f64| ((h / dt) * (1.0 - 1e-12)).ceil().max(1.0) as u64;
        let dts = [0.001, 0.002, 0.0005, 1e-4, 0.0013];
        for &dt in &dts {
            for k in 0..400 {
                let h = dt * (k as f64) / 37.0;
                for h in [
                    h,
                    h * (1.0 + 1e-12),
                    h * (1.0 - 1e-12),
                    h + dt,
                    dt,
                    dt * 1.5,
                ] {
                    assert_eq!(
                        substep_count(h, dt),
                        formula(h, dt),
                        "h = {h:e}, dt = {dt:e}"
                    );
                }
            }
        }
        for h in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-300] {
            assert_eq!(substep_count(h, 0.001), formula(h, 0.001), "h = {h:e}");
        }
    }

    #[test]
    fn the_last_sub_step_ends_at_t0_plus_h_exactly() {
        // Where n (h/n) rounds away from h, only the special last end keeps
        // the plant's time on the master's.
        let mut rounding_would_drift = 0;
        for i in 1..2000 {
            let (t0, h, dt) = (0.00137 * i as f64, 0.00123 * (i % 37 + 1) as f64, 0.0005);
            let s: Vec<_> = substeps(t0, h, dt).collect();
            let n = s.len() as f64;
            assert_eq!(s.last().unwrap().1, t0 + h, "t0 = {t0}, h = {h}");
            if t0 + n * (h / n) != t0 + h {
                rounding_would_drift += 1;
            }
        }
        assert!(rounding_would_drift > 0, "no case tells the last end apart");
    }

    #[test]
    fn ramps_start_at_their_value() {
        assert_eq!(ramp(2.0, 3.0, 1.0, 1.0), 2.0);
        assert_eq!(ramp(2.0, 3.0, 1.0, 1.5), 3.5);
    }
}
