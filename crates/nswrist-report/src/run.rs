//! The files of one run, as `nswrist simulate --out DIR` and Python's `simulate(out=…)`
//! and `Run.write(dir)` write them: `trace.csv`, `summary.json`, `scenario.toml`,
//! `states.svg`, `inputs.svg`, `report.html` and, on the robot plant, `robot.svg`.
//!
//! A [`RunOutput`] takes the rows as the run streams them: the trace goes to its
//! temporary file row by row, the figures and the animation keep bounded bins
//! ([`FigureData`], [`FrameBuffer`]), so memory does not grow with the run. At the end
//! every file is rendered, and all are renamed into place together ([`OutputSet`]).

use std::path::Path;

use nswrist_sim::{
    PlantKind, RunSummary, Scenario, Simulation, TraceColumns, TraceRow, TraceWriter,
};

use crate::figures::{self, FigureData, FigureSetup};
use crate::output::{OutputError, OutputFile, OutputSet};
use crate::{Frame, FrameBuffer, ReportError, SimReport, Stage, Table, plot};

/// The files of every run, in the order they are listed.
pub const RUN_FILES: [&str; 6] = [
    "trace.csv",
    "summary.json",
    "scenario.toml",
    "states.svg",
    "inputs.svg",
    "report.html",
];

/// The figure of the estimate error and the limbs, written by robot runs only.
pub const ROBOT_FILE: &str = "robot.svg";

/// The files a run of `plant` writes, in order.
pub fn run_files(plant: PlantKind) -> Vec<&'static str> {
    RUN_FILES
        .iter()
        .copied()
        .chain((plant == PlantKind::Robot).then_some(ROBOT_FILE))
        .collect()
}

/// Trace rows every `stride` samples for `rate` rows per second of simulated time (every
/// sample without a rate, or for a rate above the sample rate).
///
/// # Errors
/// [`ReportError::TraceRate`] unless the rate is positive and finite.
pub fn trace_stride(rate: Option<f64>, sample_time: f64) -> Result<usize, ReportError> {
    match rate {
        None => Ok(1),
        Some(hz) if hz.is_finite() && hz > 0.0 => {
            Ok(((1.0 / (hz * sample_time)).round() as usize).max(1))
        }
        Some(hz) => Err(ReportError::TraceRate(hz)),
    }
}

/// The output set of one run in progress.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// use nswrist_report::RunOutput;
/// use nswrist_sim::{Record, Scenario, Simulation};
/// let sim = Simulation::new(&Scenario::builtin("paper-smc")?, Record::Summary)?;
/// let mut out = RunOutput::for_simulation("out/paper-smc".as_ref(), &sim, None)?;
/// let summary = sim.try_run_with(|row| out.push(row))?;
/// out.finish(&summary)?; // the seven files appear together
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct RunOutput {
    // Declared before `set`: dropped first, so the folder is empty when the set goes.
    trace: TraceWriter<OutputFile>,
    figures: FigureData,
    frames: FrameBuffer,
    scenario: Scenario,
    scenario_toml: String,
    stride: usize,
    rows: usize,
    last: Option<(TraceRow, bool)>,
    names: Vec<&'static str>,
    set: OutputSet,
}

impl RunOutput {
    /// Start the files of `sim`'s run in `dir`: [`RunOutput::new`] with its resolved
    /// scenario and columns.
    ///
    /// # Errors
    /// As [`RunOutput::new`].
    pub fn for_simulation(
        dir: &Path,
        sim: &Simulation,
        trace_rate: Option<f64>,
    ) -> Result<Self, ReportError> {
        Self::new(dir, sim.resolved_scenario(), sim.columns(), trace_rate)
    }

    /// Start the files of a run of the resolved `scenario` (as
    /// [`Simulation::resolved_scenario`] gives it) whose rows carry `columns`, with
    /// `trace_rate` rows of trace.csv per second of simulated time (every sample when
    /// `None`; the figures and the summary see every sample either way). Refuses
    /// unsafe targets and makes `dir` (see [`OutputSet::create`]).
    ///
    /// # Errors
    /// [`ReportError::TraceRate`], [`ReportError::Output`], or
    /// [`ReportError::Scenario`] when the scenario cannot be written as TOML.
    pub fn new(
        dir: &Path,
        scenario: &Scenario,
        columns: TraceColumns,
        trace_rate: Option<f64>,
    ) -> Result<Self, ReportError> {
        let stride = trace_stride(trace_rate, scenario.sample_time)?;
        let scenario_toml = scenario.to_toml_string()?;
        let names = run_files(scenario.plant);
        let set = OutputSet::create(dir, &names)?;
        let file = set.file(RUN_FILES[0])?;
        let path = file.path().to_path_buf();
        let trace = TraceWriter::new(file, columns).map_err(|e| io(&path, e))?;
        Ok(Self {
            trace,
            figures: FigureData::new(FigureSetup::from_scenario(scenario)),
            frames: FrameBuffer::new(),
            scenario: scenario.clone(),
            scenario_toml,
            stride,
            rows: 0,
            last: None,
            names,
            set,
        })
    }

    /// The files this run writes, in order.
    pub fn names(&self) -> &[&'static str] {
        &self.names
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        self.set.dir()
    }

    /// Stale temporary files of a gone process that were removed from the folder.
    pub fn removed_stale(&self) -> &[std::path::PathBuf] {
        self.set.removed_stale()
    }

    /// Take the next row. Never allocates after the start.
    ///
    /// # Errors
    /// The trace file's write error.
    pub fn push(&mut self, row: &TraceRow) -> std::io::Result<()> {
        let robot = self.scenario.plant == PlantKind::Robot;
        self.figures.push(row);
        self.frames.push(Frame {
            t: row.t,
            euler: row.euler,
            estimate: robot.then_some(row.estimate),
            lengths: robot.then_some(row.lengths),
            stage: row.stage,
        });
        let keep = self.rows % self.stride == 0;
        if keep {
            self.trace.write(row)?;
        }
        self.last = Some((*row, keep));
        self.rows += 1;
        Ok(())
    }

    /// Write the last row if the stride skipped it, render the summary, the scenario,
    /// the figures and the page, and rename every file into place together.
    ///
    /// # Errors
    /// [`ReportError`]; then no file of the run is in place and the folder, if this
    /// run made it, is gone.
    pub fn finish(self, summary: &RunSummary) -> Result<(), ReportError> {
        let Self {
            mut trace,
            figures,
            frames,
            scenario,
            scenario_toml,
            last,
            mut set,
            ..
        } = self;
        let trace_path = set.dir().join(RUN_FILES[0]);
        if let Some((row, false)) = last {
            trace.write(&row).map_err(|e| io(&trace_path, e))?;
        }
        // Staged at once: the set now removes it with the others if anything fails.
        set.stage(trace.finish().map_err(|e| io(&trace_path, e))?);
        let mut json = serde_json::to_string_pretty(summary)?;
        json.push('\n');
        let figure = |file: &str, svg: Result<String, String>| {
            svg.map_err(|reason| ReportError::Figure {
                file: file.into(),
                reason,
            })
        };
        let states = figure("states.svg", plot::states_svg(summary, &figures))?;
        let inputs = figure("inputs.svg", plot::inputs_svg(summary, &figures))?;
        let robot = match scenario.plant {
            PlantKind::Robot => Some(figure(ROBOT_FILE, plot::robot_svg(summary, &figures))?),
            PlantKind::Chain => None,
        };
        let page = page(&scenario, &scenario_toml, summary, &figures, &frames)?;
        let rendered = [
            ("summary.json", json.as_bytes()),
            ("scenario.toml", scenario_toml.as_bytes()),
            ("states.svg", states.as_bytes()),
            ("inputs.svg", inputs.as_bytes()),
            ("report.html", page.as_bytes()),
        ];
        let robot = robot.as_ref().map(|svg| (ROBOT_FILE, svg.as_bytes()));
        for (name, bytes) in rendered.into_iter().chain(robot) {
            set.put(name, bytes)?;
        }
        Ok(set.commit()?)
    }
}

/// `report.html`: the run in 3D with its linked plots, the summary and the scenario.
fn page(
    s: &Scenario,
    scenario_toml: &str,
    summary: &RunSummary,
    figures: &FigureData,
    frames: &FrameBuffer,
) -> Result<String, ReportError> {
    // The plant moves with the wrist as built.
    let geometry = s
        .true_geometry
        .clone()
        .or_else(|| s.geometry.clone())
        .unwrap_or_default();
    SimReport {
        kind: "simulate",
        title: s.name.clone(),
        geometry,
        stroke: Some(s.actuator.stroke),
        frames: frames.frames(),
        stages: summary
            .metrics
            .stages
            .iter()
            .map(|e| Stage {
                stage: e.stage,
                t: e.t,
            })
            .collect(),
        plots: figures::report_panels(figures),
        tables: vec![Table::from_json("Summary", &serde_json::to_value(summary)?)],
        scenario_toml: scenario_toml.to_string(),
    }
    .to_html()
}

fn io(path: &Path, source: std::io::Error) -> ReportError {
    ReportError::Output(OutputError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Run `sim` and write its files into `dir`: [`RunOutput`] from start to finish.
///
/// # Errors
/// [`ReportError`]; no file of the run is then in place.
pub fn write_run(
    dir: &Path,
    sim: Simulation,
    trace_rate: Option<f64>,
) -> Result<(RunSummary, Vec<&'static str>), ReportError> {
    let mut out = RunOutput::for_simulation(dir, &sim, trace_rate)?;
    let trace_path = dir.join(RUN_FILES[0]);
    let summary = sim
        .try_run_with(|row| out.push(row))
        .map_err(|e| io(&trace_path, e))?;
    let names = out.names().to_vec();
    out.finish(&summary)?;
    Ok((summary, names))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_run_writes_its_files_and_a_refused_one_leaves_no_folder() {
        let _serial = crate::output::test_serial();
        let base = std::env::temp_dir().join(format!("nswrist-run-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let scenario = Scenario::from_toml_str(
            nswrist_sim::BUILTIN[0].toml,
            nswrist_sim::BUILTIN[0].name,
            &[("duration".into(), "0.5".into())],
        )
        .unwrap();
        let sim = Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap();
        let dir = base.join("a/b");
        let (summary, names) = write_run(&dir, sim, Some(100.0)).unwrap();
        assert_eq!(summary.scenario, scenario.name);
        let mut found: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        found.sort();
        let mut want: Vec<String> = names.iter().map(|n| n.to_string()).collect();
        want.sort();
        assert_eq!(found, want);
        let trace = std::fs::read_to_string(dir.join("trace.csv")).unwrap();
        // 0.5 s at 100 rows/s: 51 rows and the header.
        assert_eq!(trace.lines().count(), 52);

        // A bad rate is refused before anything is made.
        let sim = Simulation::new(&scenario, nswrist_sim::Record::Summary).unwrap();
        let other = base.join("c/d");
        assert!(matches!(
            RunOutput::for_simulation(&other, &sim, Some(-1.0)),
            Err(ReportError::TraceRate(_))
        ));
        // A run that is dropped before its end leaves no folder behind.
        {
            let mut out = RunOutput::for_simulation(&other, &sim, None).unwrap();
            out.push(&TraceRow::default()).unwrap();
            assert!(other.is_dir());
        }
        assert!(!base.join("c").exists());
        std::fs::remove_dir_all(&base).unwrap();
    }
}
