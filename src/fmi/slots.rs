//! Each value reference resolved once into where its value lives, so that
//! the common Set and Get of a controller's loop index the model's inputs
//! and outputs instead of looking each variable up in the table and
//! matching its causality per value. Anything the slots do not cover (a
//! Boolean, an unknown value reference, a variable that may not be set
//! now) takes the shell's general path, which names the problem.
//!
//! A slot is one `u32`, so that the loops of Set and Get load 4 bytes per
//! value reference and decide with one comparison: an input's slot is its
//! input number itself (below [`Model::INPUT_COUNT`]), every other kind
//! carries a tag in the top bits above that.

use super::model::Model;
use super::variable::{Causality, VarType, Variable};

/// Where the value of one Real variable lives, decoded from its [`Slot`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// No Real variable has this value reference (none at all, or a
    /// Boolean): the general path answers.
    Other,
    /// The independent variable.
    Time,
    /// A parameter: its position in the model's table.
    Parameter(usize),
    /// A calculated parameter: its position in the model's table.
    Calculated(usize),
    /// Input number `i` of the model ([`Model::input_at`]).
    Input(usize),
    /// Output number `i` ([`Model::output_at`]), and whether it follows
    /// from the state alone ([`Model::from_state`]).
    Output { index: usize, state_only: bool },
}

/// A [`Place`] in 32 bits: the kind in the top 4 bits, the number below.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot(u32);

const KIND_SHIFT: u32 = 28;
const NUMBER: u32 = (1 << KIND_SHIFT) - 1;
// Inputs are kind 0, so that an input's slot is its number.
const INPUT: u32 = 0;
const OUTPUT_FROM_STATE: u32 = 1;
const OUTPUT: u32 = 2;
const TIME: u32 = 3;
const PARAMETER: u32 = 4;
const CALCULATED: u32 = 5;
const OTHER: u32 = 15;

impl Slot {
    const OTHER: Slot = Slot(OTHER << KIND_SHIFT);

    /// The slot of `place`; `None` if its number does not fit in 28 bits.
    pub fn encode(place: Place) -> Option<Slot> {
        let (kind, number) = match place {
            Place::Other => return Some(Slot::OTHER),
            Place::Time => (TIME, 0),
            Place::Parameter(i) => (PARAMETER, i),
            Place::Calculated(i) => (CALCULATED, i),
            Place::Input(i) => (INPUT, i),
            Place::Output {
                index,
                state_only: true,
            } => (OUTPUT_FROM_STATE, index),
            Place::Output {
                index,
                state_only: false,
            } => (OUTPUT, index),
        };
        let number = u32::try_from(number).ok().filter(|&n| n <= NUMBER)?;
        Some(Slot(kind << KIND_SHIFT | number))
    }

    /// What the slot says.
    #[inline(always)]
    pub fn place(self) -> Place {
        let number = (self.0 & NUMBER) as usize;
        match self.0 >> KIND_SHIFT {
            INPUT => Place::Input(number),
            OUTPUT_FROM_STATE => Place::Output {
                index: number,
                state_only: true,
            },
            OUTPUT => Place::Output {
                index: number,
                state_only: false,
            },
            TIME => Place::Time,
            PARAMETER => Place::Parameter(number),
            CALCULATED => Place::Calculated(number),
            _ => Place::Other,
        }
    }

    /// The input number, if the slot is an input's (`n`: how many inputs
    /// there are). One comparison: an input's slot is its number.
    #[inline(always)]
    fn input(self, n: usize) -> Option<usize> {
        let i = self.0 as usize;
        (i < n).then_some(i)
    }

    /// Its kind as a bit of [`Reads`].
    #[inline(always)]
    fn kind_bit(self) -> u32 {
        1 << (self.0 >> KIND_SHIFT)
    }
}

/// The kinds of the slots of some value references, one bit per kind: what
/// a Get of them reads, from one look at each slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reads(u32);

impl Reads {
    /// What is known before looking: nothing (as if a value reference were
    /// no Real variable's).
    pub const UNKNOWN: Reads = Reads(1 << OTHER);

    /// Whether every value reference is a Real variable's.
    #[inline(always)]
    pub fn all_real(self) -> bool {
        self.0 & 1 << OTHER == 0
    }

    /// Whether every output among them follows from the state alone.
    #[inline(always)]
    pub fn from_state(self) -> bool {
        self.0 & 1 << OUTPUT == 0
    }
}

/// The slots of a model's table, by value reference, and what the inputs'
/// checks need by input number.
#[derive(Clone, Debug)]
pub struct Slots<M: Model> {
    by_vr: Box<[Slot]>,
    /// The declared range of each input as `lo <= x <= hi`, in the inputs'
    /// own shape (so that an input number below [`Model::INPUT_COUNT`]
    /// indexes it without a bounds check), with the largest finite values
    /// for a missing bound: the comparison is the whole check of a value
    /// (NaN and ±∞ fail it).
    input_lo: M::Inputs,
    input_hi: M::Inputs,
    /// The table's variable of input number `i`, for messages.
    input_variable: Box<[&'static Variable<M::Field>]>,
}

impl<M: Model> Slots<M> {
    /// Resolves `M`'s table. Panics if the model numbers its inputs
    /// otherwise than 0..INPUT_COUNT, each once, or leaves an output
    /// without a number (a model's bug, found by its first instantiation
    /// in any test).
    pub fn new() -> Slots<M> {
        // Every other kind's slot is at least 1 << KIND_SHIFT: no input
        // number may reach it.
        assert!(M::INPUT_COUNT <= NUMBER as usize, "too many inputs");
        let table = M::table();
        let len = table.iter().map(|v| v.value_reference as usize + 1).max();
        let mut by_vr = vec![Slot::OTHER; len.unwrap_or(0)];
        let mut input_variable: Vec<Option<&'static Variable<M::Field>>> =
            vec![None; M::INPUT_COUNT];
        for (position, v) in table.iter().enumerate() {
            if v.var_type != VarType::Real {
                continue;
            }
            let place = match v.causality {
                Causality::Independent => Place::Time,
                Causality::Parameter => Place::Parameter(position),
                Causality::CalculatedParameter => Place::Calculated(position),
                Causality::Output => Place::Output {
                    index: M::output_index(v.field)
                        .unwrap_or_else(|| panic!("output {} has no output number", v.name)),
                    state_only: M::from_state(v.field),
                },
                Causality::Input => {
                    let i = M::input_index(v.field)
                        .unwrap_or_else(|| panic!("input {} has no input number", v.name));
                    assert!(
                        input_variable[i].replace(v).is_none(),
                        "input number {i} given twice ({})",
                        v.name
                    );
                    Place::Input(i)
                }
            };
            by_vr[v.value_reference as usize] = Slot::encode(place)
                .unwrap_or_else(|| panic!("{}: {place:?} does not fit a slot", v.name));
        }
        let input_variable: Box<[_]> = input_variable
            .into_iter()
            .enumerate()
            .map(|(i, v)| v.unwrap_or_else(|| panic!("no input variable has number {i}")))
            .collect();
        let (mut input_lo, mut input_hi) = (M::zero_inputs(), M::zero_inputs());
        for (i, v) in input_variable.iter().enumerate() {
            *M::input_at_mut(&mut input_lo, i) = v.min.unwrap_or(f64::MIN);
            *M::input_at_mut(&mut input_hi, i) = v.max.unwrap_or(f64::MAX);
        }
        Slots {
            by_vr: by_vr.into(),
            input_lo,
            input_hi,
            input_variable,
        }
    }

    /// The slot of value reference `vr`.
    #[inline(always)]
    pub fn get(&self, vr: u32) -> Slot {
        self.by_vr.get(vr as usize).copied().unwrap_or(Slot::OTHER)
    }

    /// What value reference `vr` is.
    #[inline(always)]
    pub fn place(&self, vr: u32) -> Place {
        self.get(vr).place()
    }

    /// The input number of `vr`, if it is an input's.
    #[inline(always)]
    pub fn input(&self, vr: u32) -> Option<usize> {
        match self.by_vr.get(vr as usize) {
            Some(s) => s.input(M::INPUT_COUNT),
            None => None,
        }
    }

    /// The input number of `vr` if it is an input's and `x` may be its
    /// value: finite and in its range.
    #[inline(always)]
    pub fn input_accepting(&self, vr: u32, x: f64) -> Option<usize> {
        let i = self.input(vr)?;
        self.input_accepts(i, x).then_some(i)
    }

    /// What a Get of `vrs` reads.
    #[inline(always)]
    pub fn reads(&self, vrs: &[u32]) -> Reads {
        Reads(
            vrs.iter()
                .fold(0, |kinds, &vr| kinds | self.get(vr).kind_bit()),
        )
    }

    /// The slots by value reference ([`Slots::get`] is an index into them),
    /// for a loop that keeps them at hand.
    #[inline(always)]
    pub fn table(&self) -> &[Slot] {
        &self.by_vr
    }

    /// The output number of `vr` in `table` ([`Slots::table`]) if it is an
    /// output that follows from the state alone; for any other value
    /// reference a number of 2²⁸ or more, which no output has. One
    /// subtraction: such a slot is the kind's tag plus the number.
    #[inline(always)]
    pub fn state_output_number(table: &[Slot], vr: u32) -> usize {
        let slot = table.get(vr as usize).copied().unwrap_or(Slot::OTHER);
        slot.0.wrapping_sub(OUTPUT_FROM_STATE << KIND_SHIFT) as usize
    }

    /// Whether `x` may be input number `i`: finite and in its range.
    #[inline(always)]
    pub fn input_accepts(&self, i: usize, x: f64) -> bool {
        M::input_at(&self.input_lo, i) <= x && x <= M::input_at(&self.input_hi, i)
    }

    /// Whether every input of `u` ramping at `rates` for `h` stays in its
    /// range ([`Slots::input_accepts`] of u + r·h for each rate r ≠ 0). One
    /// pass without a branch per input, so that the compiler may take the
    /// inputs in pairs.
    #[inline(always)]
    pub fn ramps_inside(&self, u: &M::Inputs, rates: &M::Inputs, h: f64) -> bool {
        let mut inside = true;
        for i in 0..M::INPUT_COUNT {
            let r = M::input_at(rates, i);
            let u_end = M::input_at(u, i) + r * h;
            let lo = M::input_at(&self.input_lo, i);
            let hi = M::input_at(&self.input_hi, i);
            inside &= (r == 0.0) | ((lo <= u_end) & (u_end <= hi));
        }
        inside
    }

    /// The table's variable of input number `i`.
    pub fn input_variable(&self, i: usize) -> &'static Variable<M::Field> {
        self.input_variable[i]
    }
}

impl<M: Model> Default for Slots<M> {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FlashArm, LambdaArm};

    /// Every Real variable gets the slot of its causality, each input and
    /// each output a number of its own, the slot decodes to what was
    /// encoded, and it reads and writes the same value as the variable's
    /// field.
    fn resolves<M: Model>() {
        let slots = Slots::<M>::new();
        let table = M::table();
        let sim = M::start(&M::default_params(), &M::default_inputs(), 0.25).unwrap();
        let mut u = M::zero_inputs();
        let mut outputs = Vec::new();
        for (position, v) in table.iter().enumerate() {
            let slot = slots.get(v.value_reference);
            let place = slot.place();
            assert_eq!(Slot::encode(place), Some(slot), "{}", v.name);
            assert_eq!(slots.place(v.value_reference), place);
            let reads = slots.reads(&[v.value_reference]);
            match (v.var_type, v.causality, place) {
                (VarType::Boolean, _, Place::Other) => assert!(!reads.all_real()),
                (VarType::Real, Causality::Independent, Place::Time) => {}
                (VarType::Real, Causality::Parameter, Place::Parameter(p))
                | (VarType::Real, Causality::CalculatedParameter, Place::Calculated(p)) => {
                    assert_eq!(p, position, "{}", v.name)
                }
                (VarType::Real, Causality::Output, Place::Output { index, state_only }) => {
                    assert_eq!(M::output_index(v.field), Some(index), "{}", v.name);
                    assert_eq!(state_only, M::from_state(v.field), "{}", v.name);
                    assert!(reads.all_real());
                    assert_eq!(reads.from_state(), state_only, "{}", v.name);
                    let number = Slots::<M>::state_output_number(slots.table(), v.value_reference);
                    if state_only {
                        assert_eq!(number, index, "{}", v.name);
                    } else {
                        assert!(number > NUMBER as usize, "{}", v.name);
                    }
                    let o = M::outputs(&sim, state_only);
                    let x = M::output_at(&o, index);
                    assert!(x.is_finite(), "{} = {x}", v.name);
                    // The state's outputs agree with all of them.
                    assert_eq!(x, M::output_at(&M::outputs(&sim, false), index));
                    assert_eq!(M::output(&sim, v.field), Some(x), "{}", v.name);
                    outputs.push(index);
                }
                (VarType::Real, Causality::Input, Place::Input(i)) => {
                    assert!(std::ptr::eq(slots.input_variable(i), v));
                    assert_eq!(slots.input(v.value_reference), Some(i));
                    let x = 0.25 + i as f64;
                    *M::input_at_mut(&mut u, i) = x;
                    assert_eq!(M::input(&u, v.field), Some(x), "{}", v.name);
                    let inside = v.min.unwrap_or(0.0);
                    assert!(slots.input_accepts(i, inside));
                    assert_eq!(slots.input_accepting(v.value_reference, inside), Some(i));
                    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                        assert!(!slots.input_accepts(i, bad));
                        assert_eq!(slots.input_accepting(v.value_reference, bad), None);
                    }
                    if let Some(max) = v.max {
                        let above = max + max.abs().max(1.0);
                        assert_eq!(slots.input_accepting(v.value_reference, above), None);
                    }
                    if let Some(min) = v.min {
                        let below = min - min.abs().max(1.0);
                        assert_eq!(slots.input_accepting(v.value_reference, below), None);
                    }
                }
                other => panic!("{}: {other:?}", v.name),
            }
            if !matches!(
                place,
                Place::Output {
                    state_only: true,
                    ..
                }
            ) {
                let number = Slots::<M>::state_output_number(slots.table(), v.value_reference);
                assert!(number > NUMBER as usize, "{}", v.name);
                // The state's outputs read NaN there: the Get's fast path
                // leaves such a value reference to the general path.
                assert!(M::output_at(&M::outputs(&sim, true), number).is_nan());
            }
            if !matches!(place, Place::Input(_)) {
                assert_eq!(slots.input(v.value_reference), None, "{}", v.name);
                assert_eq!(slots.input_accepting(v.value_reference, 0.0), None);
            }
        }
        // Every input number was written with a value of its own.
        let mut seen: Vec<f64> = (0..M::INPUT_COUNT).map(|i| M::input_at(&u, i)).collect();
        seen.sort_by(f64::total_cmp);
        seen.dedup();
        assert_eq!(seen.len(), M::INPUT_COUNT);
        // Every output has a number of its own.
        let count = outputs.len();
        outputs.sort();
        outputs.dedup();
        assert_eq!(outputs.len(), count);
        // What a Get of several reads: the union of their kinds.
        let all: Vec<u32> = table.iter().map(|v| v.value_reference).collect();
        let reads = slots.reads(&all);
        assert!(!reads.from_state());
        assert_eq!(
            reads.all_real(),
            table.iter().all(|v| v.var_type == VarType::Real)
        );
        assert_eq!(slots.reads(&[]), Reads(0));
        assert!(Reads(0).all_real() && Reads(0).from_state());
        assert!(!Reads::UNKNOWN.all_real());
        for vr in [table.len() as u32, u32::MAX] {
            assert_eq!(slots.get(vr), Slot::OTHER);
            assert!(!slots.reads(&[vr]).all_real());
            assert_eq!(slots.input(vr), None);
            assert!(Slots::<M>::state_output_number(slots.table(), vr) > NUMBER as usize);
        }
    }

    #[test]
    fn lambda_arm_slots_resolve_every_variable() {
        resolves::<LambdaArm>();
    }

    #[test]
    fn flash_arm_slots_resolve_every_variable() {
        resolves::<FlashArm>();
    }

    #[test]
    fn slots_encode_every_kind_and_refuse_numbers_past_28_bits() {
        let places = [
            Place::Other,
            Place::Time,
            Place::Parameter(7),
            Place::Calculated(NUMBER as usize),
            Place::Input(0),
            Place::Input(5),
            Place::Output {
                index: 3,
                state_only: true,
            },
            Place::Output {
                index: 43,
                state_only: false,
            },
        ];
        for p in places {
            assert_eq!(Slot::encode(p).map(Slot::place), Some(p));
        }
        assert_eq!(Slot::encode(Place::Input(NUMBER as usize + 1)), None);
        assert_eq!(Slot::encode(Place::Parameter(usize::MAX)), None);
        // Only an input's slot is below any input count that fits a slot.
        for p in places.iter().filter(|p| !matches!(p, Place::Input(_))) {
            assert_eq!(Slot::encode(*p).unwrap().input(1 << KIND_SHIFT), None);
        }
    }
}
