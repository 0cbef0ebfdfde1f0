//! `mog report DIR`: from a results directory's summary (`crate::summary`), the printed
//! tables and `report.md` (`text`), the plots as SVG files under `plots/` (`figures` holds
//! their data, `svg` draws it), and `report.html`, one page with all of it (`html`).

pub mod figures;
mod html;
pub mod svg;
mod text;

use std::path::Path;

pub use text::{failure_table, markdown, tables, warnings, EXCLUDED_WARN_SHARE};

use crate::summary::{summarise, write_summary_table};
use crate::sweep::dataset;
use crate::sweep::SweepError;

/// `mog report DIR`: summarise, write `summary.parquet`, the plots, `report.html` and
/// `report.md`; give the report text.
pub fn report(dir: &Path) -> Result<String, SweepError> {
    let summary = summarise(dir)?;
    write_summary_table(dir, &summary)?;
    let scenarios = figures::figures(&summary);
    let svgs: Vec<Vec<String>> =
        scenarios.iter().map(|sc| sc.figures.iter().map(svg::render).collect::<Result<_, _>>()).collect::<Result<_, _>>().map_err(SweepError::output)?;
    let plots = dir.join(dataset::PLOTS_DIR);
    dataset::remove_plots(dir)?;
    std::fs::create_dir_all(&plots).map_err(|e| SweepError::output(format!("cannot create '{}': {e}", plots.display())))?;
    for (f, svg) in scenarios.iter().flat_map(|sc| &sc.figures).zip(svgs.iter().flatten()) {
        dataset::write_atomic(&plots.join(format!("{}.svg", f.name)), svg.as_bytes())?;
    }
    let page = html::page(&summary, crate::sweep::git_revision(), &scenarios, &svgs);
    dataset::write_atomic(&dir.join(dataset::HTML_FILE), page.as_bytes())?;
    let mut text = markdown(&summary, dir);
    text.push_str(&text::plot_links(&scenarios));
    dataset::write_atomic(&dir.join(dataset::REPORT_FILE), text.as_bytes())?;
    Ok(text)
}
