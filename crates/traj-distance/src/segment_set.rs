//! Segments prepared for fast distance evaluation (start point, direction, squared length), with a
//! compile-time-dimension variant for small `M`. Both give bitwise-identical distances.

use crate::segment_distance::{dot, inv_len2, seg_dist2_dir, seg_dist2_dir_n};
use crate::trajectories::Polylines;

/// A set of segments that can return the squared distance between two of them.
///
/// Orientation convention: callers always pass the segment with the larger global index first, so every
/// distance between two given segments is computed the same way everywhere.
pub(crate) trait SegmentStore: Sync {
    /// Squared closest distance of segments `i` and `j`.
    fn d2(&self, i: usize, j: usize) -> f64;
    /// Squared distance between the axis-aligned bounding boxes of segments `i` and `j`: a lower bound of
    /// `d2(i, j)` up to rounding (see [`SegmentStore::lb_slack`]).
    fn lb2(&self, i: usize, j: usize) -> f64;
    /// A safe rounding margin for the box bound: if `lb2(i, j) > x * (1 + 1e-6) + lb_slack()` then the computed
    /// `d2(i, j) >= x`. It is `1e6 * eta^2 (1 + 1e-6)` with `eta = 1e-10 (sqrt(M) max|coordinate| + diagonal)`,
    /// orders of magnitude above the rounding error of either computation.
    fn lb_slack(&self) -> f64;
}

/// Relative part of the box-bound margin.
pub(crate) const LB_REL: f64 = 1e-6;

fn slack_for(p: &Polylines) -> f64 {
    let max_abs = (0..p.n_polylines())
        .flat_map(|i| p.knots(i).iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let eta = 1e-10 * ((p.n_dims() as f64).sqrt() * max_abs + p.scale());
    eta * eta * (1.0 + 1.0 / LB_REL)
}

#[inline(always)]
fn gap2(lo_i: f64, hi_i: f64, lo_j: f64, hi_j: f64) -> f64 {
    let g = (lo_i - hi_j).max(lo_j - hi_i).max(0.0);
    g * g
}

/// Any dimension.
pub(crate) struct DynSegments {
    m: usize,
    /// Per segment: `p0` then `d`, `2 m` values.
    pd: Vec<f64>,
    /// Reciprocal squared lengths (0 for points).
    a: Vec<f64>,
    /// Per segment: box `lo` then `hi`, `2 m` values.
    bx: Vec<f64>,
    slack: f64,
}

impl DynSegments {
    pub fn new(p: &Polylines) -> Self {
        let m = p.n_dims();
        let mut pd = Vec::with_capacity(p.total_segments() * 2 * m);
        let mut a = Vec::with_capacity(p.total_segments());
        let mut bx = Vec::with_capacity(p.total_segments() * 2 * m);
        for i in 0..p.n_polylines() {
            let knots = p.knots(i);
            for w in knots.chunks_exact(m).collect::<Vec<_>>().windows(2) {
                pd.extend_from_slice(w[0]);
                let start = pd.len();
                pd.extend(w[1].iter().zip(w[0]).map(|(x, y)| x - y));
                a.push(inv_len2(dot(&pd[start..], &pd[start..])));
                bx.extend(w[0].iter().zip(w[1]).map(|(x, y)| x.min(*y)));
                bx.extend(w[0].iter().zip(w[1]).map(|(x, y)| x.max(*y)));
            }
        }
        Self {
            m,
            pd,
            a,
            bx,
            slack: slack_for(p),
        }
    }
}

impl SegmentStore for DynSegments {
    #[inline(always)]
    fn d2(&self, i: usize, j: usize) -> f64 {
        let m = self.m;
        let (pi, di) = self.pd[2 * m * i..2 * m * (i + 1)].split_at(m);
        let (pj, dj) = self.pd[2 * m * j..2 * m * (j + 1)].split_at(m);
        seg_dist2_dir(pi, di, self.a[i], pj, dj, self.a[j])
    }

    #[inline(always)]
    fn lb2(&self, i: usize, j: usize) -> f64 {
        let m = self.m;
        let (lo_i, hi_i) = self.bx[2 * m * i..2 * m * (i + 1)].split_at(m);
        let (lo_j, hi_j) = self.bx[2 * m * j..2 * m * (j + 1)].split_at(m);
        let mut s = 0.0;
        for k in 0..m {
            s += gap2(lo_i[k], hi_i[k], lo_j[k], hi_j[k]);
        }
        s
    }

    fn lb_slack(&self) -> f64 {
        self.slack
    }
}

/// Fixed dimension `M`.
pub(crate) struct FixedSegments<const M: usize> {
    p: Vec<[f64; M]>,
    d: Vec<[f64; M]>,
    /// Reciprocal squared lengths (0 for points).
    a: Vec<f64>,
    lo: Vec<[f64; M]>,
    hi: Vec<[f64; M]>,
    slack: f64,
}

impl<const M: usize> FixedSegments<M> {
    /// `p.n_dims()` must equal `M`.
    pub fn new(p: &Polylines) -> Self {
        debug_assert_eq!(p.n_dims(), M);
        let mut ps = Vec::with_capacity(p.total_segments());
        let mut ds = Vec::with_capacity(p.total_segments());
        let mut a = Vec::with_capacity(p.total_segments());
        let mut los = Vec::with_capacity(p.total_segments());
        let mut his = Vec::with_capacity(p.total_segments());
        for i in 0..p.n_polylines() {
            let knots = p.knots(i);
            let n = knots.len() / M;
            for k in 0..n - 1 {
                let mut p0 = [0.0; M];
                let mut d = [0.0; M];
                let mut lo = [0.0; M];
                let mut hi = [0.0; M];
                for c in 0..M {
                    let (x, y) = (knots[k * M + c], knots[(k + 1) * M + c]);
                    p0[c] = x;
                    d[c] = y - x;
                    lo[c] = x.min(y);
                    hi[c] = x.max(y);
                }
                a.push(inv_len2(dot(&d, &d)));
                ps.push(p0);
                ds.push(d);
                los.push(lo);
                his.push(hi);
            }
        }
        Self {
            p: ps,
            d: ds,
            a,
            lo: los,
            hi: his,
            slack: slack_for(p),
        }
    }
}

impl<const M: usize> SegmentStore for FixedSegments<M> {
    #[inline(always)]
    fn d2(&self, i: usize, j: usize) -> f64 {
        seg_dist2_dir_n::<M>(
            &self.p[i], &self.d[i], self.a[i], &self.p[j], &self.d[j], self.a[j],
        )
    }

    #[inline(always)]
    fn lb2(&self, i: usize, j: usize) -> f64 {
        let (lo_i, hi_i, lo_j, hi_j) = (&self.lo[i], &self.hi[i], &self.lo[j], &self.hi[j]);
        let mut s = 0.0;
        for k in 0..M {
            s += gap2(lo_i[k], hi_i[k], lo_j[k], hi_j[k]);
        }
        s
    }

    fn lb_slack(&self) -> f64 {
        self.slack
    }
}

/// Calls `$body` with `$store` bound to the best segment store for `$p`'s dimension.
macro_rules! with_segment_store {
    ($p:expr, |$store:ident| $body:expr) => {{
        use $crate::segment_set::{DynSegments, FixedSegments};
        match $p.n_dims() {
            1 => {
                let $store = FixedSegments::<1>::new($p);
                $body
            }
            2 => {
                let $store = FixedSegments::<2>::new($p);
                $body
            }
            3 => {
                let $store = FixedSegments::<3>::new($p);
                $body
            }
            4 => {
                let $store = FixedSegments::<4>::new($p);
                $body
            }
            6 => {
                let $store = FixedSegments::<6>::new($p);
                $body
            }
            _ => {
                let $store = DynSegments::new($p);
                $body
            }
        }
    }};
}
pub(crate) use with_segment_store;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_and_dyn_agree_bitwise() {
        let coords: Vec<f64> = (0..30)
            .map(|k| ((k * 7919) % 113) as f64 / 17.0 - 3.0)
            .collect();
        let p = Polylines::new(coords, &[4, 6], 3).unwrap();
        let f = FixedSegments::<3>::new(&p);
        let d = DynSegments::new(&p);
        for i in 0..p.total_segments() {
            for j in 0..p.total_segments() {
                assert_eq!(f.d2(i, j).to_bits(), d.d2(i, j).to_bits());
            }
        }
    }
}
