//! Packaging of the project's FMUs, LambdaArm and FlashArm, FMI 2.0 and
//! FMI 3.0.
//!
//! Everything in an archive is generated here from two sources only: the
//! model's table of variables (`lambda_arm::fmi::Model::table`, for
//! LambdaArm `lambda_arm::variables`) and the FMI layers' constants (token,
//! log categories, capability flags). The binary reads the same table, so
//! value references, start values and the GUID / instantiationToken of
//! `modelDescription.xml` agree with the binary by construction.
//!
//! - `modelDescription.xml` comes from [`model_description`] (one tree per
//!   version, written by one XML writer), `documentation/index.html` from
//!   [`documentation`]; [`model_description_xml`] and
//!   [`documentation_html`] are LambdaArm's FMI 2.0 ones.
//! - [`build_fmu_for`] writes the zip from a built `libLambdaArm.so` (one
//!   library serves both versions: fmi2* and fmi3* names do not clash).
//! - [`build_cdylib`], [`build_default_fmu`] and [`build_default_fmu3`]
//!   build the library with cargo and package it to
//!   `target/fmu/LambdaArm.fmu` and `target/fmu/fmi3/LambdaArm.fmu` (used by
//!   the `fmu` binary and by other crates' tests); [`build_cdylib_of`] and
//!   [`build_default_fmu_of`] do the same for any model of [`MODELS`]
//!   (`target/fmu/FlashArm.fmu`, `target/fmu/fmi3/FlashArm.fmu`).

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

use lambda_arm::fmi::{Causality, Initial, Model, Unit, VarType, Variability, Variable};
use lambda_arm::{FlashArm, LambdaArm};

mod fmi2;
mod fmi3;
mod fmi_api;
mod xml;
pub use fmi_api::{guid, Capabilities, CAPABILITIES, LOG_CATEGORIES, MODEL_IDENTIFIER};
pub use xml::escape;
use xml::Element;

/// The FMI versions the packager writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

impl FmiVersion {
    /// The `fmiVersion` attribute.
    pub fn name(self) -> &'static str {
        match self {
            FmiVersion::V2 => "2.0",
            FmiVersion::V3 => "3.0",
        }
    }

    /// The folder of the Linux x86-64 binary: FMI 2.0 names platforms
    /// `linux64`, FMI 3.0 by `<arch>-<os>` tuples.
    pub fn platform_dir(self) -> &'static str {
        match self {
            FmiVersion::V2 => "linux64",
            FmiVersion::V3 => "x86_64-linux",
        }
    }

    /// The archive path of model `M`'s shared library.
    pub fn binary_path<M: Model>(self) -> String {
        format!(
            "binaries/{}/{}.so",
            self.platform_dir(),
            M::MODEL_IDENTIFIER
        )
    }
}

/// Name of the generated archive.
pub const FMU_FILE_NAME: &str = "LambdaArm.fmu";

/// The models the packager writes: model identifier and the cargo package
/// of its shared library (one cdylib crate per model, `cdylibs/`).
pub const MODELS: [(&str, &str); 2] = [
    (LambdaArm::MODEL_IDENTIFIER, CDYLIB_PACKAGE),
    (FlashArm::MODEL_IDENTIFIER, "flash-arm-cdylib"),
];

/// The cargo package of model `id`'s shared library.
pub fn cdylib_package(id: &str) -> Option<&'static str> {
    MODELS.iter().find(|(m, _)| *m == id).map(|(_, p)| *p)
}

/// Default experiment of the model description (the paper's trials last 10 s;
/// 1 ms is the internal integration step).
pub const DEFAULT_START_TIME: f64 = 0.0;
pub const DEFAULT_STOP_TIME: f64 = 10.0;
pub const DEFAULT_STEP_SIZE: f64 = 0.001;

/// generationDateAndTime when SOURCE_DATE_EPOCH is not set: a fixed instant,
/// so that two builds of the same source give byte-identical XML.
pub const FIXED_GENERATION_TIME: &str = "2026-01-01T00:00:00Z";

/// Errors of packaging.
#[derive(Debug)]
pub struct Error(pub String);

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

impl From<io::Error> for Error {
    fn from(e: io::Error) -> Self {
        Error(e.to_string())
    }
}

impl From<zip::result::ZipError> for Error {
    fn from(e: zip::result::ZipError) -> Self {
        Error(format!("zip: {e}"))
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// Formats a real so that it parses back to the same f64 (Rust's shortest
/// round-trip representation, a valid xs:double). Non-finite values have no
/// place in the model description.
pub fn format_real(x: f64) -> String {
    assert!(
        x.is_finite(),
        "non-finite value {x} in the model description"
    );
    format!("{x:?}")
}

pub(crate) fn bool_str(b: bool) -> &'static str {
    if b {
        "true"
    } else {
        "false"
    }
}

/// The FMI attribute value of a causality.
pub fn causality_str(c: Causality) -> &'static str {
    c.attribute()
}

/// The FMI attribute value of a variability.
pub fn variability_str(v: Variability) -> &'static str {
    v.attribute()
}

/// The FMI attribute value of `initial`, `None` where the attribute is omitted.
pub fn initial_str(i: Initial) -> Option<&'static str> {
    i.attribute()
}

/// Days since 1970-01-01 to (year, month, day), proleptic Gregorian
/// (H. Hinnant's civil_from_days).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

/// A Unix time as xs:dateTime in UTC.
pub fn format_date_time(unix_seconds: i64) -> String {
    let days = unix_seconds.div_euclid(86_400);
    let secs = unix_seconds.rem_euclid(86_400);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

/// generationDateAndTime: SOURCE_DATE_EPOCH (reproducible-builds convention)
/// if set and valid, else [`FIXED_GENERATION_TIME`].
pub fn generation_date_and_time() -> String {
    std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .map(format_date_time)
        .unwrap_or_else(|| FIXED_GENERATION_TIME.to_string())
}

/// The outputs of `M`, in table order.
pub(crate) fn outputs<M: Model>() -> impl Iterator<Item = &'static Variable<M::Field>> {
    M::table()
        .iter()
        .filter(|v| v.causality == Causality::Output)
}

/// The InitialUnknowns of `M` (the same in both versions), in table order.
pub(crate) fn initial_unknowns<M: Model>() -> impl Iterator<Item = &'static Variable<M::Field>> {
    M::table().iter().filter(|v| fmi2::is_initial_unknown(v))
}

fn index_of(v: &Variable<lambda_arm::variables::Field>) -> usize {
    LambdaArm::table()
        .iter()
        .position(|w| w.value_reference == v.value_reference)
        .expect("a variable of the table")
        + 1
}

/// 1-based indices (ModelVariables order) of LambdaArm's outputs.
pub fn output_indices() -> Vec<usize> {
    outputs::<LambdaArm>().map(index_of).collect()
}

/// 1-based indices of LambdaArm's InitialUnknowns: the outputs with initial
/// calculated (or approx) and the calculated parameters, in index order.
pub fn initial_unknown_indices() -> Vec<usize> {
    initial_unknowns::<LambdaArm>().map(index_of).collect()
}

/// The root element with the attributes both versions write; `token` is
/// the name of the identity attribute (`guid`, `instantiationToken`).
pub(crate) fn root<M: Model>(version: &'static str, token: &'static str) -> Element {
    Element::new("fmiModelDescription")
        .on_lines()
        .attr("fmiVersion", version)
        .attr("modelName", M::MODEL_IDENTIFIER)
        .attr(token, M::token())
        .attr("description", M::DESCRIPTION)
        .attr("version", env!("CARGO_PKG_VERSION"))
        .attr("license", env!("CARGO_PKG_LICENSE"))
        .attr(
            "generationTool",
            concat!("lambda-arm fmu packager ", env!("CARGO_PKG_VERSION")),
        )
        .attr("generationDateAndTime", generation_date_and_time())
        .attr("variableNamingConvention", "structured")
}

fn unit(u: &Unit) -> Element {
    let exps: Vec<(&'static str, i32)> = [("kg", u.kg), ("m", u.m), ("s", u.s), ("rad", u.rad)]
        .into_iter()
        .filter(|(_, e)| *e != 0)
        .collect();
    let e = Element::new("Unit").attr("name", u.name);
    if exps.is_empty() {
        // The dimensionless unit "1": no base-unit exponents.
        e
    } else {
        let mut base = Element::new("BaseUnit");
        for (n, x) in exps {
            base = base.attr(n, x.to_string());
        }
        e.child(base)
    }
}

/// `<UnitDefinitions>`: every unit the model uses (the same in 2.0 and 3.0).
pub(crate) fn unit_definitions<M: Model>() -> Element {
    Element::new("UnitDefinitions").children(M::units().iter().map(unit))
}

pub(crate) fn default_experiment() -> Element {
    Element::new("DefaultExperiment")
        .attr("startTime", format_real(DEFAULT_START_TIME))
        .attr("stopTime", format_real(DEFAULT_STOP_TIME))
        .attr("stepSize", format_real(DEFAULT_STEP_SIZE))
}

/// `modelDescription.xml` of model `M` for one FMI version.
pub fn model_description<M: Model>(version: FmiVersion) -> String {
    match version {
        FmiVersion::V2 => fmi2::model_description::<M>(),
        FmiVersion::V3 => fmi3::model_description::<M>(),
    }
}

/// LambdaArm's FMI 2.0 `modelDescription.xml`.
pub fn model_description_xml() -> String {
    model_description::<LambdaArm>(FmiVersion::V2)
}

/// LambdaArm's FMI 3.0 `modelDescription.xml`.
pub fn model_description_xml3() -> String {
    model_description::<LambdaArm>(FmiVersion::V3)
}

fn opt_real(x: Option<f64>) -> String {
    x.map(format_real).unwrap_or_default()
}

fn start_text<F>(v: &Variable<F>) -> String {
    match (v.var_type, v.start) {
        (VarType::Boolean, Some(s)) => bool_str(s != 0.0).to_string(),
        (_, s) => opt_real(s),
    }
}

fn variable_rows<M: Model>(
    html: &mut String,
    version: FmiVersion,
    pred: impl Fn(&Variable<M::Field>) -> bool,
) {
    html.push_str(
        "<table>\n<thead><tr><th>name</th><th>type</th><th>vr</th><th>causality</th><th>variability</th><th>initial</th><th>unit</th><th>start</th><th>min</th><th>max</th><th>description</th></tr></thead>\n<tbody>\n",
    );
    for v in M::table().iter().filter(|v| pred(v)) {
        let ty = match version {
            FmiVersion::V2 => v.var_type.fmi2_name(),
            FmiVersion::V3 => v.var_type.fmi3_name(),
        };
        let _ = writeln!(
            html,
            "<tr><td><code>{}</code></td><td>{ty}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&v.name),
            v.value_reference,
            causality_str(v.causality),
            variability_str(v.variability),
            initial_str(v.initial).unwrap_or(""),
            v.unit.map(|u| escape(u.name)).unwrap_or_default(),
            start_text(v),
            opt_real(v.min),
            opt_real(v.max),
            escape(&v.description),
        );
    }
    html.push_str("</tbody>\n</table>\n");
}

const DOC_HEAD: &str = r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body { font-family: sans-serif; max-width: 72em; margin: 2em auto; line-height: 1.4; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.4em; text-align: left; vertical-align: top; }
th { background: #eee; }
code { font-size: 0.95em; }
.eq { margin-left: 2em; font-family: serif; }
</style>
</head>
<body>
"#;

fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The capability lines of the documentation for one version.
fn capabilities_html<M: Model>(html: &mut String, version: FmiVersion) {
    let id = M::MODEL_IDENTIFIER;
    let (what, token) = match version {
        FmiVersion::V2 => ("FMI 2.0 Co-Simulation", "GUID"),
        FmiVersion::V3 => ("FMI 3.0 Co-Simulation", "instantiationToken"),
    };
    let _ = writeln!(
        html,
        "<li>{what}, model identifier <code>{id}</code>, binary <code>{}</code></li>",
        version.binary_path::<M>()
    );
    let _ = writeln!(html, "<li>{token} <code>{}</code></li>", escape(M::token()));
    let (lines, max_order): (Vec<(&str, bool)>, u32) = match version {
        FmiVersion::V2 => {
            let c = lambda_arm::fmi2::CAPABILITIES;
            let lines = vec![
                (
                    "variable communication step size",
                    c.can_handle_variable_communication_step_size,
                ),
                (
                    "interpolates inputs (first-order input derivatives)",
                    c.can_interpolate_inputs,
                ),
                ("get and set FMU state", c.can_get_and_set_fmu_state),
                ("serialize FMU state", c.can_serialize_fmu_state),
                ("directional derivatives", c.provides_directional_derivative),
                (
                    "several instances per process",
                    !c.can_be_instantiated_only_once_per_process,
                ),
            ];
            (lines, c.max_output_derivative_order)
        }
        FmiVersion::V3 => {
            let c = lambda_arm::fmi3::CAPABILITIES;
            let lines = vec![
                (
                    "variable communication step size",
                    c.can_handle_variable_communication_step_size,
                ),
                (
                    "intermediate update (inputs ramp linearly over each internal step to the values the master gives)",
                    c.provides_intermediate_update,
                ),
                (
                    "early return when the master asks in an intermediate update",
                    c.can_return_early_after_intermediate_update,
                ),
                (
                    "Event Mode (entered only when the master uses it; the FMU has no events of its own)",
                    c.has_event_mode,
                ),
                ("get and set FMU state", c.can_get_and_set_fmu_state),
                ("serialize FMU state", c.can_serialize_fmu_state),
                (
                    "directional or adjoint derivatives",
                    c.provides_directional_derivatives || c.provides_adjoint_derivatives,
                ),
                (
                    "several instances per process",
                    !c.can_be_instantiated_only_once_per_process,
                ),
            ];
            (lines, c.max_output_derivative_order)
        }
    };
    for (what, b) in lines {
        let _ = writeln!(html, "<li>{what}: {}</li>", yes_no(b));
    }
    let _ = writeln!(
        html,
        "<li>maximum output derivative order: {max_order}</li>"
    );
}

/// `documentation/index.html` of model `M` for one FMI version: the
/// model's own summary, the capabilities, and a table of every variable.
pub fn documentation<M: Model>(version: FmiVersion) -> String {
    let title = format!("{} FMU (FMI {})", M::MODEL_IDENTIFIER, version.name());
    let mut html = DOC_HEAD.replace("{title}", &escape(&title));
    html.push_str(M::documentation_html());
    html.push_str("<h2>Capabilities</h2>\n<ul>\n");
    capabilities_html::<M>(&mut html, version);
    let cats: Vec<String> = LOG_CATEGORIES
        .iter()
        .map(|(n, _)| format!("<code>{}</code>", escape(n)))
        .collect();
    let _ = writeln!(html, "<li>log categories: {}</li>", cats.join(", "));
    let _ = writeln!(
        html,
        "<li>default experiment: {} s to {} s, step {} s</li>",
        format_real(DEFAULT_START_TIME),
        format_real(DEFAULT_STOP_TIME),
        format_real(DEFAULT_STEP_SIZE)
    );
    html.push_str("</ul>\n");

    html.push_str(
        "<h2>Variables</h2>\n<p>Every variable of <code>modelDescription.xml</code>, in its order. \
         Value references (vr) are unique across all types (the FMI 2.0 and 3.0 FMUs use the same \
         numbers). Units are defined in the model description's UnitDefinitions.</p>\n",
    );
    let groups: [(&str, Causality); 5] = [
        ("Inputs", Causality::Input),
        ("Outputs", Causality::Output),
        ("Calculated parameters", Causality::CalculatedParameter),
        ("Parameters", Causality::Parameter),
        ("Independent variable", Causality::Independent),
    ];
    for (title, c) in groups {
        let _ = writeln!(html, "<h3>{title}</h3>");
        variable_rows::<M>(&mut html, version, |v| v.causality == c);
    }
    html.push_str("</body>\n</html>\n");
    html
}

/// LambdaArm's FMI 2.0 `documentation/index.html`.
pub fn documentation_html() -> String {
    documentation::<LambdaArm>(FmiVersion::V2)
}

/// LambdaArm's FMI 3.0 `documentation/index.html`.
pub fn documentation_html3() -> String {
    documentation::<LambdaArm>(FmiVersion::V3)
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary path next to `out` that no other thread or process uses.
fn temp_path_for(out: &Path) -> PathBuf {
    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = out
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| FMU_FILE_NAME.to_string());
    out.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

fn write_zip<M: Model>(version: FmiVersion, so_path: &Path, tmp: &Path) -> Result<()> {
    let so =
        std::fs::read(so_path).map_err(|e| Error(format!("reading {}: {e}", so_path.display())))?;
    let file = File::create(tmp)?;
    let mut zip = zip::ZipWriter::new(io::BufWriter::new(file));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        // The fastest level: the archive is packed on every `reproduce`,
        // and the default level took a tenth of its time for a few % less.
        .compression_level(Some(1))
        // A fixed modification time keeps the archive reproducible.
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    let xml = model_description::<M>(version);
    let html = documentation::<M>(version);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".to_string(), xml.as_bytes()),
        (version.binary_path::<M>(), so.as_slice()),
        ("documentation/index.html".to_string(), html.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name, options)?;
        zip.write_all(bytes)?;
    }
    let mut w = zip.finish()?;
    w.flush()?;
    w.get_ref().sync_all()?;
    Ok(())
}

/// Writes the FMU archive of model `M` for `version` to `out_path`:
/// `modelDescription.xml` at the root, `so_path` as
/// `binaries/<platform>/<modelIdentifier>.so` and `documentation/index.html`,
/// all deflated. The archive is written to a temporary file next to
/// `out_path` and renamed into place, so concurrent builders and readers
/// never see a partial file. Returns `out_path`.
pub fn build_fmu_for<M: Model>(
    version: FmiVersion,
    so_path: &Path,
    out_path: &Path,
) -> Result<PathBuf> {
    if let Some(dir) = out_path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)?;
        }
    }
    let tmp = temp_path_for(out_path);
    let result =
        write_zip::<M>(version, so_path, &tmp).and_then(|_| Ok(std::fs::rename(&tmp, out_path)?));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map(|_| out_path.to_path_buf())
}

/// LambdaArm's FMI 2.0 archive ([`build_fmu_for`]).
pub fn build_fmu(so_path: &Path, out_path: &Path) -> Result<PathBuf> {
    build_fmu_for::<LambdaArm>(FmiVersion::V2, so_path, out_path)
}

/// LambdaArm's FMI 3.0 archive ([`build_fmu_for`]).
pub fn build_fmu3(so_path: &Path, out_path: &Path) -> Result<PathBuf> {
    build_fmu_for::<LambdaArm>(FmiVersion::V3, so_path, out_path)
}

/// The cargo profile the shared library is built with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    Debug,
    Release,
}

impl Profile {
    /// Parses `debug` / `release` (also cargo's `dev`).
    pub fn parse(s: &str) -> Option<Profile> {
        match s {
            "debug" | "dev" => Some(Profile::Debug),
            "release" => Some(Profile::Release),
            _ => None,
        }
    }

    /// The folder under the target directory.
    pub fn dir(self) -> &'static str {
        match self {
            Profile::Debug => "debug",
            Profile::Release => "release",
        }
    }
}

/// The workspace root (the folder of the root Cargo.toml).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu/ lies in the workspace root")
        .to_path_buf()
}

/// The cargo target directory: `CARGO_TARGET_DIR` (relative to the workspace
/// root) if set; else the target directory the running program was built
/// into (the nearest ancestor of the executable, up to `<target>/<profile>/deps`,
/// with cargo's `CACHEDIR.TAG`), so `cargo test --target-dir X` packages
/// into X; else `<workspace>/target`.
pub fn target_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR").filter(|d| !d.is_empty()) {
        return workspace_root().join(d);
    }
    if let Ok(exe) = std::env::current_exe() {
        for dir in exe.ancestors().skip(1).take(3) {
            if dir.join("CACHEDIR.TAG").is_file() {
                return dir.to_path_buf();
            }
        }
    }
    workspace_root().join("target")
}

/// Where [`build_default_fmu_of`] writes model `id`'s FMU of `version`:
/// `<target>/fmu/<id>.fmu` (FMI 2.0), `<target>/fmu/fmi3/<id>.fmu` (FMI
/// 3.0: the same file name, so masters find the same modelIdentifier).
pub fn default_path_for(id: &str, version: FmiVersion) -> PathBuf {
    let dir = target_dir().join("fmu");
    let dir = match version {
        FmiVersion::V2 => dir,
        FmiVersion::V3 => dir.join("fmi3"),
    };
    dir.join(format!("{id}.fmu"))
}

/// Where [`build_default_fmu`] writes: `<target>/fmu/LambdaArm.fmu`.
pub fn default_fmu_path() -> PathBuf {
    default_path_for(LambdaArm::MODEL_IDENTIFIER, FmiVersion::V2)
}

/// Where [`build_default_fmu3`] writes: `<target>/fmu/fmi3/LambdaArm.fmu`.
pub fn default_fmu3_path() -> PathBuf {
    default_path_for(LambdaArm::MODEL_IDENTIFIER, FmiVersion::V3)
}

fn cargo() -> std::ffi::OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| env!("CARGO").into())
}

/// The cargo package of LambdaArm's shared library.
pub const CDYLIB_PACKAGE: &str = "lambda-arm-cdylib";

/// Builds the `lambda-arm-cdylib` crate with cargo (same target directory)
/// and returns the path of `libLambdaArm.so`.
pub fn build_cdylib(profile: Profile) -> Result<PathBuf> {
    build_cdylib_for(CDYLIB_PACKAGE, MODEL_IDENTIFIER, profile)
}

/// Builds a model's cdylib crate `package` (whose `[lib] name` is the
/// model identifier `lib_name`) and returns the path of `lib<lib_name>.so`.
pub fn build_cdylib_for(package: &str, lib_name: &str, profile: Profile) -> Result<PathBuf> {
    let root = workspace_root();
    let mut cmd = Command::new(cargo());
    cmd.current_dir(&root)
        .args(["build", "-p", package, "--lib"])
        .arg("--target-dir")
        .arg(target_dir());
    if profile == Profile::Release {
        cmd.arg("--release");
    }
    let out = cmd
        .output()
        .map_err(|e| Error(format!("running cargo build: {e}")))?;
    if !out.status.success() {
        return Err(Error(format!(
            "cargo build -p {package} --lib failed ({}):\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    let so = target_dir()
        .join(profile.dir())
        .join(format!("lib{lib_name}.so"));
    if !so.is_file() {
        return Err(Error(format!(
            "cargo built, but {} is missing",
            so.display()
        )));
    }
    Ok(so)
}

/// Builds model `M`'s shared library (its package of [`MODELS`]) and
/// returns the path of `lib<modelIdentifier>.so`.
pub fn build_cdylib_of<M: Model>(profile: Profile) -> Result<PathBuf> {
    let id = M::MODEL_IDENTIFIER;
    let package =
        cdylib_package(id).ok_or_else(|| Error(format!("no cdylib package for model {id}")))?;
    build_cdylib_for(package, id, profile)
}

/// A result worth keeping for the rest of the process, by key.
type Cache =
    std::sync::Mutex<std::collections::HashMap<String, std::result::Result<PathBuf, String>>>;

/// `make()` once per key and process (the lock is held while it runs, so
/// concurrent callers wait for the first one's result).
fn once(
    cache: &'static OnceLock<Cache>,
    key: String,
    make: impl FnOnce() -> Result<PathBuf>,
) -> Result<PathBuf> {
    let mut map = cache
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    map.entry(key)
        .or_insert_with(|| make().map_err(|e| e.0))
        .clone()
        .map_err(Error)
}

/// Builds model `M`'s library in release (once per process) and packages
/// it for `version` to [`default_path_for`] (once per process and version).
/// Safe to call from several test processes at once: cargo serializes the
/// builds, and the archive is renamed into place.
pub fn build_default_fmu_of<M: Model>(version: FmiVersion) -> Result<PathBuf> {
    static LIBS: OnceLock<Cache> = OnceLock::new();
    static FMUS: OnceLock<Cache> = OnceLock::new();
    let id = M::MODEL_IDENTIFIER;
    once(&FMUS, format!("{id} {}", version.name()), || {
        let so = once(&LIBS, id.to_string(), || {
            build_cdylib_of::<M>(Profile::Release)
        })?;
        build_fmu_for::<M>(version, &so, &default_path_for(id, version))
    })
}

/// Builds the library in release and packages it to
/// `target/fmu/LambdaArm.fmu` (once per process).
pub fn build_default_fmu() -> Result<PathBuf> {
    build_default_fmu_of::<LambdaArm>(FmiVersion::V2)
}

/// [`build_default_fmu`] for FMI 3.0: `target/fmu/fmi3/LambdaArm.fmu`.
pub fn build_default_fmu3() -> Result<PathBuf> {
    build_default_fmu_of::<LambdaArm>(FmiVersion::V3)
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests3;
