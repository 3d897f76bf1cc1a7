//! Ripser 1.2's standard output, reproduced verbatim from a parsed input (used by the `ripser-rs`
//! binary; returned as a string, never printed by the library). Only with the `cli` feature.

use crate::barcodes::Barcodes;
use crate::error::RipserError;
use crate::input::ParsedInput;
use crate::options::RipsOptions;
use crate::rips::{enclosing_radius, rips_lower_f32, rips_sparse_f32};
use crate::ripser_printf::format_g6;
use std::fmt::Write;

/// Command-line settings: the computation's options and the printout's ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSettings {
    /// `--dim` ([`RipsOptions::max_dim`]: Ripser clamps it to `n - 2`), `--threshold` (a value
    /// of `f32`, as Ripser reads it), `--modulus`, `--threads`, `--collapse`, the memory cap and
    /// the dense storage.
    pub options: RipsOptions,
    /// `--ratio`: only intervals of dimension >= 1 with `death > birth * ratio` are printed.
    pub ratio: f32,
}

impl Default for ReportSettings {
    fn default() -> Self {
        Self {
            options: RipsOptions::new(),
            ratio: 1.0,
        }
    }
}

/// Euclidean distances computed in `f32` exactly like Ripser (float squares summed in order).
pub fn point_cloud_lower_f32(n: usize, dim: usize, coords: &[f32]) -> Vec<f32> {
    let mut lower = Vec::with_capacity(n * n.saturating_sub(1) / 2);
    for i in 0..n {
        for j in 0..i {
            let mut s = 0.0f32;
            for k in 0..dim {
                let d = coords[i * dim + k] - coords[j * dim + k];
                s += d * d;
            }
            lower.push(s.sqrt());
        }
    }
    lower
}

/// Computes the barcodes of `input` and returns Ripser's exact standard output with them.
pub fn ripser_report(
    input: &ParsedInput,
    s: &ReportSettings,
) -> Result<(String, Barcodes), RipserError> {
    let mut out = String::new();
    let dim = s.options.max_dim;
    let threshold = s.options.threshold;
    let opts = s.options.clone();
    let n;
    let bars = match input {
        ParsedInput::Sparse { n: nn, edges } => {
            n = *nn;
            let pairs = (n as u128) * (n as u128).saturating_sub(1) / 2;
            let _ = writeln!(
                out,
                "sparse distance matrix with {n} points and {}/{pairs} entries",
                edges.len()
            );
            rips_sparse_f32(n, edges, &opts.max_dim(clamp_dim(dim, n)))?
        }
        ParsedInput::Points {
            n: nn,
            dim: ambient,
            coords,
        } if threshold.is_some() => {
            n = *nn;
            let _ = writeln!(out, "point cloud with {n} points in dimension {ambient}");
            let lower = point_cloud_lower_f32(n, *ambient, coords);
            rips_lower_f32(n, &lower, &opts.max_dim(clamp_dim(dim, n)))?
        }
        _ => {
            let (nn, computed): (usize, Option<Vec<f32>>) = match input {
                ParsedInput::Points { n, dim, coords } => {
                    let _ = writeln!(out, "point cloud with {n} points in dimension {dim}");
                    (*n, Some(point_cloud_lower_f32(*n, *dim, coords)))
                }
                ParsedInput::Lower { n, .. } => (*n, None),
                ParsedInput::Sparse { n, .. } => (*n, None),
            };
            let lower: &[f32] = match (&computed, input) {
                (Some(v), _) => v,
                (None, ParsedInput::Lower { values, .. }) => values,
                _ => &[],
            };
            n = nn;
            let mut min = f32::INFINITY;
            let mut max_finite = f32::NEG_INFINITY;
            for &d in lower {
                min = min.min(d);
                if d != f32::INFINITY {
                    max_finite = max_finite.max(d);
                }
            }
            let _ = writeln!(
                out,
                "value range: [{},{}]",
                format_g6(f64::from(min)),
                format_g6(f64::from(max_finite))
            );
            match threshold {
                None => {
                    let r = enclosing_radius(n, lower);
                    let _ = writeln!(
                        out,
                        "distance matrix with {n} points, using threshold at enclosing radius {}",
                        format_g6(r)
                    );
                    rips_lower_f32(n, lower, &opts.threshold(r).max_dim(clamp_dim(dim, n)))?
                }
                Some(t) => {
                    // `t` is an `f32` value (the CLI's): comparing in `f64` is comparing in `f32`.
                    let num_edges = lower.iter().filter(|&&d| f64::from(d) <= t).count();
                    // Ripser prints (n * n - 1) / 2 here (sic).
                    let shown = ((n as u128) * (n as u128)).saturating_sub(1) / 2;
                    let _ = writeln!(
                        out,
                        "sparse distance matrix with {n} points and {num_edges}/{shown} entries"
                    );
                    rips_lower_f32(n, lower, &opts.max_dim(clamp_dim(dim, n)))?
                }
            }
        }
    };
    let shown_dims = clamp_dim(dim, n);
    for d in 0..=shown_dims {
        let _ = writeln!(out, "persistence intervals in dim {d}:");
        for iv in bars.intervals(d) {
            if iv.is_essential() {
                let _ = writeln!(out, " [{}, )", format_g6(iv.birth));
            } else if d == 0 || (iv.death as f32) > (iv.birth as f32) * s.ratio {
                let _ = writeln!(out, " [{},{})", format_g6(iv.birth), format_g6(iv.death));
            }
        }
    }
    Ok((out, bars))
}

fn clamp_dim(dim: usize, n: usize) -> usize {
    if n >= 2 { dim.min(n - 2) } else { 0 }
}
