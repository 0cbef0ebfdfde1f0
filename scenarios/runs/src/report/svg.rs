//! Draws the report's figures (`figures`) as SVG with plotters. Marks are counted by the
//! tests: a line plot draws exactly one `<circle>` per point, a bar plot one filled `<rect>`
//! per non-zero layer of a bar (legends use squares, error bars lines).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figures::{Bars, Chart, Figure, Lines, XAxis};

/// Tableau 10: distinguishable, and still readable in grey print
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

pub fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

const FONT: &str = "sans-serif";
const PANEL: (u32, u32) = (380, 290);
const LEGEND_ROW: u32 = 20;
const TITLE: u32 = 30;
/// pixels per character of the legend's and labels' text, as plotters estimates text
/// without fonts (its sizes are in its own units: 15 draws at 12 px)
const CHAR_WIDTH: u32 = 7;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A drawing error as the message `render` gives.
fn failed(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The figure as an SVG document.
pub fn render(figure: &Figure) -> Result<String, String> {
    let mut svg = String::new();
    match &figure.chart {
        Chart::Lines(lines) => draw_lines(&mut svg, &figure.title, lines),
        Chart::Bars(bars) => draw_bars(&mut svg, &figure.title, bars),
    }
    .map_err(|e| format!("plot '{}': {e}", figure.name))?;
    Ok(svg)
}

/// The series of a line figure as its legend lists them: name and colour, in first-seen order.
fn legend_of(lines: &Lines) -> Vec<(&str, usize)> {
    let mut entries: Vec<(&str, usize)> = Vec::new();
    for s in lines.panels.iter().flat_map(|p| &p.series) {
        if !entries.iter().any(|(n, _)| *n == s.name) {
            entries.push((&s.name, s.colour));
        }
    }
    entries
}

fn legend_rows(entries: &[(&str, usize)], width: u32) -> u32 {
    let mut rows = 1;
    let mut x = 10;
    for (n, _) in entries {
        let w = 30 + CHAR_WIDTH * n.len() as u32;
        if x + w > width && x > 10 {
            rows += 1;
            x = 10;
        }
        x += w;
    }
    rows
}

/// Squares and names in rows across `area`.
fn draw_legend(area: &Area, entries: &[(&str, usize)]) -> Result<(), String> {
    let width = area.dim_in_pixel().0 as i32;
    let (mut x, mut y) = (10i32, 4i32);
    for &(n, i) in entries {
        let w = 30 + (CHAR_WIDTH as usize * n.len()) as i32;
        if x + w > width && x > 10 {
            x = 10;
            y += LEGEND_ROW as i32;
        }
        area.draw(&Rectangle::new([(x, y + 2), (x + 11, y + 13)], colour(i).filled())).map_err(failed)?;
        area.draw(&Text::new(n.to_string(), (x + 16, y + 1), (FONT, 15).into_font())).map_err(failed)?;
        x += w;
    }
    Ok(())
}

fn draw_lines(svg: &mut String, title: &str, lines: &Lines) -> Result<(), String> {
    let entries = legend_of(lines);
    let n = lines.panels.len().max(1) as u32;
    let cols = lines.columns.map_or(n.min(3), |c| c.max(1) as u32);
    let rows = n.div_ceil(cols);
    let width = cols * PANEL.0;
    let legend = legend_rows(&entries, width) * LEGEND_ROW + 6;
    let height = TITLE + legend + rows * PANEL.1;
    let root = SVGBackend::with_string(svg, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(failed)?;
    let body = root.titled(title, (FONT, 20)).map_err(failed)?;
    let (legend_area, grid) = body.split_vertically(legend);
    draw_legend(&legend_area, &entries)?;
    let cells = grid.split_evenly((rows as usize, cols as usize));
    for (panel, area) in lines.panels.iter().zip(&cells) {
        let points = || panel.series.iter().flat_map(|s| &s.points);
        let (x0, x1) = match &lines.x_axis {
            XAxis::Names(names) => (-0.5, names.len().max(1) as f64 - 0.5),
            XAxis::Numbers { integers } => {
                let (lo, hi) = points().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.x), hi.max(p.x)));
                match (lo.is_finite(), *integers) {
                    (false, _) => (0.0, 1.0),
                    (true, true) => (lo - 0.5, hi + 0.5),
                    (true, false) => {
                        let pad = if hi > lo { 0.08 * (hi - lo) } else { 0.5 * lo.abs().max(1.0) };
                        (lo - pad, hi + pad)
                    }
                }
            }
        };
        let top = points().flat_map(|p| [p.estimate.value, p.estimate.hi]).chain(lines.reference).filter(|v| v.is_finite()).fold(0.0f64, f64::max);
        let y1 = if lines.unit_range {
            1.05
        } else if top > 0.0 {
            1.1 * top
        } else {
            1.0
        };
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, (FONT, 16))
            .margin(10)
            .x_label_area_size(34)
            .y_label_area_size(46)
            .build_cartesian_2d(x0..x1, 0.0..y1)
            .map_err(failed)?;
        let integer_labels = matches!(lines.x_axis, XAxis::Names(_) | XAxis::Numbers { integers: true });
        let span = (x1 - x0).round().max(1.0) as usize;
        let x_names = match &lines.x_axis {
            XAxis::Names(names) => names.clone(),
            XAxis::Numbers { .. } => Vec::new(),
        };
        let x_text = |x: &f64| -> String {
            if !integer_labels {
                return trimmed(*x);
            }
            if (x - x.round()).abs() > 1e-6 {
                return String::new();
            }
            match x_names.is_empty() {
                true => format!("{}", x.round()),
                false => x_names.get(x.round() as usize).cloned().unwrap_or_default(),
            }
        };
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&lines.x_label)
            .y_desc(panel.metric.axis_label())
            .x_label_formatter(&x_text)
            .y_label_formatter(&|y| trimmed(*y))
            .label_style((FONT, 14))
            .max_light_lines(1)
            .light_line_style(RGBColor(240, 240, 240));
        if integer_labels {
            // half steps, whose labels are blank, so that every whole step has one; no
            // vertical lines, which would fall on the half steps too
            mesh.x_labels(2 * span + 1).disable_x_mesh();
        }
        mesh.draw().map_err(failed)?;
        if let Some(level) = lines.reference {
            chart.draw_series(LineSeries::new([(x0, level), (x1, level)], RGBColor(120, 120, 120).stroke_width(1))).map_err(failed)?;
        }
        // series side by side around a shared x, so that equal values stay visible
        let dodge = |i: usize| if panel.series.len() > 1 { (i as f64 - (panel.series.len() - 1) as f64 / 2.0) * 0.012 * (x1 - x0) } else { 0.0 };
        for (i, s) in panel.series.iter().enumerate() {
            let c = colour(s.colour);
            let dx = dodge(i);
            chart.draw_series(LineSeries::new(s.points.iter().map(|p| (p.x + dx, p.estimate.value)), c.stroke_width(2))).map_err(failed)?;
            let cap = 0.06 * (x1 - x0) / 4.0;
            for p in s.points.iter().filter(|p| p.estimate.lo.is_finite() && p.estimate.hi.is_finite()) {
                let (x, lo, hi) = (p.x + dx, p.estimate.lo, p.estimate.hi);
                let path = |a: (f64, f64), b: (f64, f64)| PathElement::new(vec![a, b], c.stroke_width(1));
                chart.draw_series([path((x, lo), (x, hi)), path((x - cap, lo), (x + cap, lo)), path((x - cap, hi), (x + cap, hi))]).map_err(failed)?;
            }
            chart.draw_series(s.points.iter().map(|p| Circle::new((p.x + dx, p.estimate.value), 4, c.filled()))).map_err(failed)?;
        }
    }
    root.present().map_err(failed)
}

fn draw_bars(svg: &mut String, title: &str, bars: &Bars) -> Result<(), String> {
    const WIDTH: u32 = 1000;
    const ROW: u32 = 22;
    let label_width = bars.bars.iter().map(|b| b.label.len() as u32).max().unwrap_or(0) * CHAR_WIDTH + 20;
    let layers: Vec<(&str, usize)> = bars.layers.iter().zip(&bars.colours).map(|(l, c)| (*l, *c)).collect();
    let legend = legend_rows(&layers, WIDTH) * LEGEND_ROW + 6;
    let height = TITLE + legend + ROW * bars.bars.len() as u32 + 70;
    let root = SVGBackend::with_string(svg, (WIDTH, height)).into_drawing_area();
    root.fill(&WHITE).map_err(failed)?;
    let body = root.titled(title, (FONT, 20)).map_err(failed)?;
    let (legend_area, plot) = body.split_vertically(legend);
    draw_legend(&legend_area, &layers)?;
    let n = bars.bars.len();
    let longest = bars.bars.iter().map(|b| b.values.iter().sum::<f64>()).fold(0.0f64, f64::max);
    let x1 = if longest > 0.0 { 1.05 * longest } else { 1.0 };
    let mut chart = ChartBuilder::on(&plot)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(label_width.min(WIDTH / 2))
        .build_cartesian_2d(0.0..x1, -0.5..n as f64 - 0.5)
        .map_err(failed)?;
    // the first bar at the top
    let row_of = |i: usize| (n - 1 - i) as f64;
    let label = |y: &f64| -> String {
        if (y - y.round()).abs() > 1e-6 || y.round() < 0.0 {
            return String::new();
        }
        let i = n as i64 - 1 - y.round() as i64;
        usize::try_from(i).ok().and_then(|i| bars.bars.get(i)).map(|b| b.label.clone()).unwrap_or_default()
    };
    chart
        .configure_mesh()
        .disable_y_mesh()
        .x_desc(&bars.x_label)
        .y_labels(2 * n + 1)
        .y_label_formatter(&label)
        .x_label_formatter(&|x| trimmed(*x))
        .label_style((FONT, 14))
        .max_light_lines(1)
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(failed)?;
    for (i, bar) in bars.bars.iter().enumerate() {
        let y = row_of(i);
        let mut start = 0.0;
        for (layer, v) in bar.values.iter().enumerate().filter(|(_, v)| **v > 0.0) {
            chart.draw_series([Rectangle::new([(start, y - 0.35), (start + v, y + 0.35)], colour(bars.colours[layer]).filled())]).map_err(failed)?;
            start += v;
        }
    }
    root.present().map_err(failed)
}

/// `0.5`, `12`, `0.125`: at most three decimals, no trailing zeros.
fn trimmed(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}
