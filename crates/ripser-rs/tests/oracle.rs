//! The stand-in against Ripser's own output (copies of the shared oracle cases), dimensions 0 and 1.

use ripser_rs::{RipsOptions, rips_lower_f32};

fn parse_expected(text: &str) -> Vec<Vec<(f64, f64)>> {
    let mut dims: Vec<Vec<(f64, f64)>> = Vec::new();
    for line in text.lines() {
        if line.starts_with("persistence intervals in dim") {
            dims.push(Vec::new());
        } else if let Some(rest) = line.trim().strip_prefix('[') {
            let rest = rest.trim_end_matches(')');
            let mut it = rest.split(',');
            let b: f64 = it.next().unwrap().trim().parse().unwrap();
            let d = it.next().unwrap().trim();
            let d = if d.is_empty() {
                f64::INFINITY
            } else {
                d.parse().unwrap()
            };
            dims.last_mut().unwrap().push((b, d));
        }
    }
    dims
}

fn lower_from_file(text: &str) -> (usize, Vec<f32>) {
    // All values in order (as Ripser's reader takes them); n from the count n (n - 1) / 2.
    let lower: Vec<f32> = text
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    let n = (1..)
        .find(|&n: &usize| n * (n - 1) / 2 >= lower.len())
        .unwrap();
    assert_eq!(n * (n - 1) / 2, lower.len());
    (n, lower)
}

fn lower_from_points(text: &str) -> (usize, Vec<f32>) {
    let pts: Vec<Vec<f32>> = text
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|s| s.trim().parse().unwrap()).collect())
        .collect();
    let mut lower = Vec::new();
    for i in 1..pts.len() {
        for j in 0..i {
            let s: f32 = pts[i]
                .iter()
                .zip(&pts[j])
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            lower.push(s.sqrt());
        }
    }
    (pts.len(), lower)
}

fn close(a: f64, b: f64) -> bool {
    (a.is_infinite() && b.is_infinite()) || (a - b).abs() <= 1e-5 * (1.0 + b.abs())
}

fn check(n: usize, lower: &[f32], expected: &str) {
    let exp = parse_expected(expected);
    let bars = rips_lower_f32(n, lower, &RipsOptions::new().max_dim(1)).unwrap();
    for (dim, want) in exp.iter().enumerate().take(2) {
        let mut got: Vec<(f64, f64)> = bars
            .intervals(dim)
            .iter()
            .map(|i| (i.birth, i.death))
            .collect();
        let mut want = want.clone();
        let key = |x: &(f64, f64)| (x.0, x.1);
        got.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        want.sort_by(|a, b| key(a).partial_cmp(&key(b)).unwrap());
        assert_eq!(got.len(), want.len(), "dim {dim}: {got:?} vs {want:?}");
        for (g, w) in got.iter().zip(&want) {
            assert!(
                close(g.0, w.0) && close(g.1, w.1),
                "dim {dim}: {g:?} vs {w:?}"
            );
        }
    }
}

#[test]
fn figure8() {
    let (n, lower) = lower_from_points(include_str!("data/pc_figure8_20.point_cloud"));
    check(n, &lower, include_str!("data/pc_figure8_20.expected.txt"));
}

#[test]
fn integer_ties() {
    let (n, lower) = lower_from_file(include_str!("data/dm_int_ties_50.lower_distance_matrix"));
    check(n, &lower, include_str!("data/dm_int_ties_50.expected.txt"));
}

#[test]
fn duplicates() {
    let (n, lower) = lower_from_file(include_str!("data/dm_duplicates_90.lower_distance_matrix"));
    check(
        n,
        &lower,
        include_str!("data/dm_duplicates_90.expected.txt"),
    );
}

#[test]
fn trajectory_segments() {
    let (n, lower) = lower_from_file(include_str!("data/traj_210.lower_distance_matrix"));
    assert_eq!(n, 210);
    check(n, &lower, include_str!("data/traj_210.expected.txt"));
}
