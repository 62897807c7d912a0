//! The files of `nswrist workspace` and `nswrist design` (and of Python's `workspace(out=)`),
//! as named bytes for an [`OutputSet`](crate::OutputSet), so that both front ends write the
//! same bytes.

use std::io::Write;

use nswrist_design::{Design, WorkspaceMap, WorkspaceReport};
use nswrist_geometry::{Geometry, Sig};

use crate::{NamedFiles, ReportError, pareto_svg, workspace_html, workspace_svgs};

/// The name of the per-pose table a workspace analysis streams with [`write_map_csv`]
/// (about 200 bytes a pose, so it is not held as bytes in [`workspace_files`]).
pub const WORKSPACE_MAP_FILE: &str = "map.csv";

/// The files of a workspace analysis other than [`WORKSPACE_MAP_FILE`], in the order they
/// are listed: `report.json`, `singular.csv`, `geometry.toml`, the SVG maps of
/// [`workspace_svgs`] (a grid only) and `workspace.html`; with the report they show.
///
/// # Errors
/// [`ReportError`] when a figure or the page cannot be put together.
///
/// ```
/// use nswrist_design::{Sampling, WorkspaceSpec, analyse};
/// let spec = WorkspaceSpec::new(1.0, Sampling::Grid { alpha: 3, beta: 3, gamma: 3 }, [0.15, 0.6])?;
/// let map = analyse(&nswrist_geometry::Geometry::default(), &spec);
/// let (report, files) = nswrist_report::workspace_files(&map)?;
/// assert_eq!(files[0].0, "report.json");
/// assert_eq!(report.poses, 27);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn workspace_files(map: &WorkspaceMap) -> Result<(WorkspaceReport, NamedFiles), ReportError> {
    let report = map.report();
    let geometry_toml = nswrist_sim::geometry_to_toml_string(&map.geometry);
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    let mut files: NamedFiles = vec![
        ("report.json".into(), json.into_bytes()),
        ("singular.csv".into(), singular_csv(map)),
        ("geometry.toml".into(), geometry_toml.clone().into_bytes()),
    ];
    files.extend(workspace_svgs(map, &report)?);
    files.push((
        "workspace.html".into(),
        workspace_html(map, &report, &geometry_toml)?.into_bytes(),
    ));
    Ok((report, files))
}

/// The located singular poses, one `alpha,beta,gamma` row each.
fn singular_csv(map: &WorkspaceMap) -> Vec<u8> {
    let mut out = b"alpha,beta,gamma\n".to_vec();
    for p in map.singular_poses() {
        // Writing into a Vec cannot fail.
        let _ = writeln!(out, "{},{},{}", p[0], p[1], p[2]);
    }
    out
}

/// The map as CSV, one row per pose in pose order (shortest round-trip floats), streamed
/// into `out`: [`WORKSPACE_MAP_FILE`].
///
/// # Errors
/// The writer's error.
pub fn write_map_csv(map: &WorkspaceMap, out: &mut impl Write) -> std::io::Result<()> {
    out.write_all(b"alpha,beta,gamma,condition,fk_condition,det,d1,d2,speed,clearance\n")?;
    for (k, f) in map.figures.iter().enumerate() {
        let q = map.spec.pose(k as u64);
        writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            q.alpha,
            q.beta,
            q.gamma,
            f.condition,
            f.fk_condition,
            f.det,
            f.lengths[0],
            f.lengths[1],
            f.speed,
            f.clearance
        )?;
    }
    Ok(())
}

/// The names of [`design_files`], known before the search runs (so that their targets can
/// be checked first).
pub fn design_file_names(pareto: bool) -> &'static [&'static str] {
    if pareto {
        &["designed.toml", "design.json", "design.md", "pareto.svg"]
    } else {
        &["designed.toml", "design.json", "design.md"]
    }
}

/// The files of a design, named as [`design_file_names`]: `designed.toml` (the geometry
/// file `simulate --geometry`, `calibrate` and `validate --geometry` take, under a comment
/// with its command and worst condition), `design.json`, `design.md` and, with a front,
/// `pareto.svg`.
///
/// # Errors
/// [`ReportError`] for a layout that is not a valid geometry, or a figure plotters fails.
pub fn design_files(d: &Design) -> Result<NamedFiles, ReportError> {
    let geometry = Geometry::try_from(d.geometry.clone()).map_err(nswrist_sim::SimError::from)?;
    let spec = &d.spec;
    let toml = format!(
        "# nswrist design --c {} --stroke {},{} --seed {}: worst cond(D^-1 N) {} on {} poses ({})\n{}",
        Sig(spec.c),
        spec.stroke[0],
        spec.stroke[1],
        spec.seed,
        Sig(d.figures.worst_condition),
        d.report.poses,
        if d.solved { "solved" } else { "not a solution" },
        nswrist_sim::geometry_to_toml_string(&geometry)
    );
    let mut json = serde_json::to_string_pretty(d)?;
    json.push('\n');
    let names = design_file_names(d.pareto.is_some());
    let mut files: NamedFiles = vec![
        (names[0].into(), toml.into_bytes()),
        (names[1].into(), json.into_bytes()),
        (names[2].into(), crate::design_markdown(d).into_bytes()),
    ];
    if let Some(svg) = pareto_svg(d)? {
        files.push(("pareto.svg".into(), svg));
    }
    Ok(files)
}
