//! Plots: persistence diagram (birth vs lifetime), barcode, and trajectories coloured by cluster.
//!
//! The format follows the file extension: `.svg` (always available) or `.png`. Text is laid out and (for PNG)
//! rasterised with DejaVu Sans, bundled in `assets/` (Bitstream Vera licence, see
//! `assets/DejaVuSans-LICENSE.txt`) and registered with plotters once per process, so no system font is needed.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use traj_distance::Trajectories;

use crate::error::HomologyClusterError;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";
const SIZE: (u32, u32) = (900, 650);
const H0_COLOUR: RGBColor = RGBColor(31, 119, 180);
const H1_COLOUR: RGBColor = RGBColor(255, 127, 14);

fn ensure_font() -> Result<(), String> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the bundled font could not be registered".into())
    }
}

/// Draws with an SVG or PNG backend depending on the extension of `path`.
fn render(
    path: &Path,
    svg: impl Fn(DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
    png: impl Fn(DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), HomologyClusterError> {
    let err = |reason: String| HomologyClusterError::Plot {
        path: path.display().to_string(),
        reason,
    };
    ensure_font().map_err(err)?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => svg(SVGBackend::new(path, SIZE).into_drawing_area()).map_err(err),
        Some("png") => png(BitMapBackend::new(path, SIZE).into_drawing_area()).map_err(err),
        other => Err(err(format!(
            "unsupported extension {other:?}; use .svg or .png"
        ))),
    }
}

fn s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Finite upper end for axes: the largest finite value (at least `floor`), padded by 5 %.
fn axis_top(values: impl Iterator<Item = f64>, floor: f64) -> f64 {
    let m = values.filter(|v| v.is_finite()).fold(floor, f64::max);
    if m > 0.0 { m * 1.05 } else { 1.0 }
}

/// Persistence diagram: birth (x) against lifetime (y), H0 and H1 in two colours, essential bars drawn at the
/// top as triangles, and the half-life rule's cut (`cut_lifetime`) as a horizontal line.
///
/// ```no_run
/// homology_cluster::plot_persistence_diagram(
///     std::path::Path::new("diagram.svg"), &[(0.0, 0.2)], &[(0.1, 0.9)], Some(0.45), "toy",
/// ).unwrap();
/// ```
pub fn plot_persistence_diagram(
    path: &Path,
    h0: &[(f64, f64)],
    h1: &[(f64, f64)],
    cut_lifetime: Option<f64>,
    title: &str,
) -> Result<(), HomologyClusterError> {
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, Shift>,
        h0: &[(f64, f64)],
        h1: &[(f64, f64)],
        cut: Option<f64>,
        title: &str,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(s)?;
        let all = h0.iter().chain(h1);
        // Births of finite and essential bars; lifetimes of finite bars and the cut line.
        let x_top = axis_top(all.clone().map(|b| b.0), 0.0);
        let y_top = axis_top(all.clone().map(|b| b.1 - b.0).chain(cut), 0.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.02 * x_top..x_top, 0.0..y_top * 1.08)
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("birth")
            .y_desc("lifetime (death - birth)")
            .label_style((FAMILY, 14))
            .draw()
            .map_err(s)?;
        for (bars, colour, name) in [(h0, H0_COLOUR, "H0"), (h1, H1_COLOUR, "H1")] {
            let finite: Vec<(f64, f64)> = bars
                .iter()
                .filter(|b| b.1.is_finite())
                .map(|b| (b.0, b.1 - b.0))
                .collect();
            chart
                .draw_series(finite.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(s)?
                .label(name)
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
            let essential: Vec<(f64, f64)> = bars
                .iter()
                .filter(|b| !b.1.is_finite())
                .map(|b| (b.0, y_top * 1.04))
                .collect();
            if !essential.is_empty() {
                chart
                    .draw_series(
                        essential
                            .iter()
                            .map(|&p| TriangleMarker::new(p, 6, colour.filled())),
                    )
                    .map_err(s)?
                    .label(format!("{name} essential (top)"))
                    .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, colour.filled()));
            }
        }
        if let Some(c) = cut {
            chart
                .draw_series(LineSeries::new(
                    [(-0.02 * x_top, c), (x_top, c)],
                    RED.stroke_width(2),
                ))
                .map_err(s)?
                .label(format!("half-life cut (lifetime {c:.3})"))
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(s)?;
        root.present().map_err(s)
    }
    render(
        path,
        |root| draw(root, h0, h1, cut_lifetime, title),
        |root| draw(root, h0, h1, cut_lifetime, title),
    )
}

/// Barcode: one horizontal bar per interval (H0 below, H1 above, each sorted by birth); essential bars run to
/// the right edge.
pub fn plot_barcode(
    path: &Path,
    h0: &[(f64, f64)],
    h1: &[(f64, f64)],
    title: &str,
) -> Result<(), HomologyClusterError> {
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, Shift>,
        h0: &[(f64, f64)],
        h1: &[(f64, f64)],
        title: &str,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(s)?;
        let x_top = axis_top(h0.iter().chain(h1).flat_map(|b| [b.0, b.1]), 0.0);
        let sorted = |bars: &[(f64, f64)]| {
            let mut v = bars.to_vec();
            v.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            v
        };
        let (h0, h1) = (sorted(h0), sorted(h1));
        let n = (h0.len() + h1.len()).max(1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..x_top, 0.0..(n as f64 + 1.0))
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("filtration value")
            .y_desc("bar")
            .disable_y_mesh()
            .label_style((FAMILY, 14))
            .draw()
            .map_err(s)?;
        let mut row = 0.5;
        for (bars, colour, name) in [(&h0, H0_COLOUR, "H0"), (&h1, H1_COLOUR, "H1")] {
            let mut segs = Vec::with_capacity(bars.len());
            for b in bars.iter() {
                row += 1.0;
                let end = if b.1.is_finite() { b.1 } else { x_top };
                segs.push(PathElement::new(
                    [(b.0, row), (end, row)],
                    colour.stroke_width(3),
                ));
            }
            chart
                .draw_series(segs)
                .map_err(s)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3))
                });
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(s)?;
        root.present().map_err(s)
    }
    render(
        path,
        |root| draw(root, h0, h1, title),
        |root| draw(root, h0, h1, title),
    )
}

/// Trajectories projected on dimensions `(dim_a, dim_b)`, each coloured by its cluster label.
pub fn plot_trajectories(
    path: &Path,
    t: &Trajectories<'_>,
    labels: &[usize],
    dims: (usize, usize),
    title: &str,
) -> Result<(), HomologyClusterError> {
    let m = t.n_dims();
    if dims.0 >= m || dims.1 >= m {
        return Err(HomologyClusterError::InvalidOption {
            name: "dims",
            reason: format!("projection dims {dims:?} out of range for {m} dimensions"),
        });
    }
    if labels.len() != t.n_trajectories() {
        return Err(HomologyClusterError::InvalidOption {
            name: "labels",
            reason: format!(
                "{} labels for {} trajectories",
                labels.len(),
                t.n_trajectories()
            ),
        });
    }
    fn draw<DB: DrawingBackend>(
        root: DrawingArea<DB, Shift>,
        t: &Trajectories<'_>,
        labels: &[usize],
        (a, b): (usize, usize),
        title: &str,
    ) -> Result<(), String> {
        root.fill(&WHITE).map_err(s)?;
        let (mut xlo, mut xhi, mut ylo, mut yhi) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for i in 0..t.n_trajectories() {
            for k in 0..t.n_knots() {
                let p = t.knot(i, k);
                xlo = xlo.min(p[a]);
                xhi = xhi.max(p[a]);
                ylo = ylo.min(p[b]);
                yhi = yhi.max(p[b]);
            }
        }
        let pad = |lo: f64, hi: f64| {
            let w = (hi - lo).max(1e-9) * 0.05;
            (lo - w)..(hi + w)
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FAMILY, 22))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(pad(xlo, xhi), pad(ylo, yhi))
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc(format!("dim {a}"))
            .y_desc(format!("dim {b}"))
            .label_style((FAMILY, 14))
            .draw()
            .map_err(s)?;
        let n_clusters = labels.iter().copied().max().map_or(0, |x| x + 1);
        for c in 0..n_clusters {
            let colour = Palette99::pick(c).to_rgba();
            let mut first = true;
            for (i, _) in labels.iter().enumerate().filter(|(_, l)| **l == c) {
                let pts: Vec<(f64, f64)> = (0..t.n_knots())
                    .map(|k| {
                        let p = t.knot(i, k);
                        (p[a], p[b])
                    })
                    .collect();
                let series = chart
                    .draw_series(LineSeries::new(pts, colour.stroke_width(1)))
                    .map_err(s)?;
                if first {
                    series.label(format!("cluster {c}")).legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3))
                    });
                    first = false;
                }
            }
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(s)?;
        root.present().map_err(s)
    }
    render(
        path,
        |root| draw(root, t, labels, dims, title),
        |root| draw(root, t, labels, dims, title),
    )
}

/// Registers the bundled DejaVu Sans as plotters' `sans-serif` font, so that other plots drawn with plotters
/// in the same process (SVG text layout and PNG text both need a font) find it. Idempotent.
///
/// # Errors
/// [`HomologyClusterError::Plot`] if the font cannot be registered.
pub fn register_plot_font() -> Result<(), HomologyClusterError> {
    ensure_font().map_err(|reason| HomologyClusterError::Plot {
        path: String::new(),
        reason,
    })
}
