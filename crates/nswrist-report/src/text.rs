//! The text reports of a workspace analysis and of a design: what `nswrist workspace`
//! prints and `nswrist design` writes as `design.md`; of a run and of a validation, what
//! `nswrist simulate` and `nswrist validate` print.

use std::fmt::Write as _;
use std::path::Path;

use nswrist_design::{Design, FigureSummary, LayoutFigures, ParetoFigure, WorkspaceReport};
use nswrist_geometry::Sig;
use nswrist_sim::{RunSummary, StopReason};
use nswrist_validate::Report;

/// The report of a workspace analysis as text, one figure a line (what `nswrist
/// workspace` prints; `design.md` indents it).
pub fn workspace_summary_lines(r: &WorkspaceReport) -> Vec<String> {
    let pose = |p: [f64; 3]| format!("({}, {}, {})", Sig(p[0]), Sig(p[1]), Sig(p[2]));
    let ties = |t: &[[f64; 3]]| {
        if t.is_empty() {
            String::new()
        } else {
            let list: Vec<String> = t.iter().map(|p| pose(*p)).collect();
            format!(" (tied: {})", list.join(", "))
        }
    };
    let shares = |s: &[(f64, f64)]| {
        s.iter()
            .map(|(t, v)| format!("{} % above {}", Sig(100.0 * v), Sig(*t)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // The two condition numbers: their figures, then their shares above the thresholds.
    let condition = |label: &str, f: &FigureSummary| {
        [
            format!(
                "{label:<16} median {}, 99th percentile {}, max {} at {}{}",
                Sig(f.median),
                Sig(f.p99),
                Sig(f.max),
                pose(f.worst_pose),
                ties(&f.tied_poses)
            ),
            format!("                 {}", shares(&f.share_above)),
        ]
    };
    let [cond, cond_shares] = condition("cond(D^-1 N)", &r.condition);
    let [fk, fk_shares] = condition("FK Newton cond", &r.fk_condition);
    let mut lines = vec![
        format!(
            "poses            {} (|alpha|, |beta| <= {} rad, every gamma)",
            r.poses,
            Sig(r.c)
        ),
        cond,
        cond_shares,
        fk,
        fk_shares,
        format!(
            "limb lengths     {}-{} m in a {}-{} m stroke ({} % of it used), {} % of poses outside",
            Sig(r.lengths.min),
            Sig(r.lengths.max),
            Sig(r.lengths.stroke[0]),
            Sig(r.lengths.stroke[1]),
            Sig(100.0 * r.lengths.stroke_use),
            Sig(100.0 * r.lengths.share_outside)
        ),
        format!(
            "speed needed     max {} m/s per rad/s at {}, median {}",
            Sig(r.speed.max),
            pose(r.speed.worst_pose),
            Sig(r.speed.median)
        ),
        format!(
            "clearance        {} m from O at {}; home cond {}",
            Sig(r.clearance.0),
            pose(r.clearance.1),
            Sig(r.home_condition)
        ),
    ];
    let s = &r.singular;
    lines.push(if !s.searched {
        "singular set     not searched (a random sample has no grid edges)".into()
    } else if s.crossings == 0 {
        "singular set     none found: det H keeps its sign on every grid edge".into()
    } else {
        let e = s.extent.unwrap_or_default();
        format!(
            "singular set     det H = 0 crossed on {} grid edges (alpha {}, beta {}, gamma {}), alpha in [{}, {}], beta in [{}, {}], gamma in [{}, {}]",
            s.crossings,
            s.crossings_by_axis[0],
            s.crossings_by_axis[1],
            s.crossings_by_axis[2],
            Sig(e[0][0]),
            Sig(e[0][1]),
            Sig(e[1][0]),
            Sig(e[1][1]),
            Sig(e[2][0]),
            Sig(e[2][1])
        )
    });
    lines
}

/// How a row of the comparison table reads a layout's figures.
type Figure = fn(&LayoutFigures) -> String;

/// The report of a design as Markdown (`design.md` of `nswrist design`): the verdict, its
/// figures beside the default layout's on the check grid, both workspace reports, the
/// Pareto front when asked for, and how the search ran.
pub fn design_markdown(d: &Design) -> String {
    let mut s = String::new();
    let (f, g) = (&d.figures, &d.default_figures);
    let _ = writeln!(s, "# nswrist design\n");
    let _ = writeln!(
        s,
        "{}\n",
        if d.solved {
            format!(
                "**Solved**: worst cond(D⁻¹N) {} <= {} over |α|, |β| <= {} rad and every γ ({} poses), every constraint met.",
                Sig(f.worst_condition),
                Sig(d.spec.target_condition),
                Sig(d.spec.c),
                d.report.poses
            )
        } else {
            format!(
                "**No layout found** within the bounds that meets the target {} and every constraint: the best found has worst cond(D⁻¹N) {} and a constraint violation of {} (0 = none). The search is a heuristic: this is the best of {} evaluations, not a proof that none exists.",
                Sig(d.spec.target_condition),
                Sig(f.worst_condition),
                Sig(d.violation),
                d.evaluations
            )
        }
    );
    let _ = writeln!(
        s,
        "| figure (check grid) | designed | default |\n|---|---|---|"
    );
    let row = |s: &mut String, name: &str, a: String, b: String| {
        let _ = writeln!(s, "| {name} | {a} | {b} |");
    };
    let rows: [(&str, Figure); 8] = [
        ("worst cond(D⁻¹N)", |f| {
            Sig(f.worst_condition).to_string()
        }),
        ("worst FK Newton cond", |f| {
            Sig(f.worst_fk_condition).to_string()
        }),
        ("poses past a singular set (det H sign ≠ home)", |f| {
            f.sign_changes.to_string()
        }),
        ("limb lengths, m", |f| {
            format!("{}–{}", Sig(f.lengths[0]), Sig(f.lengths[1]))
        }),
        ("speed needed, m/s per rad/s", |f| {
            Sig(f.max_speed).to_string()
        }),
        ("clearance from O, m", |f| Sig(f.min_clearance).to_string()),
        ("home cond(D⁻¹N)", |f| Sig(f.home_condition).to_string()),
        ("joint separation A, B, m", |f| {
            format!("{}, {}", Sig(f.separation[0]), Sig(f.separation[1]))
        }),
    ];
    for (name, value) in rows {
        row(&mut s, name, value(f), value(g));
    }
    let stroke = d.spec.stroke;
    row(
        &mut s,
        "share of the stroke used",
        Sig(f.stroke_use(stroke)).to_string(),
        Sig(g.stroke_use(stroke)).to_string(),
    );
    row(
        &mut s,
        "median, 99th percentile cond(D⁻¹N)",
        format!(
            "{}, {}",
            Sig(d.report.condition.median),
            Sig(d.report.condition.p99)
        ),
        format!(
            "{}, {}",
            Sig(d.default_report.condition.median),
            Sig(d.default_report.condition.p99)
        ),
    );
    let _ = writeln!(s, "\n## Designed layout\n");
    for line in workspace_summary_lines(&d.report) {
        let _ = writeln!(s, "    {line}");
    }
    let _ = writeln!(s, "\n## Default layout\n");
    for line in workspace_summary_lines(&d.default_report) {
        let _ = writeln!(s, "    {line}");
    }
    if let Some(front) = &d.pareto {
        let figure = match front.figure {
            ParetoFigure::Stroke => "share of the stroke used",
            ParetoFigure::Speed => "speed needed, m/s per rad/s",
        };
        let _ = writeln!(
            s,
            "\n## Pareto front: worst cond(D⁻¹N) against the {figure}\n\nOne search per weight w, minimising w·log10(worst cond) + (1 − w)·({figure}) under the same constraints; figures on the check grid (pareto.svg).\n\n| weight w | worst cond(D⁻¹N) | {figure} | |\n|---|---|---|---|"
        );
        for p in &front.points {
            let status = if !p.feasible {
                "infeasible on the check grid"
            } else if !p.on_front {
                "dominated"
            } else if p.worst_condition <= d.spec.target_condition {
                "on the front"
            } else {
                "on the front, above the target"
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {status} |",
                Sig(p.weight),
                Sig(p.worst_condition),
                Sig(p.figure)
            );
        }
    }
    let _ = writeln!(
        s,
        "\nSearch: seed {}, {} particles × {} iterations and {} polish iterations on the search grid, {} evaluations, best cost {}.",
        d.spec.seed,
        d.spec.particles,
        d.spec.iterations,
        d.spec.polish_iterations,
        d.evaluations,
        Sig(d.search_cost)
    );
    s
}

/// The summary of a run as text, one figure a line, ending with the files written to
/// `dir` (what `nswrist simulate` prints).
pub fn run_summary_lines(s: &RunSummary, dir: &Path, files: &[&str]) -> Vec<String> {
    let f = s.final_state.euler;
    let plant = serde_json::to_value(s.plant)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    let detail = s
        .stop_detail
        .as_ref()
        .map(|d| format!(" ({d})"))
        .unwrap_or_default();
    let band = Sig(s.convergence_tolerance);
    let converged = match s.metrics.time_to_converge {
        Some(t) => format!("{t:.3} s"),
        // Cannot happen: the stop rule and time_to_converge share one definition.
        None if s.stop_reason == StopReason::Converged => "converged at the end".to_string(),
        None => "not converged".to_string(),
    };
    let mut lines = vec![
        format!("scenario {} ({plant} plant, {})", s.scenario, s.controller),
        format!(
            "stopped: {} at t = {} s{detail}",
            s.stop_reason.as_str(),
            Sig(s.t_end)
        ),
        format!("time to converge ({band} rad band): {converged}"),
        format!(
            "final (alpha, beta, gamma): ({:.3e}, {:.3e}, {:.3e}) rad",
            f[0], f[1], f[2]
        ),
        format!(
            "max |alpha| = {:.4} rad, max |beta| = {:.4} rad, effort = {:.4} rad, chattering = {:.1} sign changes/s",
            s.metrics.max_abs_alpha,
            s.metrics.max_abs_beta,
            s.metrics.control_effort,
            s.metrics.chattering
        ),
    ];
    if let Some(e) = s.metrics.max_estimate_error {
        lines.push(format!("max estimate error: {e:.3e} rad"));
    }
    if !s.metrics.stages.is_empty() {
        let stages: Vec<String> = (s.metrics.stages.iter())
            .map(|e| format!("S{} at {:.3} s", e.stage, e.t))
            .collect();
        lines.push(format!("stages: {}", stages.join(", ")));
    }
    lines.push(format!("wrote {}/{{{}}}", dir.display(), files.join(", ")));
    lines
}

/// The verdict of a validation as text: a line a section (with its first failure, or
/// the throughput it measured but did not judge), then the verdict and the files written
/// to `dir` (what `nswrist validate` prints).
pub fn validation_summary_lines(report: &Report, dir: &Path, files: &[&str]) -> Vec<String> {
    let mut lines = Vec::new();
    for s in &report.sections {
        lines.push(format!(
            "{:<14} {:<26} {} trials",
            s.name,
            s.verdict(),
            s.trials
        ));
        if s.judged && !s.passed {
            if let Some(f) = &s.first_failure {
                lines.push(format!("{:<14} first failure: {f}", ""));
            }
        }
        if !s.judged {
            if let Some(t) = s.figures["trials_per_second_2_threads"].as_f64() {
                lines.push(format!(
                    "{:<14} {} trials/s on 2 threads (wall clock)",
                    "",
                    Sig(t.round())
                ));
            }
        }
    }
    lines.push(format!(
        "{} — wrote {}/{{{}}}",
        if report.passed { "PASSED" } else { "FAILED" },
        dir.display(),
        files.join(", ")
    ));
    lines
}
