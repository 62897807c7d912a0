//! The page of a validation run: the verdict, every section with its thresholds and
//! figures, the charts, and for a failed section the text to reproduce it.

use nswrist_sim::{Scenario, Simulation};
use nswrist_validate::check::{CellValue, Figure, Plot};
use nswrist_validate::{Partial, Report};
use serde_json::{Value, json};

use crate::{ReportError, html_page, short};

/// One chart's data for the page.
fn chart_json(figure: &Figure, series: &[Plot]) -> Value {
    let mut kind = "histogram";
    let mut out = Vec::with_capacity(series.len());
    for p in series {
        match p {
            Plot::Histogram {
                label, histogram, ..
            } => {
                kind = "histogram";
                out.push(json!({
                    "label": label,
                    "lo": short(histogram.lo),
                    "hi": short(histogram.hi),
                    "bins": histogram.bins,
                }));
            }
            Plot::LogLog {
                label,
                points,
                reference_order,
                ..
            } => {
                kind = "loglog";
                let pts: Vec<Value> = points
                    .iter()
                    .map(|b| json!([short(b.x), short(b.mid), short(b.min), short(b.max)]))
                    .collect();
                out.push(
                    json!({ "label": label, "order": short(*reference_order), "points": pts }),
                );
            }
            Plot::Grid { dx, dy, cells, .. } => {
                kind = "grid";
                let cell = |c: &CellValue| match c {
                    CellValue::Infeasible => json!("infeasible"),
                    CellValue::Failed => json!("failed"),
                    CellValue::Value(v) => short(*v),
                };
                let cs: Vec<Value> = cells
                    .iter()
                    .map(|(x, y, v)| json!([short(*x), short(*y), cell(v)]))
                    .collect();
                out.push(json!({
                    "label": figure.title, "dx": short(*dx), "dy": short(*dy), "cells": cs,
                }));
            }
        }
    }
    json!({
        "file": figure.file,
        "title": figure.title,
        "x_label": figure.x_label,
        "y_label": figure.y_label,
        "kind": kind,
        "series": out,
    })
}

/// The command that repeats the run of `report`.
fn repeat_command(report: &Report) -> Result<String, ReportError> {
    let mut repeat = format!(
        "nswrist validate --seed {} --samples {} --scenario {}",
        report.seed, report.samples, report.scenario
    );
    if report.quick {
        repeat.push_str(" --quick");
    }
    if let Some(fault) = report.fault {
        if let Some(name) = serde_json::to_value(fault)?.as_str() {
            repeat.push_str(" --fault ");
            repeat.push_str(name);
        }
    }
    Ok(repeat)
}

/// The validation page of `report` with the charts of `figures`
/// ([`nswrist_validate::plots`]). A failed section shows, with a copy button, its failing
/// trial's scenario ([`nswrist_validate::Section::first_failure_scenario`]) or inputs
/// ([`nswrist_validate::Section::first_failure_inputs`]), else `base_scenario` (the
/// resolved base scenario as TOML) headed by the failure; each headed by the command
/// that repeats the whole validation.
///
/// # Errors
/// [`ReportError::Json`] if the report cannot be serialised.
pub fn validate_html(
    report: &Report,
    figures: &[(Figure, Vec<Plot>)],
    base_scenario: &str,
) -> Result<String, ReportError> {
    let charts: Vec<Value> = figures.iter().map(|(f, s)| chart_json(f, s)).collect();
    let data = json!({
        "kind": "validate",
        "title": format!("validation of {}", report.scenario),
        "report": serde_json::to_value(report)?,
        "charts": charts,
        "base_scenario": base_scenario,
        "repeat": repeat_command(report)?,
    });
    let verdict = if report.passed { "PASSED" } else { "FAILED" };
    html_page(&format!("nswrist validate: {verdict}"), &data)
}

/// Files as (name, bytes), in the order they are listed.
pub type NamedFiles = Vec<(String, Vec<u8>)>;

/// Every file of the validation report of `partial`, as (name, bytes): `report.json`,
/// `report.md`, the SVG figures ([`crate::validate_svg`]) and `report.html`, with the
/// report itself. The CLI (`validate`, `validate merge`) and the Python package write
/// exactly these bytes.
///
/// The page's base scenario is `partial.base` resolved (a built-in name, or a file that
/// is still there); empty when it can no longer be loaded.
///
/// # Errors
/// [`ReportError::Json`] or [`ReportError::Figure`] when a file cannot be made.
pub fn validation_files(partial: &Partial) -> Result<(Report, NamedFiles), ReportError> {
    let report = nswrist_validate::report(partial);
    let mut json = serde_json::to_string_pretty(&report)?;
    json.push('\n');
    let mut files: NamedFiles = vec![
        ("report.json".into(), json.into_bytes()),
        ("report.md".into(), report.to_markdown().into_bytes()),
    ];
    let figures = nswrist_validate::plots(partial);
    for (figure, series) in &figures {
        let svg = crate::validate_svg::figure_svg(figure, series).map_err(|reason| {
            ReportError::Figure {
                file: figure.file.into(),
                reason,
            }
        })?;
        files.push((figure.file.into(), svg.into_bytes()));
    }
    let base = Scenario::load(&partial.base, &[])
        .ok()
        .and_then(|(s, _)| Simulation::new(&s, nswrist_sim::Record::Summary).ok())
        .and_then(|sim| sim.resolved_scenario().to_toml_string().ok())
        .unwrap_or_default();
    let html = validate_html(&report, &figures, &base)?;
    files.push(("report.html".into(), html.into_bytes()));
    Ok((report, files))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nswrist_validate::Section;

    #[test]
    fn a_failed_section_embeds_its_trials_scenario_and_a_passed_one_nothing() {
        let failed = Section {
            name: "robot-loop",
            judged: true,
            first_failure: Some("trial 3: start (0, 0, 0): duration at t = 1 s".into()),
            first_failure_scenario: Some(
                "# robot-loop trial 3\nname = \"robot-loop-trial-3\"\n".into(),
            ),
            ..Section::default()
        };
        let passed = Section {
            name: "kinematics",
            passed: true,
            judged: true,
            ..Section::default()
        };
        let report = Report {
            passed: false,
            seed: 1,
            samples: 2,
            quick: true,
            scenario: "paper-smc".into(),
            fault: None,
            sections: vec![passed, failed],
            timing_note: "",
            merged_from: Vec::new(),
        };
        let page = validate_html(&report, &[], "").unwrap();
        let start = page.find("id=\"report-data\">").unwrap() + "id=\"report-data\">".len();
        let end = start + page[start..].find("</script>").unwrap();
        let data: Value = serde_json::from_str(&page[start..end].replace("<\\/", "</")).unwrap();
        let sections = data["report"]["sections"].as_array().unwrap();
        assert!(sections[0].get("first_failure_scenario").is_none());
        assert_eq!(
            sections[1]["first_failure_scenario"],
            "# robot-loop trial 3\nname = \"robot-loop-trial-3\"\n"
        );
        assert_eq!(
            data["repeat"],
            "nswrist validate --seed 1 --samples 2 --scenario paper-smc --quick"
        );
    }
}
