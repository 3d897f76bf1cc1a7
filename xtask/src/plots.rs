//! Plots shared by the experiments (plotters, SVG and PNG, with the bundled DejaVu Sans).

use std::path::Path;
use std::sync::OnceLock;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;

static FONT: &[u8] = include_bytes!("../../crates/homology-cluster/assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

/// Class colours (then the plotters palette).
pub fn class_colour(c: usize) -> RGBColor {
    const C: [RGBColor; 4] = [
        RGBColor(255, 127, 14),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
    ];
    C.get(c).copied().unwrap_or_else(|| {
        let p = Palette99::pick(c).to_rgba();
        RGBColor(p.0, p.1, p.2)
    })
}

fn ensure_font() -> Result<()> {
    static OK: OnceLock<bool> = OnceLock::new();
    if *OK.get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok()) {
        Ok(())
    } else {
        Err(anyhow!("cannot register the bundled font"))
    }
}

/// One line of a panel.
pub struct Line {
    /// Points.
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub colour: RGBColor,
    /// Stroke width.
    pub width: u32,
    /// Legend label (first line of each label only).
    pub label: Option<String>,
}

/// A shaded band between `lower` and `upper` (same x).
pub struct Band {
    /// `(x, lower, upper)`.
    pub points: Vec<(f64, f64, f64)>,
    /// Colour (drawn translucent).
    pub colour: RGBColor,
}

/// One chart.
pub struct Panel {
    /// Caption.
    pub title: String,
    /// Axis labels.
    pub x_desc: String,
    /// Axis labels.
    pub y_desc: String,
    /// Lines.
    pub lines: Vec<Line>,
    /// Bands (drawn under the lines).
    pub bands: Vec<Band>,
    /// Log-log axes.
    pub log: bool,
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if log {
        (lo / 1.3, hi * 1.3)
    } else {
        let w = (hi - lo).max(1e-9) * 0.05;
        (lo - w, hi + w)
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("{e:?}");
    let xs = p
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|q| q.0))
        .chain(p.bands.iter().flat_map(|b| b.points.iter().map(|q| q.0)));
    let ys = p
        .lines
        .iter()
        .flat_map(|l| l.points.iter().map(|q| q.1))
        .chain(
            p.bands
                .iter()
                .flat_map(|b| b.points.iter().flat_map(|q| [q.1, q.2])),
        );
    let (x0, x1) = range(xs, p.log);
    let (y0, y1) = range(ys, p.log);
    let mut b = ChartBuilder::on(area);
    b.caption(&p.title, (FAMILY, 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            let tick = |v: &f64| if p.log { log_tick(*v) } else { format!("{v:?}") };
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(p.x_desc.as_str())
                .y_desc(p.y_desc.as_str())
                .label_style((FAMILY, 12))
                .x_label_formatter(&tick)
                .y_label_formatter(&tick);
            if p.log {
                // Log axes get a key at every 1..9 x 10^k: keep the labels at 1, 2 and 5 and drop the
                // light lines, which would otherwise fill the decades.
                mesh.light_line_style(TRANSPARENT);
            }
            mesh.draw().map_err(e)?;
            for band in &p.bands {
                let mut poly: Vec<(f64, f64)> = band.points.iter().map(|q| (q.0, q.2)).collect();
                poly.extend(band.points.iter().rev().map(|q| (q.0, q.1)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly,
                        band.colour.mix(0.2).filled(),
                    )))
                    .map_err(e)?;
            }
            let mut any_label = false;
            for l in &p.lines {
                let s = chart
                    .draw_series(LineSeries::new(
                        l.points.iter().copied(),
                        l.colour.stroke_width(l.width),
                    ))
                    .map_err(e)?;
                if let Some(label) = &l.label {
                    let c = l.colour;
                    any_label = true;
                    s.label(label.as_str()).legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], c.stroke_width(3))
                    });
                }
            }
            if any_label {
                chart
                    .configure_series_labels()
                    .label_font((FAMILY, 12))
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(e)?;
            }
        }};
    }
    if p.log {
        body!(
            b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
                .map_err(e)?
        );
    } else {
        body!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(e)?);
    }
    Ok(())
}

/// A log-axis tick label: only at 1, 2 and 5 times a power of ten (empty elsewhere).
fn log_tick(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let exp = v.log10().floor();
    let mantissa = v / 10f64.powf(exp);
    let nearest = mantissa.round();
    if (mantissa - nearest).abs() > 1e-6 * mantissa || ![1.0, 2.0, 5.0].contains(&nearest) {
        return String::new();
    }
    let value = nearest * 10f64.powf(exp);
    if (1e-3..1e5).contains(&value) {
        // Up to 3 decimals, without trailing zeros.
        let text = format!("{value:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{value:e}")
    }
}

fn draw_grid<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel],
    cols: usize,
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| format!("{e:?}"))?;
    let rows = panels.len().div_ceil(cols.max(1));
    let areas = root.split_evenly((rows, cols));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| format!("{e:?}"))
}

/// Draws `panels` in a grid of `cols` columns to `stem.svg` and `stem.png`, each panel `cell` pixels.
pub fn grid(stem: &Path, panels: &[Panel], cols: usize, cell: (u32, u32)) -> Result<()> {
    ensure_font()?;
    let rows = panels.len().div_ceil(cols.max(1)) as u32;
    let size = (cell.0 * cols as u32, cell.1 * rows);
    let svg = stem.with_extension("svg");
    draw_grid(
        SVGBackend::new(&svg, size).into_drawing_area(),
        panels,
        cols,
    )
    .map_err(|e| anyhow!("{}: {e}", svg.display()))?;
    let png = stem.with_extension("png");
    draw_grid(
        BitMapBackend::new(&png, size).into_drawing_area(),
        panels,
        cols,
    )
    .map_err(|e| anyhow!("{}: {e}", png.display()))?;
    Ok(())
}
