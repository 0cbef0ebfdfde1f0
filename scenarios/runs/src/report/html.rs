//! `DIR/report.html`: one page that opens anywhere, offline: the provenance, the status counts,
//! the cells with nothing to plot, and every figure inline as SVG. Nothing is fetched: no
//! scripts, fonts, style sheets or images from elsewhere.

use std::fmt::Write as _;

use super::figures::{index_or_push, missing_by_reason, ScenarioFigures};
use crate::summary::Summary;
use scenarios::trial::{StatusCounts, TrialStatus};

const STYLE: &str = "body{font-family:sans-serif;max-width:1180px;margin:1.5em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:2px 8px;font-size:13px;text-align:left}\
th{background:#f4f4f4}figure{margin:1.5em 0;overflow-x:auto}figcaption{font-size:13px;color:#444}\
.warn{color:#a40000}svg{max-width:100%;height:auto}";

/// The page, from the summary, its figures and their SVG (`svgs[i][j]` draws
/// `scenarios[i].figures[j]`).
pub fn page(summary: &Summary, git_revision: &str, scenarios: &[ScenarioFigures], svgs: &[Vec<String>]) -> String {
    let m = &summary.manifest;
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>mogbench: {}</title><style>{STYLE}</style></head><body>\n",
        escape(&summary.sweep.name)
    );
    let _ = writeln!(s, "<h1>Sweep '{}'</h1>", escape(&summary.sweep.name));
    if m.synthetic {
        let _ = writeln!(
            s,
            "<p class=\"warn\"><b>The records are synthetic</b> (runner <code>{}</code>): the numbers mean nothing about grasping.</p>",
            escape(&m.runner)
        );
    }
    if !summary.complete() {
        let _ = writeln!(s, "<p class=\"warn\">Incomplete: {} of {} trials finished; the plots show the finished ones.</p>", summary.finished, m.trials);
    }
    s.push_str("<table>\n");
    for (k, v) in [
        ("sweep hash", m.sweep_hash.clone()),
        ("seed", summary.sweep.seed.to_string()),
        ("trials per cell", summary.sweep.trials.to_string()),
        ("trials finished", format!("{} of {}", summary.finished, m.trials)),
        ("shards", m.shards.to_string()),
        ("runner", m.runner.clone()),
        ("mogbench", m.mogbench_version.clone()),
        ("git revision", git_revision.to_string()),
        ("sweep file", summary.sweep.origin.clone()),
    ] {
        let _ = writeln!(s, "<tr><th>{k}</th><td>{}</td></tr>", escape(&v));
    }
    s.push_str("</table>\n");
    let warnings = super::warnings(summary);
    if !warnings.is_empty() {
        s.push_str("<p class=\"warn\">Warnings:</p><ul>\n");
        for w in &warnings {
            let _ = writeln!(s, "<li>{}</li>", escape(w));
        }
        s.push_str("</ul>\n");
    }
    s.push_str("<p>Error bars are 95% intervals: Wilson for OSR, Student-t for the others. Each figure is also a file under <code>plots/</code>.</p>\n<ul>\n");
    for f in scenarios.iter().flat_map(|sc| &sc.figures) {
        let _ = writeln!(s, "<li><a href=\"#{}\">{}</a></li>", f.name, escape(&f.title));
    }
    s.push_str("</ul>\n");
    for (sc, svgs) in scenarios.iter().zip(svgs) {
        let _ = writeln!(s, "<h2>{}</h2>", sc.scenario.name());
        for (why, cells) in missing_by_reason(&sc.missing) {
            let _ = writeln!(s, "<p>Nothing to plot ({}): {}.</p>", escape(why), escape(&cells.join(", ")));
        }
        for (f, svg) in sc.figures.iter().zip(svgs) {
            let _ = writeln!(
                s,
                "<figure id=\"{}\">{}<figcaption>{} (<code>plots/{}.svg</code>)</figcaption></figure>",
                f.name,
                inline(svg),
                escape(&f.title),
                f.name
            );
        }
    }
    status_tables(&mut s, summary);
    s.push_str("</body></html>\n");
    s
}

/// The trials by status: per protocol, hand and scenario, then (folded) per cell; a column
/// for each status that occurs.
fn status_tables(s: &mut String, summary: &Summary) {
    let statuses: Vec<TrialStatus> = TrialStatus::ALL.into_iter().filter(|st| summary.cells.iter().any(|c| c.statuses.get(*st) > 0)).collect();
    s.push_str("<h2>Trials by status</h2>\n<table><tr><th>protocol</th><th>hand</th><th>scenario</th>");
    for st in &statuses {
        let _ = write!(s, "<th>{st}</th>");
    }
    s.push_str("<th>trials</th></tr>\n");
    let mut groups: Vec<((&str, &str, &str), StatusCounts, u64)> = Vec::new();
    for c in &summary.cells {
        let k = &c.cell.key;
        let key = (k.protocol.name(), k.hand.as_str(), k.scenario.name());
        let i = index_or_push(&mut groups, |g| g.0 == key, || (key, StatusCounts::default(), 0));
        groups[i].1.add_counts(&c.statuses);
        groups[i].2 += c.n_trials as u64;
    }
    for ((protocol, hand, scenario), counts, n) in &groups {
        let _ = write!(s, "<tr><td>{protocol}</td><td>{}</td><td>{scenario}</td>", escape(hand));
        for st in &statuses {
            let _ = write!(s, "<td>{}</td>", counts.get(*st));
        }
        let _ = writeln!(s, "<td>{n}</td></tr>");
    }
    s.push_str("</table>\n");
    cell_status_table(s, summary, &statuses);
}

/// Every cell's trials by status, folded away (a `<details>` needs no script).
fn cell_status_table(s: &mut String, summary: &Summary, statuses: &[TrialStatus]) {
    let varied = summary.sweep.has_variants();
    s.push_str("<details><summary>Every cell</summary>\n<table><tr><th>protocol</th><th>hand</th><th>object</th><th>scenario</th><th>target</th>");
    if varied {
        s.push_str("<th>settings</th>");
    }
    for st in statuses {
        let _ = write!(s, "<th>{st}</th>");
    }
    s.push_str("<th>trials</th></tr>\n");
    for c in &summary.cells {
        let k = &c.cell.key;
        let _ = write!(
            s,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>",
            k.protocol.name(),
            escape(&k.hand),
            escape(&k.object),
            k.scenario.name(),
            k.target
        );
        if varied {
            let _ = write!(s, "<td>{}</td>", escape(&c.cell.settings_text()));
        }
        for st in statuses {
            let _ = write!(s, "<td>{}</td>", c.statuses.get(*st));
        }
        let _ = writeln!(s, "<td>{}</td></tr>", c.n_trials);
    }
    s.push_str("</table></details>\n");
}

/// An SVG document as an element of the page: without its XML declaration and namespace
/// attribute (HTML knows `<svg>`; the namespace URL is the one address the page would carry).
fn inline(svg: &str) -> String {
    let body = match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    };
    body.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}

pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
