//! The report's plots and page (`runs::report`), on a sweep of the fake runner with every
//! protocol, three hands, three objects, both scenarios and a swept setting: every plotted
//! value is its `summary` row's, every SVG is XML with one mark per cell, the page carries
//! every plot and fetches nothing, and a partial run plots what is there and names the rest.

mod sweep_support;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use runs::report::figures::{figures, Chart, Metric, ScenarioFigures, XAxis};
use runs::report::svg;
use runs::run_sweep;
use runs::sweep::{NoProgress, Plan, RunOptions, Shard, Sweep};
use sweep_support::fake::FakeRunner;
use sweep_support::{cell_float, float_cell, read_files, scratch, Rows};

const SWEPT: &str = r#"
name = "plots"
seed = 11
trials = 12
hands = ["robotiq_2f85", "barrett_bh8", "softhand2"]
objects = ["cube_m_s", "sphere_m_s", "irreg"]
scenarios = ["pile", "surface"]
[[protocol]]
kind = "opo"
targets = [1, 2, 3]
[[protocol]]
kind = "apt"
targets = [5, 10]
[[protocol]]
kind = "pta"
[overrides]
friction = [0.4, 0.7]
counting = "height"
"#;

fn fake_run(name: &str, text: &str, shard: Shard) -> (Sweep, PathBuf) {
    let sweep = Sweep::from_toml("plots.toml", text).unwrap();
    let out = scratch(name);
    let options = RunOptions { threads: Some(2), shard, ..RunOptions::new(&out) };
    run_sweep(&sweep, &FakeRunner::new("fake", Duration::ZERO), &options, &mut NoProgress).unwrap();
    runs::report::report(&out).unwrap();
    (sweep, out)
}

fn summary_figures(out: &Path) -> Vec<ScenarioFigures> {
    figures(&runs::summary::summarise(out).unwrap())
}

/// The `summary` table's rows by cell index, each as column name to text (floats as bits).
fn rows_by_cell(out: &Path, sweep: &Sweep) -> BTreeMap<u32, BTreeMap<String, String>> {
    let table: Rows = read_files(&[out.join("summary.parquet")]);
    let names: Vec<&str> = table.columns.iter().map(|(n, _)| n.as_str()).collect();
    let mut by_cell = BTreeMap::new();
    for cell in Plan::new(sweep, &[]).cells {
        let k = &cell.key;
        let want = [k.protocol.name(), k.hand.as_str(), k.object.as_str(), k.scenario.name(), &k.target.to_string(), &cell.variant.to_string()];
        let keys = ["protocol", "hand", "object", "scenario", "target", "variant"].map(|c| names.iter().position(|n| *n == c).unwrap());
        let matching: Vec<&Vec<String>> = table.rows.iter().filter(|r| keys.iter().zip(&want).all(|(&i, w)| r[i] == *w)).collect();
        assert_eq!(matching.len(), 1, "{want:?}");
        by_cell.insert(cell.index, names.iter().map(|n| n.to_string()).zip(matching[0].iter().cloned()).collect());
    }
    by_cell
}

fn value(row: &BTreeMap<String, String>, column: &str) -> f64 {
    cell_float(&row[column])
}

fn column_of(metric: Metric) -> &'static str {
    match metric {
        Metric::Osr => "osr",
        Metric::Pa => "pa",
        Metric::CgpuA => "cgpu_a",
        Metric::Cgpu => "cgpu",
    }
}

#[test]
fn every_plotted_value_is_the_summary_row_of_its_cell() {
    let (sweep, out) = fake_run("report-values", SWEPT, Shard::ALL);
    let rows = rows_by_cell(&out, &sweep);
    let scenarios = summary_figures(&out);
    assert_eq!(scenarios.iter().map(|s| s.scenario.name()).collect::<Vec<_>>(), ["pile", "surface"]);
    let mut checked = 0;
    let mut colours: BTreeMap<&str, usize> = BTreeMap::new();
    for sc in &scenarios {
        let s = sc.scenario.name();
        let names: Vec<&str> = sc.figures.iter().map(|f| f.name.as_str()).collect();
        let expected: Vec<String> =
            ["osr", "pa", "cgpu", "pta", "phases", "failures", "friction-opo", "friction-apt", "friction-pta"].iter().map(|n| format!("{s}-{n}")).collect();
        assert_eq!(names, expected, "one figure per view; counting has one value and gets none");
        for f in &sc.figures {
            // each figure's points, by metric: every cell of the scenario and protocol with a value, once
            let mut plotted: BTreeMap<&str, Vec<u32>> = BTreeMap::new();
            match &f.chart {
                Chart::Lines(lines) => {
                    for panel in &lines.panels {
                        let column = column_of(panel.metric);
                        for series in &panel.series {
                            assert_eq!(*colours.entry(&series.name).or_insert(series.colour), series.colour, "{} has one colour in every figure", series.name);
                            for p in &series.points {
                                let row = &rows[&p.cell];
                                assert_eq!(row["scenario"], s, "{}", f.name);
                                assert_eq!(
                                    (&row[column], &row[&format!("{column}_lo")], &row[&format!("{column}_hi")]),
                                    (&float_cell(p.estimate.value), &float_cell(p.estimate.lo), &float_cell(p.estimate.hi)),
                                    "{} cell {}",
                                    f.name,
                                    p.cell
                                );
                                let x_is_right = match &lines.x_axis {
                                    XAxis::Names(names) => names[p.x as usize] == row["object"],
                                    XAxis::Numbers { integers: true } => p.x.to_string() == row["target"],
                                    XAxis::Numbers { integers: false } => row["settings"].split(',').any(|kv| kv == format!("friction={}", p.x)),
                                };
                                assert!(x_is_right, "{}: x {} for {row:?}", f.name, p.x);
                                assert!(series.name.starts_with(&row["hand"]), "{}: series {} for {}", f.name, series.name, row["hand"]);
                                plotted.entry(column).or_default().push(p.cell);
                                checked += 1;
                            }
                        }
                    }
                    let protocol = match f.name.rsplit('-').next().unwrap() {
                        "osr" | "pa" | "opo" => "opo",
                        "cgpu" | "apt" => "apt",
                        _ => "pta",
                    };
                    for (column, mut cells) in plotted {
                        cells.sort();
                        let want: Vec<u32> = rows
                            .iter()
                            .filter(|(_, r)| r["scenario"] == s && r["protocol"] == protocol && value(r, column).is_finite())
                            .map(|(c, _)| *c)
                            .collect();
                        assert_eq!(cells, want, "{}: {column}", f.name);
                    }
                }
                Chart::Bars(bars) => {
                    for bar in &bars.bars {
                        let row = &rows[&bar.cell];
                        assert_eq!(row["scenario"], s);
                        if f.name.ends_with("-phases") {
                            for (layer, v) in bars.layers.iter().zip(&bar.values) {
                                assert_eq!(row[&format!("t_{layer}")], float_cell(*v), "{} cell {}", f.name, bar.cell);
                            }
                        } else {
                            let counts: Vec<f64> = bars.layers.iter().map(|l| row[&format!("failure_{l}")].parse::<f64>().unwrap()).collect();
                            let rounds: f64 = counts.iter().sum();
                            assert_eq!(bar.values, counts.iter().map(|n| n / rounds).collect::<Vec<_>>(), "{} cell {}", f.name, bar.cell);
                        }
                        checked += 1;
                    }
                    let mut cells: Vec<u32> = bars.bars.iter().map(|b| b.cell).collect();
                    cells.sort();
                    let want: Vec<u32> = rows.iter().filter(|(_, r)| r["scenario"] == s && r["n_used"] != "0").map(|(c, _)| *c).collect();
                    assert_eq!(cells, want, "{}: a bar per cell that ran", f.name);
                }
            }
        }
    }
    assert!(checked > 500, "{checked} values checked");
}

#[test]
fn every_plot_is_well_formed_svg_with_one_mark_per_cell() {
    let (_, out) = fake_run("report-svg", SWEPT, Shard::ALL);
    let scenarios = summary_figures(&out);
    let mut on_disk: Vec<String> = std::fs::read_dir(out.join("plots")).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    on_disk.sort();
    let mut written: Vec<String> = scenarios.iter().flat_map(|s| &s.figures).map(|f| format!("{}.svg", f.name)).collect();
    written.sort();
    assert_eq!(on_disk, written);
    for f in scenarios.iter().flat_map(|s| &s.figures) {
        let text = std::fs::read_to_string(out.join("plots").join(format!("{}.svg", f.name))).unwrap();
        let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", f.name));
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        let elements = |tag: &'static str| doc.descendants().filter(move |n| n.tag_name().name() == tag);
        match &f.chart {
            Chart::Lines(lines) => {
                let points: usize = lines.panels.iter().flat_map(|p| &p.series).map(|s| s.points.len()).sum();
                assert!(points > 0, "{}", f.name);
                assert_eq!(elements("circle").count(), points, "{}: a circle per cell", f.name);
            }
            Chart::Bars(bars) => {
                let hex = |layer: usize| {
                    let c = svg::colour(bars.colours[layer]);
                    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
                };
                let segments: usize = bars.bars.iter().map(|b| b.values.iter().filter(|v| **v > 0.0).count()).sum();
                let mut distinct = bars.colours.clone();
                distinct.sort();
                distinct.dedup();
                assert_eq!(distinct.len(), bars.layers.len(), "{}: a colour per layer", f.name);
                let layer_rects = elements("rect").filter(|r| (0..bars.layers.len()).any(|i| r.attribute("fill") == Some(hex(i).as_str()))).count();
                assert_eq!(layer_rects, segments + bars.layers.len(), "{}: a rect per non-zero layer of each bar, a square per legend entry", f.name);
            }
        }
    }
}

#[test]
fn the_page_holds_every_plot_and_fetches_nothing() {
    let (_, out) = fake_run("report-page", SWEPT, Shard::ALL);
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    let markdown = std::fs::read_to_string(out.join("report.md")).unwrap();
    let scenarios = summary_figures(&out);
    let all: Vec<_> = scenarios.iter().flat_map(|s| &s.figures).collect();
    assert_eq!(page.matches("<svg").count(), all.len());
    for f in &all {
        assert!(page.contains(&format!("<figure id=\"{}\">", f.name)), "{}", f.name);
        assert!(markdown.contains(&format!("](plots/{}.svg)", f.name)), "report.md links {}", f.name);
    }
    for outside in ["http:", "https:", "<script", "<link", "<img", "<iframe", "<object", "url(", "@import", " src="] {
        assert!(!page.contains(outside), "the page has '{outside}'");
    }
    // links only within the page: the contents, one per figure
    let links: Vec<&str> = page.split(" href=\"").skip(1).collect();
    assert_eq!(links.len(), all.len());
    assert!(links.iter().all(|l| l.starts_with('#')), "a link out of the page");
    for head in ["sweep hash", "seed", "git revision", "mogbench", "Trials by status", "records are synthetic"] {
        assert!(page.contains(head), "the page has no '{head}'");
    }
}

#[test]
fn a_partial_run_plots_the_finished_cells_and_names_the_missing_ones() {
    // one trial a cell and the first of two shards: the cells of even index ran, the others not
    let text = SWEPT.replace("trials = 12", "trials = 1");
    let (sweep, out) = fake_run("report-partial", &text, Shard { k: 0, n: 2 });
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("Incomplete"), "the page says the run is partial");
    let scenarios = summary_figures(&out);
    let plan = Plan::new(&sweep, &[]);
    for sc in &scenarios {
        for f in &sc.figures {
            let cells: Vec<u32> = match &f.chart {
                Chart::Lines(l) => l.panels.iter().flat_map(|p| &p.series).flat_map(|s| &s.points).map(|p| p.cell).collect(),
                Chart::Bars(b) => b.bars.iter().map(|b| b.cell).collect(),
            };
            assert!(cells.iter().all(|c| c % 2 == 0), "{} plots a cell that did not run", f.name);
        }
        for cell in plan.cells.iter().filter(|c| c.key.scenario == sc.scenario && c.index % 2 == 1) {
            let named = sc.missing.iter().find(|m| m.cell.starts_with(&cell.key_text())).unwrap_or_else(|| panic!("{} is not named", cell.key_text()));
            assert!(named.why == "no finished trials" || named.why.starts_with("skipped: "), "{named:?}");
            assert!(page.contains(&runs_escape(&named.cell)) && page.contains(&runs_escape(&named.why)), "the page names {named:?}");
        }
    }
}

fn runs_escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}
