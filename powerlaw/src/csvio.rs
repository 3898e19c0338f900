//! Reading co-simulation output: our own CSV (unquoted header) and fmpy's
//! `write_csv` output (quoted header, `%.16e` numbers) alike.

use crate::error::{Error, Location};
use crate::Trajectory;
use std::io::Read;
use std::path::Path;

/// Which columns of the file hold what.
///
/// The optional columns carry exact derivatives. When `require_exact` is
/// false, an optional column that is absent from the file is simply not used
/// (a velocity or acceleration pair is used only when both axes are there);
/// when it is true, an absent named column is an error.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub time: String,
    pub x: String,
    pub y: String,
    pub vx: Option<String>,
    pub vy: Option<String>,
    pub ax: Option<String>,
    pub ay: Option<String>,
    pub require_exact: bool,
}

impl Columns {
    /// Hand position `hand.x`, `hand.y` (m), with the exact derivatives
    /// `hand.velocity.*` and `hand.acceleration.*` if the file has them.
    pub fn hand() -> Self {
        Columns {
            time: "time".into(),
            x: "hand.x".into(),
            y: "hand.y".into(),
            vx: Some("hand.velocity.x".into()),
            vy: Some("hand.velocity.y".into()),
            ax: Some("hand.acceleration.x".into()),
            ay: Some("hand.acceleration.y".into()),
            require_exact: false,
        }
    }

    /// Isometric hand force `hand.force.*` (N), with `hand.force_derivative.*`
    /// and `hand.force_second_derivative.*` if the file has them.
    pub fn force() -> Self {
        Columns {
            time: "time".into(),
            x: "hand.force.x".into(),
            y: "hand.force.y".into(),
            vx: Some("hand.force_derivative.x".into()),
            vy: Some("hand.force_derivative.y".into()),
            ax: Some("hand.force_second_derivative.x".into()),
            ay: Some("hand.force_second_derivative.y".into()),
            require_exact: false,
        }
    }

    /// Only time and the two position columns: derivatives will be numerical.
    pub fn positions(x: &str, y: &str) -> Self {
        Columns {
            time: "time".into(),
            x: x.into(),
            y: y.into(),
            vx: None,
            vy: None,
            ax: None,
            ay: None,
            require_exact: false,
        }
    }

    /// The same columns without the exact-derivative ones.
    pub fn without_exact(mut self) -> Self {
        self.vx = None;
        self.vy = None;
        self.ax = None;
        self.ay = None;
        self
    }
}

/// Reads a CSV file into a [`Trajectory`] (values in the file's units).
pub fn read_csv(path: &Path, cols: &Columns) -> Result<Trajectory, Error> {
    let file = std::fs::File::open(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_csv(std::io::BufReader::new(file), cols)
}

/// The 1-based line on which a record starts. The csv crate reports the
/// position where the previous record ended, before any empty lines it
/// skipped, so the newlines between there and the record are added.
fn record_line(data: &[u8], pos: &csv::Position) -> u64 {
    let start = (pos.byte() as usize).min(data.len());
    let skipped = data[start..]
        .iter()
        .take_while(|b| **b == b'\n' || **b == b'\r')
        .filter(|b| **b == b'\n')
        .count();
    pos.line() + skipped as u64
}

fn csv_error(e: csv::Error, data: &[u8]) -> Error {
    let line = e.position().map(|p| record_line(data, p));
    let message = match e.kind() {
        csv::ErrorKind::Utf8 { err, .. } => format!("invalid UTF-8 in field {}", err.field() + 1),
        _ => e.to_string(),
    };
    Error::Csv { line, message }
}

fn is_blank(r: &csv::StringRecord) -> bool {
    r.iter().all(|f| f.is_empty())
}

/// The header: the first record that is not blank (whitespace-only lines
/// count as blank), names trimmed and unquoted, a UTF-8 BOM removed.
fn read_header_record<I>(
    records: &mut I,
    csv_error: &dyn Fn(csv::Error) -> Error,
) -> Result<Vec<String>, Error>
where
    I: Iterator<Item = csv::Result<csv::StringRecord>>,
{
    for r in records.by_ref() {
        let r = r.map_err(csv_error)?;
        if !is_blank(&r) {
            return Ok(r
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let s = if i == 0 {
                        s.trim_start_matches('\u{feff}')
                    } else {
                        s
                    };
                    unquote(s.trim())
                })
                .collect());
        }
    }
    Err(Error::NoHeader)
}

/// The column names of a CSV file (its header row), e.g. to check names
/// before reading.
pub fn read_header(path: &Path) -> Result<Vec<String>, Error> {
    let data = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let data = &data[..];
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(data);
    read_header_record(&mut rdr.records(), &|e| csv_error(e, data))
}

/// A field that had blanks around its quotes reaches us still quoted
/// (the CSV rules only unquote at the very start of a field): unquote it.
fn unquote(s: &str) -> String {
    match s.strip_prefix('"').and_then(|r| r.strip_suffix('"')) {
        Some(inner) => inner.replace("\"\"", "\""),
        None => s.to_string(),
    }
}

/// Reads CSV text from any reader; see [`read_csv`].
pub fn parse_csv<R: Read>(mut input: R, cols: &Columns) -> Result<Trajectory, Error> {
    let mut data = Vec::new();
    input.read_to_end(&mut data).map_err(|e| Error::Csv {
        line: None,
        message: e.to_string(),
    })?;
    let data = &data[..];
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(data);
    let mut records = rdr.records();
    let csv_error = |e: csv::Error| csv_error(e, data);

    let header = read_header_record(&mut records, &csv_error)?;

    let find = |name: &str| -> Result<Option<usize>, Error> {
        let mut hits = header.iter().enumerate().filter(|(_, h)| *h == name);
        let first = hits.next().map(|(i, _)| i);
        if hits.next().is_some() {
            return Err(Error::DuplicateColumn {
                column: name.into(),
            });
        }
        Ok(first)
    };
    let missing = |name: &str| Error::MissingColumn {
        column: name.into(),
        available: header.clone(),
    };
    let required = |name: &str| find(name)?.ok_or_else(|| missing(name));
    let optional = |name: &Option<String>| -> Result<Option<(usize, String)>, Error> {
        match name {
            None => Ok(None),
            Some(n) => match find(n)? {
                Some(i) => Ok(Some((i, n.clone()))),
                None if cols.require_exact => Err(missing(n)),
                None => Ok(None),
            },
        }
    };
    // A derivative pair is used only when both axes are present.
    let pair = |a: &Option<String>, b: &Option<String>| -> Result<_, Error> {
        match (optional(a)?, optional(b)?) {
            (Some(a), Some(b)) => Ok(Some((a, b))),
            _ => Ok(None),
        }
    };

    let it = required(&cols.time)?;
    let ix = required(&cols.x)?;
    let iy = required(&cols.y)?;
    let vel = pair(&cols.vx, &cols.vy)?;
    let acc = pair(&cols.ax, &cols.ay)?;

    let mut traj = Trajectory {
        time: Vec::new(),
        x: Vec::new(),
        y: Vec::new(),
        vx: vel.as_ref().map(|_| Vec::new()),
        vy: vel.as_ref().map(|_| Vec::new()),
        ax: acc.as_ref().map(|_| Vec::new()),
        ay: acc.as_ref().map(|_| Vec::new()),
    };
    let mut wanted: Vec<(usize, &str)> = vec![
        (it, cols.time.as_str()),
        (ix, cols.x.as_str()),
        (iy, cols.y.as_str()),
    ];
    if let Some(((a, na), (b, nb))) = &vel {
        wanted.push((*a, na));
        wanted.push((*b, nb));
    }
    if let Some(((a, na), (b, nb))) = &acc {
        wanted.push((*a, na));
        wanted.push((*b, nb));
    }

    let mut values = vec![0.0; wanted.len()];
    let mut prev_time: Option<f64> = None;
    for rec in records {
        let rec = rec.map_err(csv_error)?;
        if is_blank(&rec) {
            continue;
        }
        let line = rec.position().map(|p| record_line(data, p)).unwrap_or(0);
        if rec.len() != header.len() {
            return Err(Error::RowLength {
                line,
                expected: header.len(),
                found: rec.len(),
            });
        }
        for (slot, &(idx, name)) in values.iter_mut().zip(&wanted) {
            let field = unquote(&rec[idx]);
            let field = field.as_str();
            let v: f64 = field.parse().map_err(|_| Error::BadNumber {
                line,
                column: name.to_string(),
                value: field.to_string(),
            })?;
            if !v.is_finite() {
                return Err(Error::NonFinite {
                    at: Location::Line(line),
                    column: name.to_string(),
                    value: field.to_string(),
                });
            }
            *slot = v;
        }
        let t = values[0];
        if let Some(p) = prev_time {
            if t <= p {
                return Err(Error::TimeNotIncreasing {
                    at: Location::Line(line),
                    previous: p,
                    value: t,
                });
            }
        }
        prev_time = Some(t);
        traj.time.push(t);
        traj.x.push(values[1]);
        traj.y.push(values[2]);
        let exact = [&mut traj.vx, &mut traj.vy, &mut traj.ax, &mut traj.ay];
        for (v, value) in exact.into_iter().flatten().zip(&values[3..]) {
            v.push(*value);
        }
    }
    Ok(traj)
}
