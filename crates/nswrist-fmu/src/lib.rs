//! FMI 2.0 co-simulation of the simulator's closed loop: the `fmi2…` entry points (this
//! crate's shared library is the FMU's binary), the `modelDescription.xml` beside them
//! ([`model_description`], written through serde from typed structs), and the archive
//! ([`archive`]) that `nswrist fmu` writes, with the check of the library it packs
//! ([`library`]). Kept apart from the C ABI of the robot-side cycle (`nswrist-ffi`),
//! which links the core crates only.
//!
//! The declarations follow the FMI 2.0 standard's `fmi2FunctionTypes.h` and
//! `fmi2TypesPlatform.h` (written here, not copied). An instance reads the scenario TOML
//! from its `resources/`, applies the parameters that were changed from their start values
//! as `--set` overrides (the same [`Scenario::from_toml_str`] the CLI calls), builds a
//! [`Simulation`] in `fmi2ExitInitializationMode` and takes its first sample there
//! (t = 0). Each `fmi2DoStep` of one sample time takes the next sample, so the outputs at
//! the communication point t = k·Ts are row k of `nswrist simulate`'s trace.
//!
//! Variables (value references):
//! - Real outputs 0..=7: `alpha`, `beta`, `gamma` (true, rad), `d1`, `d2` (true limb
//!   lengths, m; 0 on the chain plant), `v1`, `v2` (Euler rates held, rad/s),
//!   `uncertainty` (the predictive estimator's, rad; 0 otherwise);
//! - Integer outputs 0..=2: `stage`, `prediction_only` (samples in a row without a
//!   correction), `failed_limb` (the limb the drive-fault guard judged failed, 0: none);
//! - Boolean outputs 0..=3: the fault flags `reading_missing`, `outlier_rejected`,
//!   `estimate_lost`, `drive_fault` (the robot cycle's status, [`BOOLEAN_OUTPUTS`]);
//! - parameters from 100, one value-reference space for both types: every number of the
//!   scenario's `[controller]` table (`controller.k1`, …), `goal.alpha`, `goal.beta`,
//!   `goal.gamma`, and `disturbance.amplitude` when the disturbance has one; on the robot
//!   plant the drives' and the sensor's faults ([`DEVICE_PARAMETERS`]: `actuator.lag`,
//!   `sensor.dropout`, …), and with `sensor.fk = "predictive"` every `estimator.*` key.
//!   Reals where the scenario's value is a float, Integers where it is an integer
//!   (`actuator.delay`, `sensor.dropout_burst`, `estimator.max_rejections`, …).

#![deny(missing_docs)]

use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::io::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};

use nswrist_sim::{Record, Scenario, Simulation, Step};
use serde::Serialize;

pub mod library;

/// The file name (without `.so`) of the library in the FMU, and its `modelIdentifier`.
pub const MODEL_IDENTIFIER: &str = "nswrist_fmu";

/// The name of the scenario file in the FMU's `resources/`.
pub const SCENARIO_RESOURCE: &str = "scenario.toml";

/// The Real outputs, in value-reference order.
pub const REAL_OUTPUTS: [(&str, &str); 8] = [
    ("alpha", "true alpha, rad"),
    ("beta", "true beta, rad"),
    ("gamma", "true gamma, rad"),
    ("d1", "true length of limb 1, m (0 on the chain plant)"),
    ("d2", "true length of limb 2, m (0 on the chain plant)"),
    ("v1", "Euler rate v1 held over the sample, rad/s"),
    ("v2", "Euler rate v2 held over the sample, rad/s"),
    (
        "uncertainty",
        "the predictive estimator's standard deviation of the estimate's angle, rad (0 for the incremental FK)",
    ),
];

/// The Integer outputs, in value-reference order.
pub const INTEGER_OUTPUTS: [(&str, &str); 3] = [
    ("stage", "the controller's stage (0 when it has none)"),
    (
        "prediction_only",
        "samples in a row, this one included, whose readings did not correct the estimate (missing or refused)",
    ),
    (
        "failed_limb",
        "the limb the drive-fault guard judged failed, 1 or 2 (0: none, or no guard)",
    ),
];

/// The Boolean outputs (the robot cycle's fault flags), in value-reference order.
pub const BOOLEAN_OUTPUTS: [(&str, &str); 4] = [
    ("reading_missing", "this sample's readings were missing"),
    (
        "outlier_rejected",
        "the predictive estimator refused this sample's readings as an outlier",
    ),
    (
        "estimate_lost",
        "the predicted uncertainty passed estimator.lost_bound: the rates are zero",
    ),
    (
        "drive_fault",
        "the drive-fault guard (actuator.guard) holds the other limb: failed_limb did not follow its command",
    ),
];

/// The keys of the robot plant's devices that are parameters of its FMU (the drives and
/// the sensor's faults), when the scenario's value is a number.
pub const DEVICE_PARAMETERS: [&str; 10] = [
    "actuator.lag",
    "actuator.delay",
    "actuator.rate_limit",
    "actuator.guard",
    "actuator.guard_after",
    "sensor.delay",
    "sensor.dropout",
    "sensor.dropout_burst",
    "sensor.outlier_rate",
    "sensor.outlier_size",
];

/// The first value reference of the Real parameters.
pub const FIRST_PARAMETER: u32 = 100;

/// Why an FMU cannot be described or instantiated.
#[derive(Debug)]
pub enum FmuError {
    /// The scenario does not parse or validate.
    Scenario(nswrist_sim::SimError),
    /// The scenario cannot be run as an FMU (named reason).
    Unsupported(String),
    /// The model description or the archive could not be written.
    Write(String),
    /// The library to pack is not a shared object of this platform (what it is instead).
    NotALibrary(String),
    /// The library to pack lacks these FMI calls.
    MissingExports(Vec<&'static str>),
}

impl std::fmt::Display for FmuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Scenario(e) => write!(f, "scenario: {e}"),
            Self::Unsupported(why) => write!(f, "cannot make an FMU: {why}"),
            Self::Write(why) => write!(f, "cannot write the FMU: {why}"),
            Self::NotALibrary(what) => f.write_str(what),
            Self::MissingExports(missing) => write!(
                f,
                "the shared object does not export {} of the FMU's functions: {}",
                missing.len(),
                missing.join(", ")
            ),
        }
    }
}

impl std::error::Error for FmuError {}

/// How a parameter goes back into the scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    /// A float of a table: `table.key=value`.
    Key,
    /// An integer of a table: `table.key=value` with a whole value.
    IntegerKey,
    /// Element i of `goal.euler`.
    Goal(usize),
}

/// A parameter of the FMU: a Real, or an Integer ([`Parameter::is_integer`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The variable name, which is also the scenario key (`controller.k1`), except for the
    /// goal (`goal.alpha` … for `goal.euler`).
    pub name: String,
    /// Its value in the scenario (a whole number for an Integer).
    pub start: f64,
    target: Target,
}

impl Parameter {
    /// True for an Integer parameter (`actuator.delay`), false for a Real one.
    pub fn is_integer(&self) -> bool {
        self.target == Target::IntegerKey
    }
}

/// The parameters of a scenario, in value-reference order from [`FIRST_PARAMETER`].
///
/// # Errors
/// [`FmuError::Scenario`] when the scenario does not parse.
pub fn parameters(scenario_text: &str) -> Result<Vec<Parameter>, FmuError> {
    let scenario =
        Scenario::from_toml_str(scenario_text, "fmu", &[]).map_err(FmuError::Scenario)?;
    let resolved = scenario.to_toml_string().map_err(FmuError::Scenario)?;
    let mut table: toml::Table = toml::from_str(&resolved)
        .map_err(|e| FmuError::Unsupported(format!("resolved scenario: {e}")))?;
    if scenario.sensor.fk == nswrist_sim::EstimatorKind::Predictive {
        // The filter's own parameters at their defaults where not given; its model of the
        // devices only where given, else it follows the plant's parameters.
        let own = nswrist_sim::EstimatorSpec {
            length_std: None,
            sensor_delay: None,
            actuator_lag: None,
            actuator_delay: None,
            actuator_rate_limit: None,
            ..nswrist_control::PredictiveParams::default().into()
        };
        let defaults = toml::Table::try_from(own)
            .map_err(|e| FmuError::Unsupported(format!("estimator defaults: {e}")))?;
        if let toml::Value::Table(given) = table
            .entry("estimator")
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        {
            for (key, value) in defaults {
                given.entry(key).or_insert(value);
            }
        }
    }
    let mut out = Vec::new();
    let mut numbers = |table_name: &str, only: Option<&[&str]>| {
        if let Some(toml::Value::Table(t)) = table.get(table_name) {
            for (key, value) in t {
                let name = format!("{table_name}.{key}");
                if only.is_some_and(|o| !o.contains(&name.as_str())) {
                    continue;
                }
                let (start, target) = match value {
                    toml::Value::Float(x) => (*x, Target::Key),
                    // Counts and delays: far inside f64's exact integers.
                    toml::Value::Integer(i) => (*i as f64, Target::IntegerKey),
                    _ => continue,
                };
                out.push(Parameter {
                    name,
                    start,
                    target,
                });
            }
        }
    };
    numbers("controller", None);
    numbers("disturbance", Some(&["disturbance.amplitude"]));
    if scenario.plant == nswrist_sim::PlantKind::Robot {
        numbers("actuator", Some(&DEVICE_PARAMETERS));
        numbers("sensor", Some(&DEVICE_PARAMETERS));
        if scenario.sensor.fk == nswrist_sim::EstimatorKind::Predictive {
            numbers("estimator", None);
        }
    }
    let goal = scenario.goal.to_euler().to_array();
    for (i, (name, start)) in ["alpha", "beta", "gamma"].iter().zip(goal).enumerate() {
        out.push(Parameter {
            name: format!("goal.{name}"),
            start,
            target: Target::Goal(i),
        });
    }
    Ok(out)
}

/// A deterministic GUID for a scenario text (FNV-1a 64 of the bytes, twice with two
/// offsets): the library checks it against the one `fmi2Instantiate` is given.
pub fn guid(scenario_text: &str) -> String {
    let fnv = |seed: u64| {
        scenario_text.bytes().fold(seed, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        })
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x8422_2325_cbf2_9ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// `<fmiModelDescription>`: the attributes and elements this FMU declares (FMI 2.0,
/// section 2.2), serialised by quick-xml (`@name` fields are attributes).
#[derive(Debug, Serialize)]
#[serde(rename = "fmiModelDescription")]
struct ModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: String,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "@generationTool")]
    generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    variable_naming_convention: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    number_of_event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Debug, Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    can_handle_variable_communication_step_size: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    can_be_instantiated_only_once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    can_not_use_memory_management_functions: bool,
}

#[derive(Debug, Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: f64,
    #[serde(rename = "@stopTime")]
    stop_time: f64,
    #[serde(rename = "@stepSize")]
    step_size: f64,
}

#[derive(Debug, Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Debug, Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", skip_serializing_if = "Option::is_none")]
    description: Option<&'static str>,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial")]
    initial: &'static str,
    #[serde(rename = "Real", skip_serializing_if = "Option::is_none")]
    real: Option<Real>,
    #[serde(rename = "Integer", skip_serializing_if = "Option::is_none")]
    integer: Option<Integer>,
    #[serde(rename = "Boolean", skip_serializing_if = "Option::is_none")]
    boolean: Option<Boolean>,
}

#[derive(Debug, Serialize)]
struct Real {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Integer {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<i64>,
}

#[derive(Debug, Serialize)]
struct Boolean {}

#[derive(Debug, Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial_unknowns: Unknowns,
}

#[derive(Debug, Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknown: Vec<Unknown>,
}

#[derive(Debug, Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
}

/// The `modelDescription.xml` of the FMU of a scenario.
///
/// # Errors
/// As [`parameters`]; [`FmuError::Write`] if serialisation fails.
pub fn model_description(scenario_text: &str) -> Result<String, FmuError> {
    let scenario =
        Scenario::from_toml_str(scenario_text, "fmu", &[]).map_err(FmuError::Scenario)?;
    let params = parameters(scenario_text)?;
    let output = |vr: usize, name: &str, description: &'static str| ScalarVariable {
        name: name.into(),
        value_reference: vr as u32,
        description: Some(description),
        causality: "output",
        variability: "continuous",
        initial: "calculated",
        real: None,
        integer: None,
        boolean: None,
    };
    let mut variables: Vec<ScalarVariable> = Vec::new();
    for (vr, (name, description)) in REAL_OUTPUTS.iter().enumerate() {
        variables.push(ScalarVariable {
            real: Some(Real { start: None }),
            ..output(vr, name, description)
        });
    }
    for (vr, (name, description)) in INTEGER_OUTPUTS.iter().enumerate() {
        variables.push(ScalarVariable {
            variability: "discrete",
            integer: Some(Integer { start: None }),
            ..output(vr, name, description)
        });
    }
    for (vr, (name, description)) in BOOLEAN_OUTPUTS.iter().enumerate() {
        variables.push(ScalarVariable {
            variability: "discrete",
            boolean: Some(Boolean {}),
            ..output(vr, name, description)
        });
    }
    let outputs = variables.len();
    for (i, p) in params.iter().enumerate() {
        let (real, integer) = if p.is_integer() {
            // A whole number: the scenario's integer.
            (
                None,
                Some(Integer {
                    start: Some(p.start as i64),
                }),
            )
        } else {
            (
                Some(Real {
                    start: Some(p.start),
                }),
                None,
            )
        };
        variables.push(ScalarVariable {
            name: p.name.clone(),
            value_reference: FIRST_PARAMETER + i as u32,
            description: None,
            causality: "parameter",
            variability: "fixed",
            initial: "exact",
            real,
            integer,
            boolean: None,
        });
    }
    let unknowns = || Unknowns {
        unknown: (1..=outputs).map(|index| Unknown { index }).collect(),
    };
    let description = ModelDescription {
        fmi_version: "2.0",
        model_name: format!("nswrist-{}", scenario.name),
        guid: guid(scenario_text),
        description: format!(
            "Closed loop of the nS-2SPU wrist, scenario {}",
            scenario.name
        ),
        generation_tool: format!("nswrist {}", env!("CARGO_PKG_VERSION")),
        variable_naming_convention: "flat",
        number_of_event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: MODEL_IDENTIFIER,
            can_handle_variable_communication_step_size: false,
            can_be_instantiated_only_once_per_process: false,
            can_not_use_memory_management_functions: true,
        },
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: scenario.duration,
            step_size: scenario.sample_time,
        },
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: unknowns(),
            initial_unknowns: unknowns(),
        },
    };
    let mut xml = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut serializer = quick_xml::se::Serializer::new(&mut xml);
    serializer.indent(' ', 2);
    description
        .serialize(serializer)
        .map_err(|e| FmuError::Write(e.to_string()))?;
    xml.push('\n');
    Ok(xml)
}

/// The platform folder of the FMI 2.0 standard for this build.
///
/// # Errors
/// [`FmuError::Unsupported`] off Linux on x86.
pub fn platform() -> Result<&'static str, FmuError> {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => Ok("linux64"),
        ("linux", "x86") => Ok("linux32"),
        (os, arch) => Err(FmuError::Unsupported(format!(
            "FMUs are written for Linux only, not {os}/{arch}"
        ))),
    }
}

/// The FMU archive of a scenario: `modelDescription.xml`, `library` (this crate's shared
/// library) as `binaries/<platform>/nswrist_fmu.so`, and the scenario text as
/// `resources/scenario.toml`. Stored entries with the zip format's default time stamp:
/// the same input gives the same bytes.
///
/// # Errors
/// As [`model_description`] and [`platform`]; [`FmuError::Write`] from the zip writer.
pub fn archive(scenario_text: &str, library: &[u8]) -> Result<Vec<u8>, FmuError> {
    let description = model_description(scenario_text)?;
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), description.as_bytes()),
        (
            format!("binaries/{}/{MODEL_IDENTIFIER}.so", platform()?),
            library,
        ),
        (
            format!("resources/{SCENARIO_RESOURCE}"),
            scenario_text.as_bytes(),
        ),
    ];
    let write = |e: &dyn std::fmt::Display| FmuError::Write(e.to_string());
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Stored)
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| write(&e))?;
        zip.write_all(bytes).map_err(|e| write(&e))?;
    }
    Ok(zip.finish().map_err(|e| write(&e))?.into_inner())
}

// ---- The C side of FMI 2.0 ----------------------------------------------------------

/// `fmi2Status`, whose values are the standard's in its order: fmi2OK = 0 up to
/// fmi2Pending = 5 (the implicit discriminants; a test checks each).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fmi2Status {
    /// fmi2OK: done.
    Ok,
    /// fmi2Warning; never returned here.
    Warning,
    /// fmi2Discard: the run had stopped (its stop reason reached, or the step past its
    /// last sample), so the step was not taken; the outputs stay those of the last sample.
    Discard,
    /// fmi2Error: a null instance, a call in the wrong state, or a value or scenario
    /// refused; the message goes to the logger. The instance may be reset.
    Error,
    /// fmi2Fatal: a panic was caught at the boundary; the instance must be freed.
    Fatal,
    /// fmi2Pending; never returned here (no asynchronous step).
    Pending,
}

type Fmi2Logger = unsafe extern "C" fn(
    env: *mut c_void,
    instance_name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    ...
);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Debug)]
pub struct Fmi2CallbackFunctions {
    logger: Option<Fmi2Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initializing,
    Running,
    /// The run stopped (duration reached or a failure): no more steps.
    Stopped,
    Terminated,
}

/// One FMU instance (`fmi2Component`).
#[derive(Debug)]
pub struct Instance {
    name: CString,
    logger: Option<Fmi2Logger>,
    env: *mut c_void,
    logging: bool,
    text: String,
    params: Vec<Parameter>,
    values: Vec<f64>,
    phase: Phase,
    sim: Option<Simulation>,
    outputs: [f64; 8],
    integers: [i32; 3],
    booleans: [bool; 4],
    time: f64,
    ts: f64,
}

impl Instance {
    fn log(&self, status: Fmi2Status, message: &str) {
        let Some(logger) = self.logger else { return };
        if status == Fmi2Status::Ok && !self.logging {
            return;
        }
        let category = if status == Fmi2Status::Ok {
            c"logAll"
        } else {
            c"logStatusError"
        };
        let Ok(text) = CString::new(message.replace('\0', " ")) else {
            return;
        };
        // SAFETY: the importer's logger, called with its own environment and a "%s"
        // format for our one NUL-terminated string.
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                text.as_ptr(),
            );
        }
    }

    /// The index into `params` of the parameter with value reference `r`, if it is one
    /// of the type asked for (Integer or Real).
    fn parameter(&self, r: usize, integer: bool) -> Option<usize> {
        let p = r.checked_sub(FIRST_PARAMETER as usize)?;
        self.params
            .get(p)
            .filter(|param| param.is_integer() == integer)
            .map(|_| p)
    }

    fn fail(&self, message: &str) -> Fmi2Status {
        self.log(Fmi2Status::Error, message);
        Fmi2Status::Error
    }

    /// The scenario with the changed parameters applied as `--set` overrides.
    fn scenario(&self) -> Result<Scenario, nswrist_sim::SimError> {
        let mut overrides = Vec::new();
        let mut goal = [0.0; 3];
        let mut goal_changed = false;
        for (p, &v) in self.params.iter().zip(&self.values) {
            match p.target {
                Target::Goal(i) => {
                    goal[i] = v;
                    goal_changed |= v.to_bits() != p.start.to_bits();
                }
                Target::Key if v.to_bits() != p.start.to_bits() => {
                    overrides.push((p.name.clone(), format!("{v:?}")));
                }
                // fmi2SetInteger stores whole numbers only.
                Target::IntegerKey if v.to_bits() != p.start.to_bits() => {
                    overrides.push((p.name.clone(), format!("{}", v as i64)));
                }
                Target::Key | Target::IntegerKey => {}
            }
        }
        if goal_changed {
            overrides.push((
                "goal.euler".into(),
                format!("[{:?}, {:?}, {:?}]", goal[0], goal[1], goal[2]),
            ));
        }
        Scenario::from_toml_str(&self.text, "fmu", &overrides)
    }

    /// Take one sample and copy its row to the outputs.
    fn sample(&mut self) -> Fmi2Status {
        let Some(sim) = self.sim.as_mut() else {
            return self.fail("no simulation: call fmi2ExitInitializationMode first");
        };
        let step = sim.step();
        if let Some(row) = sim.last_row() {
            self.outputs = [
                row.euler[0],
                row.euler[1],
                row.euler[2],
                row.lengths[0],
                row.lengths[1],
                row.v[0],
                row.v[1],
                row.estimation.uncertainty,
            ];
            let e = row.estimation;
            self.integers = [
                i32::from(row.stage),
                i32::try_from(e.prediction_only).unwrap_or(i32::MAX),
                i32::from(row.drive.limb),
            ];
            self.booleans = [
                e.reading_missing,
                e.outlier_rejected,
                e.estimate_lost,
                row.drive.fault,
            ];
            self.time = row.t;
            let t = row.t;
            if let Step::Stopped(reason) = step {
                self.phase = Phase::Stopped;
                self.log(
                    Fmi2Status::Ok,
                    &format!("run stopped at t = {t} s: {}", reason.as_str()),
                );
            }
            Fmi2Status::Ok
        } else {
            self.phase = Phase::Stopped;
            self.log(
                Fmi2Status::Discard,
                "the run has stopped: no sample after its last one",
            );
            Fmi2Status::Discard
        }
    }
}

/// Read the scenario of an FMU from its resource location (a `file:` URI).
fn read_resource(location: &str) -> Result<String, String> {
    let rest = location
        .strip_prefix("file://localhost")
        .or_else(|| location.strip_prefix("file://"))
        .or_else(|| location.strip_prefix("file:"))
        .ok_or_else(|| format!("resource location {location:?} is not a file: URI"))?;
    // Percent-decoding of the path.
    let mut bytes = Vec::with_capacity(rest.len());
    let raw = rest.as_bytes();
    let mut i = 0;
    while i < raw.len() {
        if raw[i] == b'%' && i + 2 < raw.len() {
            let hex = std::str::from_utf8(&raw[i + 1..i + 3]).ok();
            if let Some(b) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                bytes.push(b);
                i += 3;
                continue;
            }
        }
        bytes.push(raw[i]);
        i += 1;
    }
    let dir = String::from_utf8(bytes).map_err(|_| "resource path is not UTF-8".to_string())?;
    let path = std::path::Path::new(&dir).join(SCENARIO_RESOURCE);
    std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// Run an FMI entry point: a null instance is an error, a panic is fatal.
fn with_instance(c: *mut c_void, body: impl FnOnce(&mut Instance) -> Fmi2Status) -> Fmi2Status {
    if c.is_null() {
        return Fmi2Status::Error;
    }
    // SAFETY: a non-null fmi2Component is an Instance from fmi2Instantiate (FMI 2.0
    // contract), used by one thread at a time.
    let instance = unsafe { &mut *c.cast::<Instance>() };
    catch_unwind(AssertUnwindSafe(|| body(instance))).unwrap_or(Fmi2Status::Fatal)
}

/// # Safety
/// `p` is null or a NUL-terminated string.
unsafe fn str_arg<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: NUL-terminated (caller).
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// # Safety
/// Null or `n` readable elements.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: n readable elements (caller).
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// Null or `n` writable elements.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: n writable elements (caller).
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// `fmi2GetTypesPlatform`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: co-simulation only; reads `resources/scenario.toml`.
///
/// # Safety
/// The FMI 2.0 contract: strings are null or NUL-terminated, `functions` is null or
/// valid for the instance's lifetime.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid_arg: *const c_char,
    resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: FMI contract.
        let (logger, env) = match unsafe { functions.as_ref() } {
            Some(f) => (f.logger, f.component_environment),
            None => (None, std::ptr::null_mut()),
        };
        // SAFETY: FMI contract.
        let name = unsafe { str_arg(instance_name) }.unwrap_or("nswrist");
        let mut instance = Instance {
            name: CString::new(name).unwrap_or_default(),
            logger,
            env,
            logging: logging_on != 0,
            text: String::new(),
            params: Vec::new(),
            values: Vec::new(),
            phase: Phase::Instantiated,
            sim: None,
            outputs: [0.0; 8],
            integers: [0; 3],
            booleans: [false; 4],
            time: 0.0,
            ts: 0.0,
        };
        if fmu_type != 1 {
            instance.fail("this FMU supports co-simulation only (fmuType = fmi2CoSimulation)");
            return None;
        }
        // SAFETY: FMI contract.
        let location = unsafe { str_arg(resource_location) };
        let text = match location.map(read_resource) {
            Some(Ok(t)) => t,
            Some(Err(e)) => {
                instance.fail(&e);
                return None;
            }
            None => {
                instance.fail("no resource location given");
                return None;
            }
        };
        // SAFETY: FMI contract.
        let given = unsafe { str_arg(guid_arg) }.unwrap_or("");
        if given != guid(&text) {
            instance.fail(&format!(
                "GUID {given:?} does not match the scenario in resources/ ({})",
                guid(&text)
            ));
            return None;
        }
        match parameters(&text) {
            Ok(p) => {
                instance.values = p.iter().map(|p| p.start).collect();
                instance.params = p;
            }
            Err(e) => {
                instance.fail(&e.to_string());
                return None;
            }
        }
        instance.text = text;
        Some(Box::into_raw(Box::new(instance)).cast::<c_void>())
    }));
    made.ok().flatten().unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` is null or an instance from [`fmi2Instantiate`], not used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    // SAFETY: from Box::into_raw in fmi2Instantiate, freed once (caller).
    let instance = unsafe { Box::from_raw(c.cast::<Instance>()) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(instance)));
}

/// Read `nvr` values of one FMI type into `value`: `get(instance, r)` is reference r's
/// value, or none when the FMU has no `kind` variable r.
///
/// # Safety
/// FMI contract: `vr` holds `nvr` references, `value` room for `nvr` values.
unsafe fn get_values<T>(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *mut T,
    what: &str,
    kind: &str,
    get: impl Fn(&Instance, usize) -> Option<T>,
) -> Fmi2Status {
    with_instance(c, |i| {
        // SAFETY: FMI contract (the caller's).
        let (Some(vr), Some(value)) = (unsafe { slice(vr, nvr) }, unsafe { slice_mut(value, nvr) })
        else {
            return i.fail(&format!("{what}: null array"));
        };
        for (&r, v) in vr.iter().zip(value.iter_mut()) {
            match get(i, r as usize) {
                Some(x) => *v = x,
                None => return i.fail(&format!("{what}: no {kind} variable {r}")),
            }
        }
        Fmi2Status::Ok
    })
}

/// Write `nvr` Real or `integer` parameters, before `fmi2ExitInitializationMode`:
/// `to_real` gives the stored value, or none for a value the parameter cannot take.
///
/// # Safety
/// FMI contract: `vr` and `value` hold `nvr` elements each.
unsafe fn set_parameters<T: Copy + core::fmt::Display>(
    c: *mut c_void,
    vr: *const c_uint,
    nvr: usize,
    value: *const T,
    what: &str,
    integer: bool,
    to_real: impl Fn(T) -> Option<f64>,
) -> Fmi2Status {
    with_instance(c, |i| {
        // SAFETY: FMI contract (the caller's).
        let (Some(vr), Some(value)) = (unsafe { slice(vr, nvr) }, unsafe { slice(value, nvr) })
        else {
            return i.fail(&format!("{what}: null array"));
        };
        if !matches!(i.phase, Phase::Instantiated | Phase::Initializing) {
            return i.fail(&format!(
                "{what}: parameters are fixed after initialization"
            ));
        }
        let kind = if integer { "Integer" } else { "Real" };
        for (&r, &v) in vr.iter().zip(value) {
            let Some(p) = i.parameter(r as usize, integer) else {
                return i.fail(&format!("{what}: no {kind} parameter {r}"));
            };
            let Some(x) = to_real(v) else {
                return i.fail(&format!("{what}: variable {r} = {v} is not finite"));
            };
            i.values[p] = x;
        }
        Fmi2Status::Ok
    })
}

/// What the entry points do to an instance: its values, and the FMI life cycle, whose
/// steps check the state they are called in (a refusal is logged by [`entry`]).
impl Instance {
    /// The Real output or parameter of reference `r`.
    fn real_value(&self, r: usize) -> Option<f64> {
        self.outputs
            .get(r)
            .copied()
            .or_else(|| self.parameter(r, false).map(|p| self.values[p]))
    }

    /// The Integer output or parameter of reference `r`: a parameter is written by
    /// fmi2SetInteger or from the scenario's integer, so whole.
    fn integer_value(&self, r: usize) -> Option<c_int> {
        self.integers
            .get(r)
            .copied()
            .or_else(|| self.parameter(r, true).map(|p| self.values[p] as c_int))
    }

    /// The Boolean output of reference `r`.
    fn boolean_value(&self, r: usize) -> Option<c_int> {
        self.booleans.get(r).map(|&b| c_int::from(b))
    }

    fn setup_experiment(&mut self, start_time: f64) -> Result<Fmi2Status, String> {
        if start_time != 0.0 {
            return Err(format!(
                "start time {start_time} s: the scenario's clock starts at 0"
            ));
        }
        Ok(Fmi2Status::Ok)
    }

    fn require(&self, phase: Phase, otherwise: &str) -> Result<(), String> {
        if self.phase == phase {
            Ok(())
        } else {
            Err(otherwise.to_string())
        }
    }

    fn enter_initialization(&mut self) -> Result<Fmi2Status, String> {
        self.require(Phase::Instantiated, "not in the instantiated state")?;
        self.phase = Phase::Initializing;
        Ok(Fmi2Status::Ok)
    }

    /// Builds the simulation and takes the sample at t = 0.
    fn exit_initialization(&mut self) -> Result<Fmi2Status, String> {
        self.require(Phase::Initializing, "not in initialization mode")?;
        let (ts, sim) = self
            .scenario()
            .and_then(|s| Simulation::new(&s, Record::Summary).map(|sim| (s.sample_time, sim)))
            .map_err(|e| format!("the scenario with these parameters: {e}"))?;
        self.ts = ts;
        self.sim = Some(sim);
        self.phase = Phase::Running;
        Ok(self.sample())
    }

    fn terminate(&mut self) -> Result<Fmi2Status, String> {
        self.phase = Phase::Terminated;
        Ok(Fmi2Status::Ok)
    }

    /// Back to the instantiated state with the start values.
    fn reset(&mut self) -> Result<Fmi2Status, String> {
        self.values = self.params.iter().map(|p| p.start).collect();
        self.sim = None;
        self.phase = Phase::Instantiated;
        self.outputs = [0.0; 8];
        self.integers = [0; 3];
        self.booleans = [false; 4];
        self.time = 0.0;
        Ok(Fmi2Status::Ok)
    }

    /// One sample, from the communication point `current` by the sample time `step`.
    fn do_step(&mut self, current: f64, step: f64) -> Result<Fmi2Status, String> {
        match self.phase {
            Phase::Running => {}
            Phase::Stopped => {
                self.log(Fmi2Status::Discard, "the run has stopped");
                return Ok(Fmi2Status::Discard);
            }
            _ => return Err("not initialized".into()),
        }
        if (step - self.ts).abs() > 1e-9 * self.ts {
            return Err(format!(
                "communication step {step} s: this FMU steps by its sample time {} s",
                self.ts
            ));
        }
        if (current - self.time).abs() > 1e-6 * self.ts {
            return Err(format!(
                "communication point {current} s: the FMU is at {} s",
                self.time
            ));
        }
        Ok(self.sample())
    }
}

/// Run `step` of an FMI entry point named `what` on the instance `c`: a refusal is
/// logged as `what: message` and returned as fmi2Error.
fn entry(
    c: *mut c_void,
    what: &str,
    step: impl FnOnce(&mut Instance) -> Result<Fmi2Status, String>,
) -> Fmi2Status {
    with_instance(c, |i| {
        step(i).unwrap_or_else(|e| i.fail(&format!("{what}: {e}")))
    })
}

/// Write the status value `read` of the instance to `value` when `kind` is the one
/// status kind `known` this FMU gives, else refuse.
///
/// # Safety
/// `value` is null or writable (FMI contract).
unsafe fn status_value<T>(
    c: *mut c_void,
    what: &str,
    kind: c_int,
    (known, name): (c_int, &str),
    value: *mut T,
    read: impl FnOnce(&Instance) -> T,
) -> Fmi2Status {
    entry(c, what, |i| {
        if kind != known || value.is_null() {
            return Err(format!("only {name} (kind {known}), into a non-null value"));
        }
        // SAFETY: non-null, writable (caller).
        unsafe { value.write(read(i)) };
        Ok(Fmi2Status::Ok)
    })
}

fn unsupported(c: *mut c_void, what: &str) -> Fmi2Status {
    with_instance(c, |i| {
        i.fail(&format!("{what} is not supported by this FMU"))
    })
}

/// Refuse a get or set of a type this FMU has no variables of.
fn no_variables(c: *mut c_void, nvr: usize, what: &str) -> Fmi2Status {
    with_instance(c, |i| {
        if nvr == 0 {
            Fmi2Status::Ok
        } else {
            i.fail(&format!("{what}: this FMU has no such variables"))
        }
    })
}

/// The entry points whose work is one call: the life cycle, the status queries, and
/// those that refuse. What this FMU does not support (its model description's capability
/// flags say so: no FMU state, no directional or output derivatives, no asynchronous
/// step) is refused with a message naming the call; what acts on variables it has none of
/// (no inputs, no String variables, no Boolean parameters) accepts only an empty list.
/// Each row gives the name of the call to its body, for the messages.
macro_rules! entry_points {
    ($( $doc:literal fn $name:ident($c:ident $(, $arg:ident: $ty:ty)*) => $body:expr; )*) => {$(
        #[doc = $doc]
        ///
        /// # Safety
        /// FMI contract.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name($c: *mut c_void $(, $arg: $ty)*) -> Fmi2Status {
            ($body)(stringify!($name))
        }
    )*};
}

entry_points! {
    "`fmi2GetReal`: the outputs and the Real parameters (`vr` holds `nvr` references,
    `value` room for `nvr` values)."
    fn fmi2GetReal(c, vr: *const c_uint, nvr: usize, value: *mut f64)
        // SAFETY: FMI contract.
        => |what| unsafe { get_values(c, vr, nvr, value, what, "Real", Instance::real_value) };
    "`fmi2SetReal`: parameters only, before `fmi2ExitInitializationMode`."
    fn fmi2SetReal(c, vr: *const c_uint, nvr: usize, value: *const f64)
        // SAFETY: FMI contract.
        => |what| unsafe {
            set_parameters(c, vr, nvr, value, what, false, |v| v.is_finite().then_some(v))
        };
    "`fmi2GetInteger`: the stage, the samples without a correction, the Integer parameters."
    fn fmi2GetInteger(c, vr: *const c_uint, nvr: usize, value: *mut c_int)
        // SAFETY: FMI contract.
        => |what| unsafe {
            get_values(c, vr, nvr, value, what, "Integer", Instance::integer_value)
        };
    "`fmi2SetInteger`: the Integer parameters, before `fmi2ExitInitializationMode`."
    fn fmi2SetInteger(c, vr: *const c_uint, nvr: usize, value: *const c_int)
        // SAFETY: FMI contract.
        => |what| unsafe {
            set_parameters(c, vr, nvr, value, what, true, |v| Some(f64::from(v)))
        };
    "`fmi2GetBoolean`: the fault flags."
    fn fmi2GetBoolean(c, vr: *const c_uint, nvr: usize, value: *mut c_int)
        // SAFETY: FMI contract.
        => |what| unsafe {
            get_values(c, vr, nvr, value, what, "Boolean", Instance::boolean_value)
        };
    "`fmi2SetDebugLogging`: logging on or off (every category)."
    fn fmi2SetDebugLogging(c, on: c_int, _n_categories: usize, _categories: *const *const c_char)
        => |_| with_instance(c, |i| { i.logging = on != 0; Fmi2Status::Ok });
    "`fmi2SetupExperiment`: the start time must be 0 (the scenario's clock)."
    fn fmi2SetupExperiment(
        c, _tolerance_defined: c_int, _tolerance: f64, start_time: f64, _stop_time_defined: c_int,
        _stop_time: f64
    ) => |what| entry(c, what, |i| i.setup_experiment(start_time));
    "`fmi2EnterInitializationMode`."
    fn fmi2EnterInitializationMode(c) => |what| entry(c, what, Instance::enter_initialization);
    "`fmi2ExitInitializationMode`: builds the simulation and takes the sample at t = 0."
    fn fmi2ExitInitializationMode(c) => |what| entry(c, what, Instance::exit_initialization);
    "`fmi2Terminate`."
    fn fmi2Terminate(c) => |what| entry(c, what, Instance::terminate);
    "`fmi2Reset`: back to the instantiated state with the start values."
    fn fmi2Reset(c) => |what| entry(c, what, Instance::reset);
    "`fmi2DoStep`: one sample; the communication step must be the sample time."
    fn fmi2DoStep(c, current: f64, step: f64, _no_set_prior: c_int)
        => |what| entry(c, what, |i| i.do_step(current, step));
    "`fmi2GetRealStatus`: `fmi2LastSuccessfulTime` (kind 2) gives the time of the last sample."
    fn fmi2GetRealStatus(c, kind: c_int, value: *mut f64)
        // SAFETY: FMI contract.
        => |what| unsafe {
            status_value(c, what, kind, (2, "fmi2LastSuccessfulTime"), value, |i| i.time)
        };
    "`fmi2GetBooleanStatus`: `fmi2Terminated` (kind 3) is true once the run has stopped."
    fn fmi2GetBooleanStatus(c, kind: c_int, value: *mut c_int)
        // SAFETY: FMI contract.
        => |what| unsafe {
            let stopped = |i: &Instance| c_int::from(i.phase == Phase::Stopped);
            status_value(c, what, kind, (3, "fmi2Terminated"), value, stopped)
        };
    "`fmi2GetFMUstate`: not supported (canGetAndSetFMUstate is false)."
    fn fmi2GetFMUstate(c, _state: *mut *mut c_void) => |what| unsupported(c, what);
    "`fmi2SetFMUstate`: not supported."
    fn fmi2SetFMUstate(c, _state: *mut c_void) => |what| unsupported(c, what);
    "`fmi2FreeFMUstate`: not supported."
    fn fmi2FreeFMUstate(c, _state: *mut *mut c_void) => |what| unsupported(c, what);
    "`fmi2SerializedFMUstateSize`: not supported."
    fn fmi2SerializedFMUstateSize(c, _state: *mut c_void, _size: *mut usize)
        => |what| unsupported(c, what);
    "`fmi2SerializeFMUstate`: not supported."
    fn fmi2SerializeFMUstate(c, _state: *mut c_void, _bytes: *mut c_char, _size: usize)
        => |what| unsupported(c, what);
    "`fmi2DeSerializeFMUstate`: not supported."
    fn fmi2DeSerializeFMUstate(c, _bytes: *const c_char, _size: usize, _state: *mut *mut c_void)
        => |what| unsupported(c, what);
    "`fmi2GetDirectionalDerivative`: not supported."
    fn fmi2GetDirectionalDerivative(
        c, _unknown: *const c_uint, _n_unknown: usize, _known: *const c_uint, _n_known: usize,
        _dv_known: *const f64, _dv_unknown: *mut f64
    ) => |what| unsupported(c, what);
    "`fmi2GetRealOutputDerivatives`: not supported (maxOutputDerivativeOrder is 0)."
    fn fmi2GetRealOutputDerivatives(
        c, _vr: *const c_uint, nvr: usize, _order: *const c_int, _value: *mut f64
    )
        => |what| no_variables(c, nvr, what);
    "`fmi2CancelStep`: steps are synchronous, nothing to cancel."
    fn fmi2CancelStep(c) => |what| unsupported(c, what);
    "`fmi2GetStatus`: not supported (steps are synchronous)."
    fn fmi2GetStatus(c, _kind: c_int, _value: *mut c_int) => |what| unsupported(c, what);
    "`fmi2GetIntegerStatus`: not supported."
    fn fmi2GetIntegerStatus(c, _kind: c_int, _value: *mut c_int) => |what| unsupported(c, what);
    "`fmi2GetStringStatus`: not supported."
    fn fmi2GetStringStatus(c, _kind: c_int, _value: *mut *const c_char)
        => |what| unsupported(c, what);
    "`fmi2SetRealInputDerivatives`: the FMU has no inputs."
    fn fmi2SetRealInputDerivatives(
        c, _vr: *const c_uint, nvr: usize, _order: *const c_int, _value: *const f64
    )
        => |what| no_variables(c, nvr, what);
    "`fmi2SetBoolean`: no Boolean inputs or parameters."
    fn fmi2SetBoolean(c, _vr: *const c_uint, nvr: usize, _value: *const c_int)
        => |what| no_variables(c, nvr, what);
    "`fmi2GetString`: no String variables."
    fn fmi2GetString(c, _vr: *const c_uint, nvr: usize, _value: *mut *const c_char)
        => |what| no_variables(c, nvr, what);
    "`fmi2SetString`: no String variables."
    fn fmi2SetString(c, _vr: *const c_uint, nvr: usize, _value: *const *const c_char)
        => |what| no_variables(c, nvr, what);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_values_are_the_standards() {
        use Fmi2Status::*;
        let values = [Ok, Warning, Discard, Error, Fatal, Pending].map(|s| s as c_int);
        assert_eq!(values, [0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn resource_uris_decode() {
        let dir = std::env::temp_dir().join("nswrist fmu test");
        std::fs::create_dir_all(&dir).unwrap_or_default();
        std::fs::write(dir.join(SCENARIO_RESOURCE), "x").unwrap_or_default();
        let encoded = dir.display().to_string().replace(' ', "%20");
        assert_eq!(
            read_resource(&format!("file://{encoded}")).ok(),
            Some("x".into())
        );
        assert_eq!(
            read_resource(&format!("file:{}", dir.display())).ok(),
            Some("x".into())
        );
        assert!(read_resource("http://example.invalid/").is_err());
    }

    #[test]
    fn parameters_of_robot_smc() {
        let text = include_str!("../../nswrist-sim/scenarios/robot-smc.toml");
        let p = parameters(text).unwrap_or_default();
        let names: Vec<&str> = p.iter().map(|p| p.name.as_str()).collect();
        for n in [
            "controller.k1",
            "controller.epsilon",
            "disturbance.amplitude",
            "goal.beta",
        ] {
            assert!(names.contains(&n), "{n} in {names:?}");
        }
        let k1 = p
            .iter()
            .find(|p| p.name == "controller.k1")
            .map(|p| p.start);
        assert_eq!(k1, Some(20.0));
        assert_ne!(guid(text), guid("other"));
    }

    /// The robot's drives and sensor faults are parameters, Integers where the scenario's
    /// value is an integer; the `estimator.*` keys only with `sensor.fk = "predictive"`;
    /// the chain plant has neither.
    #[test]
    fn parameters_of_the_imperfect_robot() {
        let robot = include_str!("../../nswrist-sim/scenarios/robot-smc.toml");
        let kinds = |text: &str| -> Vec<(String, bool, f64)> {
            parameters(text)
                .unwrap_or_default()
                .into_iter()
                .map(|p| (p.name.clone(), p.is_integer(), p.start))
                .collect()
        };
        let plain = kinds(robot);
        for name in DEVICE_PARAMETERS {
            assert!(plain.iter().any(|p| p.0 == name), "{name} in {plain:?}");
        }
        let find =
            |ps: &[(String, bool, f64)], name: &str| ps.iter().find(|p| p.0 == name).cloned();
        assert_eq!(
            find(&plain, "actuator.delay"),
            Some(("actuator.delay".into(), true, 0.0))
        );
        assert_eq!(
            find(&plain, "sensor.dropout_burst"),
            Some(("sensor.dropout_burst".into(), true, 1.0))
        );
        assert_eq!(
            find(&plain, "actuator.lag"),
            Some(("actuator.lag".into(), false, 0.0))
        );
        // Not a device fault: the noise seed stays a scenario key only.
        assert!(find(&plain, "sensor.seed").is_none());
        assert!(!plain.iter().any(|p| p.0.starts_with("estimator.")));
        let predictive = robot.replace(r#"fk = "magnus""#, r#"fk = "predictive""#);
        assert_ne!(predictive, robot);
        let with = kinds(&predictive);
        assert_eq!(
            find(&with, "estimator.max_rejections"),
            Some(("estimator.max_rejections".into(), true, 3.0))
        );
        assert_eq!(
            find(&with, "estimator.lost_bound"),
            Some(("estimator.lost_bound".into(), false, 0.05))
        );
        let chain = kinds(include_str!("../../nswrist-sim/scenarios/paper-smc.toml"));
        assert!(
            !chain
                .iter()
                .any(|p| p.0.starts_with("actuator.") || p.0.starts_with("sensor."))
        );
        // Integers are declared as such, with their start.
        let xml = model_description(&predictive).unwrap_or_default();
        assert!(xml.contains(r#"name="actuator.delay""#), "{xml}");
        assert!(xml.contains(r#"<Integer start="3"/>"#), "{xml}");
        assert_eq!(
            xml.matches("<Boolean/>").count(),
            BOOLEAN_OUTPUTS.len(),
            "{xml}"
        );
    }

    #[test]
    fn the_model_description_declares_every_variable() {
        let text = include_str!("../../nswrist-sim/scenarios/robot-plan-track.toml");
        let xml = model_description(text).unwrap_or_default();
        assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\""), "{xml}");
        assert!(xml.contains(r#"modelIdentifier="nswrist_fmu""#), "{xml}");
        assert!(xml.contains(r#"stepSize="0.001""#), "{xml}");
        let params = parameters(text).unwrap_or_default();
        let k2 = params
            .iter()
            .position(|p| p.name == "controller.k2")
            .unwrap_or(999);
        let declared = format!(
            r#"<ScalarVariable name="controller.k2" valueReference="{}" causality="parameter" variability="fixed" initial="exact">"#,
            FIRST_PARAMETER as usize + k2
        );
        assert!(xml.contains(&declared), "{xml}");
        assert!(xml.contains(r#"<Real start="60"/>"#), "{xml}");
        assert_eq!(
            xml.matches("<Unknown index=").count(),
            2 * (REAL_OUTPUTS.len() + INTEGER_OUTPUTS.len() + BOOLEAN_OUTPUTS.len())
        );
        let zip = archive(text, b"library").unwrap_or_default();
        assert_eq!(zip, archive(text, b"library").unwrap_or_default());
        assert!(
            zip.windows(4)
                .any(|w| w == b"library".get(..4).unwrap_or_default())
        );
    }
}
