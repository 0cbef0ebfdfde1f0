//! The data behind the report's plots, built from a summary alone. Each plotted point and bar
//! names the summary cell it shows (`Cell::index`), so a test can hold every plotted value to
//! its `summary` row; `svg` draws these and nothing else.
//!
//! Per scenario: OSR and PA against p (OPO), CGPU_a and CGPU against N_target (APT), PTA's
//! CGPU_a and CGPU per object, the mean phase times and the failure modes of each cell, and
//! for every swept setting the protocol's headline metric against it.

use crate::summary::{CellSummary, Summary};
use crate::sweep::Override;
use scenarios::metrics::{CellMetrics, Estimate};
use scenarios::trial::{Protocol, RoundFailure, Scenario};

/// One plotted value with its 95% interval (NaN ends: no interval) and the cell it comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub x: f64,
    pub estimate: Estimate,
    /// `Cell::index` of the summary row
    pub cell: u32,
}

/// A line of points, one colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub name: String,
    /// its colour's index: the same name has the same colour in every figure of the report
    pub colour: usize,
    pub points: Vec<Point>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub title: String,
    /// what y is
    pub metric: Metric,
    pub series: Vec<Series>,
}

/// What x means: a number (p, N_target, a numeric setting), or a position in a list of names
/// (objects, word settings) with the point at the name's index.
#[derive(Clone, Debug, PartialEq)]
pub enum XAxis {
    Numbers { integers: bool },
    Names(Vec<String>),
}

/// Panels of lines sharing axes' meaning and series colours.
#[derive(Clone, Debug, PartialEq)]
pub struct Lines {
    pub x_label: String,
    pub x_axis: XAxis,
    /// the y axis runs over [0, 1] (a rate)
    pub unit_range: bool,
    /// a level drawn across every panel: CGPU 1, the cost of single-object picking
    pub reference: Option<f64>,
    /// panels per row; `None`: up to three
    pub columns: Option<usize>,
    pub panels: Vec<Panel>,
}

/// One cell's bar: a value per layer, stacked.
#[derive(Clone, Debug, PartialEq)]
pub struct Bar {
    pub label: String,
    pub cell: u32,
    pub values: Vec<f64>,
}

/// Horizontal stacked bars, one per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Bars {
    pub layers: Vec<&'static str>,
    /// each layer's colour, an index into the report's palette
    pub colours: Vec<usize>,
    pub x_label: String,
    pub bars: Vec<Bar>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Chart {
    Lines(Lines),
    Bars(Bars),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// the file stem under `DIR/plots/`: `pile-osr`
    pub name: String,
    pub title: String,
    pub chart: Chart,
}

/// The figures of one scenario, and the cells it has no values for.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioFigures {
    pub scenario: Scenario,
    pub figures: Vec<Figure>,
    pub missing: Vec<Missing>,
}

/// A cell with nothing to plot, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Missing {
    /// `opo/softhand2/cube_m_s/pile/1`, with its settings when the sweep varies them
    pub cell: String,
    pub why: String,
}

/// A metric a line plot shows.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Metric {
    Osr,
    Pa,
    CgpuA,
    Cgpu,
}

impl Metric {
    pub fn name(self) -> &'static str {
        match self {
            Metric::Osr => "OSR",
            Metric::Pa => "PA",
            Metric::CgpuA => "CGPU_a",
            Metric::Cgpu => "CGPU",
        }
    }

    pub fn of(self, m: &CellMetrics) -> Estimate {
        match self {
            Metric::Osr => m.osr,
            Metric::Pa => m.pa,
            Metric::CgpuA => m.cgpu_a,
            Metric::Cgpu => m.cgpu,
        }
    }

    /// the metric a protocol is read by (SPEC section 3: OPO by OSR, APT and PTA by CGPU_a)
    pub fn headline(protocol: Protocol) -> Metric {
        match protocol {
            Protocol::Opo => Metric::Osr,
            Protocol::Apt | Protocol::Pta => Metric::CgpuA,
        }
    }

    /// the y axis's label
    pub fn axis_label(self) -> &'static str {
        match self {
            Metric::Osr => "OSR (exactly p held)",
            Metric::Pa => "PA (RMSE of the count)",
            Metric::CgpuA => "CGPU_a",
            Metric::Cgpu => "CGPU",
        }
    }

    fn lines(self, x_label: &str, x_axis: XAxis, panels: Vec<Panel>) -> Lines {
        Lines {
            x_label: x_label.into(),
            x_axis,
            unit_range: self == Metric::Osr,
            reference: matches!(self, Metric::Cgpu | Metric::CgpuA).then_some(1.0),
            columns: None,
            panels,
        }
    }
}

/// The mean phase times of `CellSummary::times` that stack into a round's time
pub const PHASES: [&str; 4] = ["approach", "grasp", "lift", "transfer"];
const PHASE_TIMES: [usize; 4] = [0, 1, 2, 4];

/// The failure modes' colours (`RoundFailure::ALL` order) in the palette: success green,
/// the misses in the warm and dark ones, extra objects blue
const FAILURE_COLOURS: [usize; RoundFailure::COUNT] = [2, 1, 7, 3, 4, 5, 6, 0];

/// Every scenario's figures, in `Scenario::ALL` order; scenarios without cells are left out.
pub fn figures(summary: &Summary) -> Vec<ScenarioFigures> {
    let varied = summary.sweep.has_variants();
    let mut out = Vec::new();
    for scenario in Scenario::ALL {
        let cells: Vec<&CellSummary> = summary.cells.iter().filter(|c| c.cell.key.scenario == scenario).collect();
        if cells.is_empty() {
            continue;
        }
        let view = View { scenario: scenario.name(), varied, cells: &cells };
        let mut figures = view.opo();
        figures.extend(view.apt());
        figures.extend(view.pta());
        figures.extend(view.phases());
        figures.extend(view.failures());
        for o in summary.sweep.overrides.iter().filter(|o| o.is_swept()) {
            figures.extend(view.against(o, &summary.sweep.overrides));
        }
        out.push(ScenarioFigures { scenario, figures, missing: cells.iter().filter_map(|c| missing(c, varied)).collect() });
    }
    colour_series(&mut out);
    out
}

/// One scenario's cells, and how their lines and bars are named.
struct View<'a> {
    scenario: &'static str,
    /// the sweep has several variants: lines and labels name the settings too
    varied: bool,
    cells: &'a [&'a CellSummary],
}

fn target(c: &CellSummary) -> f64 {
    c.cell.key.target as f64
}

fn object(c: &CellSummary) -> String {
    c.cell.key.object.clone()
}

impl View<'_> {
    fn of(&self, protocol: Protocol) -> Vec<&CellSummary> {
        self.cells.iter().copied().filter(|c| c.cell.key.protocol == protocol).collect()
    }

    /// a line per hand, and per variant when the sweep has several
    fn line(&self, c: &CellSummary) -> String {
        if self.varied {
            format!("{} {}", c.cell.key.hand, c.cell.settings_text())
        } else {
            c.cell.key.hand.clone()
        }
    }

    /// a bar's label: `opo p=2 robotiq_2f85 cube_m_s`, with the settings when they vary
    fn label(&self, c: &CellSummary) -> String {
        let k = &c.cell.key;
        let target = match k.protocol {
            Protocol::Opo => format!(" p={}", k.target),
            Protocol::Apt => format!(" N={}", k.target),
            Protocol::Pta => String::new(),
        };
        let settings = if self.varied { format!(" {}", c.cell.settings_text()) } else { String::new() };
        format!("{}{target} {} {}{settings}", k.protocol.name(), k.hand, k.object)
    }

    /// OSR and PA against p
    fn opo(&self) -> Vec<Figure> {
        let opo = self.of(Protocol::Opo);
        if opo.is_empty() {
            return Vec::new();
        }
        let s = self.scenario;
        [(Metric::Osr, "osr"), (Metric::Pa, "pa")]
            .into_iter()
            .map(|(metric, stem)| Figure {
                name: format!("{s}-{stem}"),
                title: format!("{s}: OPO {} against p", metric.name()),
                chart: Chart::Lines(metric.lines(
                    "p (objects to hold)",
                    XAxis::Numbers { integers: true },
                    panels(&opo, object, |c| self.line(c), target, metric),
                )),
            })
            .collect()
    }

    /// APT's CGPU_a and CGPU against N_target: a row of CGPU_a panels over a row of CGPU ones
    fn apt(&self) -> Option<Figure> {
        let apt = self.of(Protocol::Apt);
        if apt.is_empty() {
            return None;
        }
        let mut all = Vec::new();
        for metric in [Metric::CgpuA, Metric::Cgpu] {
            all.extend(panels(&apt, |c| format!("{} {}", c.cell.key.object, metric.name()), |c| self.line(c), target, metric));
        }
        let mut lines = Metric::CgpuA.lines("N_target (objects to deliver)", XAxis::Numbers { integers: true }, all);
        let objects = distinct(apt.iter().map(|c| object(c))).len();
        lines.columns = (objects <= 4).then_some(objects);
        let s = self.scenario;
        Some(Figure { name: format!("{s}-cgpu"), title: format!("{s}: APT CGPU_a and CGPU against N_target"), chart: Chart::Lines(lines) })
    }

    /// PTA's CGPU_a and CGPU per object
    fn pta(&self) -> Option<Figure> {
        let pta = self.of(Protocol::Pta);
        if pta.is_empty() {
            return None;
        }
        let names = distinct(pta.iter().map(|c| object(c)));
        let at = |c: &CellSummary| names.iter().position(|n| *n == c.cell.key.object).unwrap_or(0) as f64;
        let mut all = Vec::new();
        for metric in [Metric::CgpuA, Metric::Cgpu] {
            all.extend(panels(&pta, |_| format!("PTA {}", metric.name()), |c| self.line(c), at, metric));
        }
        let s = self.scenario;
        Some(Figure {
            name: format!("{s}-pta"),
            title: format!("{s}: PTA CGPU_a and CGPU per object"),
            chart: Chart::Lines(Metric::CgpuA.lines("object", XAxis::Names(names.clone()), all)),
        })
    }

    /// each cell's mean phase times, stacked
    fn phases(&self) -> Option<Figure> {
        let bars: Vec<Bar> = self
            .cells
            .iter()
            .filter(|c| c.metrics.n_total > 0 && PHASE_TIMES.iter().all(|&i| c.times[i].is_finite()))
            .map(|c| Bar { label: self.label(c), cell: c.cell.index, values: PHASE_TIMES.iter().map(|&i| c.times[i]).collect() })
            .collect();
        let s = self.scenario;
        (!bars.is_empty()).then(|| Figure {
            name: format!("{s}-phases"),
            title: format!("{s}: mean time of a trial by phase"),
            chart: Chart::Bars(Bars { layers: PHASES.to_vec(), colours: (0..PHASES.len()).collect(), x_label: "mean seconds per trial".into(), bars }),
        })
    }

    /// each cell's rounds by failure mode, as shares
    fn failures(&self) -> Option<Figure> {
        let bars: Vec<Bar> = self
            .cells
            .iter()
            .filter(|c| c.failures.iter().sum::<u64>() > 0)
            .map(|c| {
                let rounds = c.failures.iter().sum::<u64>() as f64;
                Bar {
                    label: format!("{} ({rounds} rounds)", self.label(c)),
                    cell: c.cell.index,
                    values: c.failures.iter().map(|&n| n as f64 / rounds).collect(),
                }
            })
            .collect();
        let s = self.scenario;
        (!bars.is_empty()).then(|| Figure {
            name: format!("{s}-failures"),
            title: format!("{s}: how the rounds ended"),
            chart: Chart::Bars(Bars {
                layers: RoundFailure::ALL.iter().map(|f| f.name()).collect(),
                colours: FAILURE_COLOURS.to_vec(),
                x_label: "share of the cell's rounds".into(),
                bars,
            }),
        })
    }

    /// Each protocol's headline metric against the swept setting `o`, a panel per object and
    /// target; the other swept settings of `overrides` split a hand's line.
    fn against(&self, o: &Override, overrides: &[Override]) -> Vec<Figure> {
        let setting = o.setting;
        let value_of = |c: &CellSummary| c.cell.params.values().into_iter().find(|v| v.setting() == setting);
        let numbers: Option<Vec<f64>> = o.values.iter().map(|v| v.number()).collect();
        let texts: Vec<String> = o.values.iter().map(|v| v.text()).collect();
        let x_axis = if numbers.is_some() { XAxis::Numbers { integers: false } } else { XAxis::Names(texts.clone()) };
        let x = |c: &CellSummary| match value_of(c) {
            Some(v) if numbers.is_some() => v.number().unwrap_or(f64::NAN),
            Some(v) => texts.iter().position(|t| *t == v.text()).map_or(f64::NAN, |i| i as f64),
            None => f64::NAN,
        };
        let swept_rest = overrides.iter().any(|x| x.setting != setting && x.is_swept());
        let line = |c: &CellSummary| {
            let rest: Vec<String> =
                c.cell.params.values().iter().filter(|v| v.setting() != setting).map(|v| format!("{}={}", v.setting().name(), v.text())).collect();
            if swept_rest && !rest.is_empty() {
                format!("{} {}", c.cell.key.hand, rest.join(","))
            } else {
                c.cell.key.hand.clone()
            }
        };
        let s = self.scenario;
        let mut figures = Vec::new();
        for protocol in Protocol::ALL {
            let cells = self.of(protocol);
            if cells.is_empty() {
                continue;
            }
            let metric = Metric::headline(protocol);
            let panel = |c: &CellSummary| match protocol {
                Protocol::Opo => format!("{} p = {}", c.cell.key.object, c.cell.key.target),
                Protocol::Apt => format!("{} N = {}", c.cell.key.object, c.cell.key.target),
                Protocol::Pta => c.cell.key.object.clone(),
            };
            figures.push(Figure {
                name: format!("{s}-{}-{}", setting.name(), protocol.name()),
                title: format!("{s}: {} {} against {}", protocol.name().to_uppercase(), metric.name(), setting.name()),
                chart: Chart::Lines(metric.lines(setting.name(), x_axis.clone(), panels(&cells, panel, line, x, metric))),
            });
        }
        figures
    }
}

/// The index of the first item `is` accepts, `make()` appended when none does: grouping in
/// first-seen order.
pub(super) fn index_or_push<T>(items: &mut Vec<T>, is: impl Fn(&T) -> bool, make: impl FnOnce() -> T) -> usize {
    match items.iter().position(is) {
        Some(i) => i,
        None => {
            items.push(make());
            items.len() - 1
        }
    }
}

/// Gives each series name one colour across the report, in first-seen order.
fn colour_series(scenarios: &mut [ScenarioFigures]) {
    let mut names: Vec<String> = Vec::new();
    for f in scenarios.iter_mut().flat_map(|s| &mut s.figures) {
        let Chart::Lines(lines) = &mut f.chart else { continue };
        for series in lines.panels.iter_mut().flat_map(|p| &mut p.series) {
            series.colour = index_or_push(&mut names, |n| *n == series.name, || series.name.clone());
        }
    }
}

/// Panels (by `panel_of`, in first-seen order) of series (by `series_of`) of the cells'
/// values that exist, each series sorted by x.
fn panels(
    cells: &[&CellSummary],
    panel_of: impl Fn(&CellSummary) -> String,
    series_of: impl Fn(&CellSummary) -> String,
    x_of: impl Fn(&CellSummary) -> f64,
    metric: Metric,
) -> Vec<Panel> {
    let mut panels: Vec<Panel> = Vec::new();
    for c in cells {
        let title = panel_of(c);
        let p = index_or_push(&mut panels, |p| p.title == title, || Panel { title: title.clone(), metric, series: Vec::new() });
        let estimate = metric.of(&c.metrics);
        let x = x_of(c);
        if !estimate.value.is_finite() || !x.is_finite() {
            continue;
        }
        let name = series_of(c);
        let series = &mut panels[p].series;
        let s = index_or_push(series, |s| s.name == name, || Series { name: name.clone(), colour: 0, points: Vec::new() });
        series[s].points.push(Point { x, estimate, cell: c.cell.index });
    }
    for p in &mut panels {
        for s in &mut p.series {
            s.points.sort_by(|a, b| a.x.total_cmp(&b.x));
        }
    }
    panels
}

/// The names, each once, in first-seen order.
fn distinct(names: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        index_or_push(&mut out, |o| *o == n, || n.clone());
    }
    out
}

/// Why a cell has no values to plot, if it has none.
fn missing(c: &CellSummary, varied: bool) -> Option<Missing> {
    let why = if !c.skip_reason.is_empty() {
        format!("skipped: {}", c.skip_reason)
    } else if c.n_trials == 0 {
        "no finished trials".to_string()
    } else if c.metrics.n_total == 0 {
        format!("no trial that counts ({})", c.statuses.text())
    } else {
        return None;
    };
    let mut cell = c.cell.key_text();
    if varied {
        cell = format!("{cell} ({})", c.cell.settings_text());
    }
    Some(Missing { cell, why })
}

/// The missing cells grouped by why, in first-seen order.
pub fn missing_by_reason(missing: &[Missing]) -> Vec<(&str, Vec<&str>)> {
    let mut out: Vec<(&str, Vec<&str>)> = Vec::new();
    for m in missing {
        let i = index_or_push(&mut out, |(why, _)| *why == m.why, || (m.why.as_str(), Vec::new()));
        out[i].1.push(&m.cell);
    }
    out
}
