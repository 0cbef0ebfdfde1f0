//! `mog report`'s printed tables and `report.md`: a table per protocol, the warnings about
//! cells whose trials were left out of the metrics, why rounds missed, and links to the plots.

use std::fmt::Write as _;
use std::path::Path;

use super::figures::ScenarioFigures;
use crate::summary::{CellSummary, Summary};
use scenarios::metrics::Estimate;
use scenarios::trial::{Protocol, RoundFailure, TrialStatus};

/// `0.85 [0.64, 0.95]`, `-` for NaN
fn interval(e: Estimate) -> String {
    if e.value.is_nan() {
        return "-".into();
    }
    if e.lo.is_nan() {
        return format!("{:.2}", e.value);
    }
    format!("{:.2} [{:.2}, {:.2}]", e.value, e.lo, e.hi)
}

/// The summary as text tables, one per protocol, a row per cell (Markdown pipe tables, which
/// also read well in a terminal).
pub fn tables(summary: &Summary) -> String {
    let mut s = String::new();
    let with_settings = summary.sweep.has_variants();
    for protocol in Protocol::ALL {
        let cells: Vec<&CellSummary> = summary.cells.iter().filter(|c| c.cell.key.protocol == protocol).collect();
        if cells.is_empty() {
            continue;
        }
        let target = match protocol {
            Protocol::Opo => "p",
            Protocol::Apt => "N",
            Protocol::Pta => "-",
        };
        let _ = writeln!(s, "### {}\n", protocol.name().to_uppercase());
        let settings_head = if with_settings { " settings |" } else { "" };
        let _ = writeln!(s, "| hand | object | scenario | {target} |{settings_head} n | OSR | PA | AR | CGPU_s | CGPU_a | status |");
        let _ = writeln!(s, "|---|---|---|---|{}---|---|---|---|---|---|---|", if with_settings { "---|" } else { "" });
        for c in cells {
            let k = &c.cell.key;
            let settings = if with_settings { format!(" {} |", c.cell.settings_text()) } else { String::new() };
            let status = if !c.skip_reason.is_empty() {
                format!("skipped: {}", c.skip_reason)
            } else {
                let counts: Vec<String> = c.statuses.nonzero().filter(|(st, _)| *st != TrialStatus::Ok).map(|(st, n)| format!("{n} {st}")).collect();
                let mut status = if counts.is_empty() { "ok".to_string() } else { counts.join(", ") };
                if c.cell.calibration {
                    status.push_str(" (calibration)");
                }
                status
            };
            let target = if protocol == Protocol::Pta { "-".to_string() } else { k.target.to_string() };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {target} |{settings} {} | {} | {} | {} | {} | {} | {status} |",
                k.hand,
                k.object,
                k.scenario.name(),
                c.metrics.n_total,
                interval(c.metrics.osr),
                interval(c.metrics.pa),
                interval(c.metrics.ar),
                interval(c.metrics.cgpu_s),
                interval(c.metrics.cgpu_a),
            );
        }
        s.push('\n');
    }
    s
}

/// share of a cell's trials that may be left out of its metrics before the report warns
pub const EXCLUDED_WARN_SHARE: f64 = 0.01;

/// One line per cell that ran but left more than `EXCLUDED_WARN_SHARE` of its trials out of
/// the metrics (diverged or setup_failed; a skipped cell is reported as skipped instead).
pub fn warnings(summary: &Summary) -> Vec<String> {
    let mut out = Vec::new();
    for c in &summary.cells {
        let left_out = c.statuses.get(TrialStatus::Diverged) + c.statuses.get(TrialStatus::SetupFailed);
        if c.n_trials == 0 || left_out as f64 <= EXCLUDED_WARN_SHARE * c.n_trials as f64 {
            continue;
        }
        let what: Vec<String> = [TrialStatus::Diverged, TrialStatus::SetupFailed]
            .into_iter()
            .filter(|st| c.statuses.get(*st) > 0)
            .map(|st| format!("{} {st}", c.statuses.get(st)))
            .collect();
        let mut cell = c.cell.key_text();
        if !c.cell.params.is_default() {
            cell = format!("{cell} ({})", c.cell.settings_text());
        }
        out.push(format!(
            "{cell}: {} of {} trials left out of the metrics ({:.1} %: {}), which shrinks N and can bias them; the trials table's `message` column says why",
            left_out,
            c.n_trials,
            100.0 * left_out as f64 / c.n_trials as f64,
            what.join(", ")
        ));
    }
    if summary.rounds_without_delivered > 0 {
        out.push(format!(
            "{} rounds were written before the rounds table had `delivered` (mogbench before bf606e6): what they dropped in the transfer is not counted in `dropped_in_transfer`",
            summary.rounds_without_delivered
        ));
    }
    out
}

/// `DIR/report.md`: what was run and the tables.
pub fn markdown(summary: &Summary, dir: &Path) -> String {
    let m = &summary.manifest;
    let mut s = format!("# Sweep '{}'\n\n", summary.sweep.name);
    let _ = writeln!(s, "- results: `{}`", dir.display());
    let _ = writeln!(s, "- sweep hash `{}`, seed {}, {} trials per cell, {} shard(s)", m.sweep_hash, summary.sweep.seed, summary.sweep.trials, m.shards);
    let _ = writeln!(
        s,
        "- trials finished: {} of {}{}",
        summary.finished,
        m.trials,
        if summary.complete() { "" } else { " (incomplete: the metrics cover the finished trials only)" }
    );
    let _ = writeln!(s, "- runner `{}`, mogbench {} (git {})", m.runner, m.mogbench_version, crate::sweep::git_revision());
    if m.synthetic {
        let _ = writeln!(s, "- **the records are synthetic** (runner `{}`): the numbers below mean nothing about grasping", m.runner);
    }
    let warnings = warnings(summary);
    if !warnings.is_empty() {
        let _ = writeln!(s, "\n**Warnings**:\n");
        for w in &warnings {
            let _ = writeln!(s, "- {w}");
        }
    }
    let _ = writeln!(
        s,
        "\nValues are `estimate [95% interval]`: Wilson for OSR and AR, Student-t for the others (PA: of the mean squared error). n counts the trials used (not diverged, skipped or setup_failed; a `hand_error` is the robot failing and counts). k is the objects to move (p, N_target; PTA: the objects in the scene): CGPU_s = mean rounds / k, CGPU_a = mean t_opo / (k t_SOG) with t_SOG the mean t_opo of the OPO p = 1 calibration cell; `-` where it is missing.\n"
    );
    s.push_str(&tables(summary));
    s.push_str(&failure_table(summary));
    s
}

/// Why rounds missed, per cell that ran rounds: the count of each failure mode.
pub fn failure_table(summary: &Summary) -> String {
    let cells: Vec<&CellSummary> = summary.cells.iter().filter(|c| c.failures.iter().sum::<u64>() > 0).collect();
    if cells.is_empty() {
        return String::new();
    }
    let with_settings = summary.sweep.has_variants();
    let mut s = String::from(
        "### Why rounds missed\n\nRounds of each cell by how they ended (the `failure` column of `rounds`; every round, returning ones included), and the objects the cell's APT and PTA rounds held after the hold but dropped in the transfer (`dropped_in_transfer`).\n\n",
    );
    let names: Vec<&str> = RoundFailure::ALL.iter().map(|f| f.name()).collect();
    let _ = writeln!(
        s,
        "| protocol | hand | object | scenario | target |{} rounds | {} | dropped_in_transfer |",
        if with_settings { " settings |" } else { "" },
        names.join(" | ")
    );
    let _ = writeln!(s, "|---|---|---|---|---|{}---|{}---|", if with_settings { "---|" } else { "" }, "---|".repeat(names.len()));
    for c in cells {
        let k = &c.cell.key;
        let settings = if with_settings { format!(" {} |", c.cell.settings_text()) } else { String::new() };
        let counts: Vec<String> = c.failures.iter().map(|n| n.to_string()).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |{settings} {} | {} | {} |",
            k.protocol.name(),
            k.hand,
            k.object,
            k.scenario.name(),
            k.target,
            c.failures.iter().sum::<u64>(),
            counts.join(" | "),
            c.dropped_in_transfer
        );
    }
    s.push('\n');
    s
}

/// `report.md`'s links to the plots under `plots/`, a list per scenario.
pub fn plot_links(scenarios: &[ScenarioFigures]) -> String {
    if scenarios.iter().all(|s| s.figures.is_empty()) {
        return String::new();
    }
    let mut s = String::from("### Plots\n\nAll of them, with the status counts, in `report.html`.\n");
    for sc in scenarios {
        let _ = writeln!(s, "\n#### {}\n", sc.scenario.name());
        for f in &sc.figures {
            let _ = writeln!(s, "![{}](plots/{}.svg)", f.title, f.name);
        }
        for (why, cells) in super::figures::missing_by_reason(&sc.missing) {
            let _ = writeln!(s, "\nNothing to plot ({why}): {}.", cells.join(", "));
        }
    }
    s
}
