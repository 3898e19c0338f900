//! FMU states: the in-memory copy behind an `fmi2FMUstate` and its serialized
//! form.
//!
//! Serialized layout (little-endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `"LARMFMU2"` |
//! | 4 | format version (u32, currently 1) |
//! | 8 | payload length (u64) |
//! | payload | state machine state (u8), start time (f64), stop time flag (u8) and value (f64), last successful time (f64), wants-to-terminate flag (u8), last step status (u8), parameter count (u32) and values (f64, table order), inputs (8 f64), input derivatives (8 f64), simulator flag (u8) and, if set, [`Simulator::serialize`] |
//!
//! Nothing is a pointer; decoding checks every field and the exact length
//! before anything is used.

use crate::model::{InputRates, Inputs, Parameters, Simulator, MUSCLE_COUNT};
use crate::variables;

use super::instance::{MachineState, ModelPart, Status};

const MAGIC: &[u8; 8] = b"LARMFMU2";
const VERSION: u32 = 1;
/// Tag in every live [`SavedState`], checked before a state pointer is used.
pub(crate) const SAVED_STATE_TAG: u64 = 0x4c41_524d_5354_4154;

/// What an `fmi2FMUstate` points to.
pub struct SavedState {
    pub(crate) tag: u64,
    pub(crate) part: ModelPart,
}

impl SavedState {
    pub(crate) fn new(part: ModelPart) -> SavedState {
        SavedState {
            tag: SAVED_STATE_TAG,
            part,
        }
    }
}

/// Why serialized bytes were refused.
#[derive(Clone, Debug, PartialEq)]
pub struct FmuStateDecodeError(pub String);

impl std::fmt::Display for FmuStateDecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for FmuStateDecodeError {}

fn status_code(s: Status) -> u8 {
    match s {
        Status::Ok => 0,
        Status::Warning => 1,
        Status::Discard => 2,
        Status::Error => 3,
        Status::Fatal => 4,
    }
}

fn status_from(code: u8) -> Option<Status> {
    [
        Status::Ok,
        Status::Warning,
        Status::Discard,
        Status::Error,
        Status::Fatal,
    ]
    .get(code as usize)
    .copied()
}

fn put_f64s(out: &mut Vec<u8>, values: &[f64]) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

/// Serializes a saved state.
pub fn encode_state(state: &SavedState) -> Vec<u8> {
    let m = &state.part;
    let mut p = Vec::with_capacity(4096);
    p.push(m.state.code());
    put_f64s(&mut p, &[m.start_time]);
    p.push(m.stop_time.is_some() as u8);
    put_f64s(
        &mut p,
        &[m.stop_time.unwrap_or(0.0), m.last_successful_time],
    );
    p.push(m.wants_to_terminate as u8);
    p.push(status_code(m.last_step_status));
    let params = variables::parameter_values(&m.params);
    p.extend_from_slice(&(params.len() as u32).to_le_bytes());
    put_f64s(&mut p, &params);
    put_f64s(&mut p, &m.inputs.lambda);
    put_f64s(&mut p, &m.inputs.hand_force);
    put_f64s(&mut p, &m.rates.lambda);
    put_f64s(&mut p, &m.rates.hand_force);
    match &m.sim {
        Some(sim) => {
            p.push(1);
            sim.serialize(&mut p);
        }
        None => p.push(0),
    }
    let mut out = Vec::with_capacity(p.len() + 20);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(p.len() as u64).to_le_bytes());
    out.extend_from_slice(&p);
    out
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], FmuStateDecodeError> {
        if self.bytes.len() - self.pos < n {
            return Err(FmuStateDecodeError(format!(
                "truncated state: {what} needs {n} bytes at offset {}, {} left",
                self.pos,
                self.bytes.len() - self.pos
            )));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self, what: &str) -> Result<u8, FmuStateDecodeError> {
        Ok(self.take(1, what)?[0])
    }
    fn flag(&mut self, what: &str) -> Result<bool, FmuStateDecodeError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(FmuStateDecodeError(format!("{what}: invalid flag {b}"))),
        }
    }
    fn u32(&mut self, what: &str) -> Result<u32, FmuStateDecodeError> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().expect("4 bytes"),
        ))
    }
    fn f64(&mut self, what: &str) -> Result<f64, FmuStateDecodeError> {
        let v = f64::from_le_bytes(self.take(8, what)?.try_into().expect("8 bytes"));
        if v.is_finite() {
            Ok(v)
        } else {
            Err(FmuStateDecodeError(format!("{what} = {v} is not finite")))
        }
    }
    fn array<const K: usize>(&mut self, what: &str) -> Result<[f64; K], FmuStateDecodeError> {
        let mut a = [0.0; K];
        for v in &mut a {
            *v = self.f64(what)?;
        }
        Ok(a)
    }
}

/// Reads bytes written by [`encode_state`]; refuses anything else.
pub fn decode_state(bytes: &[u8]) -> Result<SavedState, FmuStateDecodeError> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(MAGIC.len(), "magic")? != MAGIC {
        return Err(FmuStateDecodeError(
            "not a LambdaArm FMU state (bad magic bytes)".into(),
        ));
    }
    let version = r.u32("version")?;
    if version != VERSION {
        return Err(FmuStateDecodeError(format!(
            "unsupported FMU state format version {version} (expected {VERSION})"
        )));
    }
    let len = u64::from_le_bytes(r.take(8, "length")?.try_into().expect("8 bytes"));
    let rest = (bytes.len() - r.pos) as u64;
    if len != rest {
        return Err(FmuStateDecodeError(format!(
            "payload length {len} does not match the {rest} bytes that follow the header"
        )));
    }
    let state = MachineState::from_code(r.u8("state")?)
        .ok_or_else(|| FmuStateDecodeError("invalid state machine state".into()))?;
    let start_time = r.f64("start time")?;
    let has_stop = r.flag("stop time flag")?;
    let stop = r.f64("stop time")?;
    let last_successful_time = r.f64("last successful time")?;
    let wants_to_terminate = r.flag("terminate flag")?;
    let last_step_status = status_from(r.u8("last step status")?)
        .ok_or_else(|| FmuStateDecodeError("invalid last step status".into()))?;
    let n = r.u32("parameter count")? as usize;
    let expected = variables::parameter_values(&Parameters::default()).len();
    if n != expected {
        return Err(FmuStateDecodeError(format!(
            "{n} parameters, expected {expected}"
        )));
    }
    let mut values = Vec::with_capacity(n);
    for _ in 0..n {
        values.push(r.f64("parameter")?);
    }
    let params = variables::parameters_from_values(&values);
    let inputs = Inputs {
        lambda: r.array::<MUSCLE_COUNT>("input")?,
        hand_force: r.array("input")?,
    };
    let rates = InputRates {
        lambda: r.array::<MUSCLE_COUNT>("input derivative")?,
        hand_force: r.array("input derivative")?,
    };
    let sim = if r.flag("simulator flag")? {
        let (sim, used) = Simulator::deserialize(&bytes[r.pos..])
            .map_err(|e| FmuStateDecodeError(format!("simulator: {e}")))?;
        r.pos += used;
        Some(sim)
    } else {
        None
    };
    if r.pos != bytes.len() {
        return Err(FmuStateDecodeError(format!(
            "{} unexpected bytes after the state",
            bytes.len() - r.pos
        )));
    }
    let needs_sim = matches!(
        state,
        MachineState::StepComplete | MachineState::StepFailed | MachineState::StepCanceled
    );
    if needs_sim && sim.is_none() {
        return Err(FmuStateDecodeError(format!(
            "state {} without a simulator",
            state.name()
        )));
    }
    if let Some(s) = &sim {
        if s.params() != &params {
            return Err(FmuStateDecodeError(
                "the simulator's parameters differ from the instance's".into(),
            ));
        }
    }
    Ok(SavedState::new(ModelPart {
        state,
        params,
        inputs,
        rates,
        start_time,
        stop_time: has_stop.then_some(stop),
        last_successful_time,
        wants_to_terminate,
        last_step_status,
        sim,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::Instance;

    #[test]
    fn round_trip_before_and_after_init() {
        let mut inst = Instance::new("t", None, false);
        assert_eq!(inst.setup_experiment(None, 0.5, Some(3.0)), Status::Ok);
        let s = SavedState::new(inst.model.clone());
        let d = decode_state(&encode_state(&s)).unwrap();
        assert_eq!(d.part, inst.model);
        inst.enter_initialization_mode();
        inst.exit_initialization_mode();
        assert_eq!(inst.do_step(0.5, 0.1), Status::Ok);
        let s = SavedState::new(inst.model.clone());
        let bytes = encode_state(&s);
        assert_eq!(decode_state(&bytes).unwrap().part, inst.model);
        for cut in [0, 5, 19, 20, bytes.len() / 2, bytes.len() - 1] {
            assert!(decode_state(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let mut bad = bytes.clone();
        bad[0] ^= 1;
        assert!(decode_state(&bad).is_err());
    }
}
