//! Distance between a segment and a solid cylinder, exactly and in a few flops.
//!
//! In the cylinder's frame (axis `z`, radius `R`, half-height `h`) the segment is `p(t) = p0 + t d`,
//! `t in [0, 1]`. The distance `f(t)` from `p(t)` to the solid cylinder is a convex function of `t` (the
//! distance to a convex set along a line), continuously differentiable outside the cylinder, and piecewise
//! of three closed forms: beside the side (`|z| <= h`) `f = rho - R` with `rho = |p_xy|`, over a cap
//! (`rho <= R`) `f = |z| - h`, off a rim `f = sqrt((rho - R)^2 + (|z| - h)^2)`. Its minimiser is an end point
//! or the root of the monotone `f'(t)`, found by Newton's method safeguarded by bisection (quadratic
//! convergence, typically 2-4 steps to machine precision; each step is about 30 flops, two square roots and
//! three divisions).
//!
//! Two cases have a whole interval of minimisers: a segment parallel to the axis beside the side, and a
//! segment perpendicular to the axis over a cap (both happen at level attitude in the paper's maze, whose
//! capsules are aligned with the world axes). There the minimiser returned is the middle of the interval,
//! an exact and symmetric choice (the golden-section search this replaced ended near one end of it).

/// The closest points of a segment and a solid cylinder (cylinder frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Closest {
    /// Segment parameter of the closest point.
    pub t: f64,
    /// Distance (0 when the segment touches or enters the cylinder).
    pub distance: f64,
    /// The closest point on the segment.
    pub on_segment: [f64; 3],
    /// The closest point on the cylinder (its projection).
    pub on_cylinder: [f64; 3],
}

/// `f'` and `f''` at one point of the line, and which region the point is in.
#[derive(Debug, Clone, Copy)]
struct Eval {
    g: f64,
    gp: f64,
    region: Region,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Region {
    Inside,
    Cap,
    Side,
    Rim,
}

#[inline(always)]
fn at(p0: &[f64; 3], d: &[f64; 3], t: f64) -> [f64; 3] {
    [p0[0] + t * d[0], p0[1] + t * d[1], p0[2] + t * d[2]]
}

#[inline(always)]
fn eval(p: &[f64; 3], d: &[f64; 3], dxy2: f64, radius: f64, half_height: f64) -> Eval {
    let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
    let u = rho - radius;
    let sz = if p[2] >= 0.0 { 1.0 } else { -1.0 };
    let v = sz * p[2] - half_height;
    if u <= 0.0 {
        return if v <= 0.0 {
            Eval {
                g: 0.0,
                gp: 0.0,
                region: Region::Inside,
            }
        } else {
            Eval {
                g: sz * d[2],
                gp: 0.0,
                region: Region::Cap,
            }
        };
    }
    // rho > radius > 0 from here on.
    let inv_rho = 1.0 / rho;
    let rho_d = (p[0] * d[0] + p[1] * d[1]) * inv_rho;
    let rho_dd = (dxy2 - rho_d * rho_d) * inv_rho;
    if v <= 0.0 {
        return Eval {
            g: rho_d,
            gp: rho_dd,
            region: Region::Side,
        };
    }
    let f = (u * u + v * v).sqrt();
    let inv_f = 1.0 / f;
    let vz = sz * d[2];
    let g = (u * rho_d + v * vz) * inv_f;
    let gp = (rho_d * rho_d + u * rho_dd + vz * vz - g * g) * inv_f;
    Eval {
        g,
        gp,
        region: Region::Rim,
    }
}

/// The projection of `p` onto the cylinder and the distance to it.
#[inline(always)]
fn project(p: &[f64; 3], radius: f64, half_height: f64) -> ([f64; 3], f64) {
    let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
    let (qx, qy) = if rho > radius {
        let s = radius / rho;
        (p[0] * s, p[1] * s)
    } else {
        (p[0], p[1])
    };
    let q = [qx, qy, p[2].clamp(-half_height, half_height)];
    let e = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
    (q, (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt())
}

/// The closest points of the segment `p0 + t d`, `t in [0, 1]`, and the solid cylinder of `radius` and
/// `half_height` about the `z` axis (all in the cylinder's frame).
pub(crate) fn closest(p0: [f64; 3], d: [f64; 3], radius: f64, half_height: f64) -> Closest {
    let t = minimiser(&p0, &d, radius, half_height);
    let p = at(&p0, &d, t);
    let (q, distance) = project(&p, radius, half_height);
    Closest {
        t,
        distance,
        on_segment: p,
        on_cylinder: q,
    }
}

/// The smallest distance only (the same minimiser as [`closest`]).
pub(crate) fn distance(p0: [f64; 3], d: [f64; 3], radius: f64, half_height: f64) -> f64 {
    let t = minimiser(&p0, &d, radius, half_height);
    project(&at(&p0, &d, t), radius, half_height).1
}

fn minimiser(p0: &[f64; 3], d: &[f64; 3], radius: f64, half_height: f64) -> f64 {
    let dxy2 = d[0] * d[0] + d[1] * d[1];
    if dxy2 == 0.0 && d[2] == 0.0 {
        return 0.0;
    }
    if let Some(t) = flat_middle(p0, d, dxy2, radius, half_height) {
        return t;
    }
    // Start where the distance to the axis is smallest: if that point is beside the side it is the
    // minimiser (f = rho - R there, stationary or at an end with the right slope, and f is convex).
    let mut t = if dxy2 > 0.0 {
        (-(p0[0] * d[0] + p0[1] * d[1]) / dxy2).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let e = eval(&at(p0, d, t), d, dxy2, radius, half_height);
    if e.region == Region::Inside || e.g == 0.0 || (e.region == Region::Side && dxy2 > 0.0) {
        return t;
    }
    // Bracket the root of f' with the end point on the downhill side.
    let (mut lo, mut g_lo, mut hi, mut g_hi) = if e.g > 0.0 {
        if t == 0.0 {
            return 0.0;
        }
        let e0 = eval(p0, d, dxy2, radius, half_height);
        if e0.region == Region::Inside || e0.g >= 0.0 {
            return 0.0;
        }
        (0.0, e0.g, t, e.g)
    } else {
        if t == 1.0 {
            return 1.0;
        }
        let e1 = eval(&at(p0, d, 1.0), d, dxy2, radius, half_height);
        if e1.region == Region::Inside || e1.g <= 0.0 {
            return 1.0;
        }
        (t, e.g, 1.0, e1.g)
    };
    // Newton on f' from the current point; when its step leaves the bracket (or f'' vanishes), a
    // regula-falsi step on the bracket with the Illinois modification (the end point kept twice in a row
    // has its f' halved), which converges superlinearly where bisection would need fifty halvings.
    let mut e = e;
    let mut kept = 0i8;
    for _ in 0..100 {
        let newton = t - e.g / e.gp;
        // Converged: the Newton correction is at the rounding level of t.
        if e.gp > 0.0 && (newton - t).abs() <= 4.0 * f64::EPSILON {
            return newton.clamp(lo, hi);
        }
        let next = if e.gp > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            let s = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
            if s > lo && s < hi { s } else { 0.5 * (lo + hi) }
        };
        if (next - t).abs() <= 4.0 * f64::EPSILON || hi - lo <= 4.0 * f64::EPSILON {
            return next;
        }
        t = next;
        e = eval(&at(p0, d, t), d, dxy2, radius, half_height);
        if e.region == Region::Inside || e.g == 0.0 {
            return t;
        }
        if e.g < 0.0 {
            lo = t;
            g_lo = e.g;
            if kept == 1 {
                g_hi *= 0.5;
            }
            kept = 1;
        } else {
            hi = t;
            g_hi = e.g;
            if kept == -1 {
                g_lo *= 0.5;
            }
            kept = -1;
        }
    }
    t
}

/// The middle of the interval of minimisers in the two flat cases (exact zeros of the direction's
/// components, as level attitudes give), if this segment has one.
fn flat_middle(
    p0: &[f64; 3],
    d: &[f64; 3],
    dxy2: f64,
    radius: f64,
    half_height: f64,
) -> Option<f64> {
    let clamp01 = |a: f64, b: f64| {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        let (a, b) = (a.max(0.0), b.min(1.0));
        (a < b).then_some(0.5 * (a + b))
    };
    if dxy2 == 0.0 {
        // Parallel to the axis: flat beside the side, where |z| <= h.
        let rho = (p0[0] * p0[0] + p0[1] * p0[1]).sqrt();
        if rho > radius {
            return clamp01((-half_height - p0[2]) / d[2], (half_height - p0[2]) / d[2]);
        }
        return None;
    }
    if d[2] == 0.0 && p0[2].abs() > half_height {
        // Perpendicular to the axis beyond a cap: flat where rho(t) <= R, |p_xy + t d_xy|^2 <= R^2.
        let b = p0[0] * d[0] + p0[1] * d[1];
        let c = p0[0] * p0[0] + p0[1] * p0[1] - radius * radius;
        let disc = b * b - dxy2 * c;
        if disc > 0.0 {
            let s = disc.sqrt();
            return clamp01((-b - s) / dxy2, (-b + s) / dxy2);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_distances() {
        // Beside the side, crossing the axis direction: distance 2 - 1.
        let c = closest([2.0, -1.0, 0.0], [0.0, 2.0, 0.0], 1.0, 0.5);
        assert!((c.distance - 1.0).abs() < 1e-15 && (c.t - 0.5).abs() < 1e-15);
        // Above the cap, perpendicular: flat over the disc, the middle chosen.
        let c = closest([-3.0, 0.0, 2.0], [6.0, 0.0, 0.0], 1.0, 0.5);
        assert_eq!((c.distance, c.t), (1.5, 0.5));
        // Parallel to the axis beside the side: flat for |z| <= h.
        let c = closest([3.0, 0.0, -2.0], [0.0, 0.0, 2.0], 1.0, 0.5);
        assert_eq!((c.distance, c.t), (2.0, 0.875));
        // Off the rim: the end point (2, 0, 2) is nearest the rim point (1, 0, 0.5).
        let c = closest([2.0, 0.0, 2.0], [1.0, 0.0, 1.0], 1.0, 0.5);
        assert!((c.distance - (1.0f64 + 2.25).sqrt()).abs() < 1e-15 && c.t == 0.0);
        // Through the cylinder.
        assert_eq!(
            closest([0.0, 0.0, -2.0], [0.0, 0.0, 4.0], 1.0, 0.5).distance,
            0.0
        );
    }
}
