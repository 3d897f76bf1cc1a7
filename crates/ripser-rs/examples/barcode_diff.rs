//! Compares two barcodes as multisets of intervals per dimension, up to printing precision
//! (used by `benches/side_by_side.sh` to check peers against each other):
//! `cargo run --release -p ripser-rs --example barcode_diff -- A.txt B.txt [MAX_DIM]`.
//!
//! Both files are in Ripser's output format (`persistence intervals in dim k:` followed by
//! ` [b,d)` or ` [b, )` lines; other lines are ignored) or have one interval per line as
//! `dim birth death` (`death` = `inf` for essential classes). Two values agree when they differ
//! by at most `1e-5` relative (Ripser prints 6 significant digits; peers compute in `f64` or
//! `f32`). Prints `agree ...` or the unmatched intervals; exit code 0 if the barcodes agree, 1
//! if not, 2 on a usage or read error.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::process::ExitCode;

/// One interval `(birth, death)`, `death` infinite for essential classes.
type Bar = (f64, f64);

/// Intervals per dimension.
type Bars = Vec<Vec<Bar>>;

fn parse_value(s: &str) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() || s.eq_ignore_ascii_case("inf") || s.eq_ignore_ascii_case("infinity") {
        return Some(f64::INFINITY);
    }
    s.parse().ok()
}

fn push(bars: &mut Bars, dim: usize, iv: Bar) {
    if bars.len() <= dim {
        bars.resize(dim + 1, Vec::new());
    }
    bars[dim].push(iv);
}

fn parse(text: &str) -> Result<Bars, String> {
    let mut bars = Bars::new();
    let mut dim: Option<usize> = None;
    for (k, line) in text.lines().enumerate() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("persistence intervals in dim ") {
            let d: usize = rest
                .trim_end_matches(':')
                .parse()
                .map_err(|_| format!("line {}: bad dimension", k + 1))?;
            if bars.len() <= d {
                bars.resize(d + 1, Vec::new());
            }
            dim = Some(d);
        } else if let Some(inner) = t.strip_prefix('[').and_then(|s| s.strip_suffix(')')) {
            let d = dim.ok_or_else(|| format!("line {}: interval before a header", k + 1))?;
            let (b, e) = inner
                .split_once(',')
                .ok_or_else(|| format!("line {}: bad interval", k + 1))?;
            let b = parse_value(b).ok_or_else(|| format!("line {}: bad birth", k + 1))?;
            let e = parse_value(e).ok_or_else(|| format!("line {}: bad death", k + 1))?;
            push(&mut bars, d, (b, e));
        } else {
            let toks: Vec<&str> = t.split_whitespace().collect();
            if let [d, b, e] = toks[..]
                && let (Ok(d), Some(b), Some(e)) =
                    (d.parse::<usize>(), parse_value(b), parse_value(e))
            {
                push(&mut bars, d, (b, e));
            }
        }
    }
    Ok(bars)
}

fn close(x: f64, y: f64) -> bool {
    if x.is_infinite() || y.is_infinite() {
        return x == y;
    }
    (x - y).abs() <= 1e-5 * x.abs().max(y.abs()) + 1e-9
}

/// Greedy tolerant matching of two multisets; returns the unmatched intervals of each side.
fn unmatched(a: &[Bar], b: &[Bar]) -> (Vec<Bar>, Vec<Bar>) {
    let mut a = a.to_vec();
    let mut b = b.to_vec();
    let key = |p: &Bar, q: &Bar| p.0.total_cmp(&q.0).then(p.1.total_cmp(&q.1));
    a.sort_by(key);
    b.sort_by(key);
    let mut used = vec![false; b.len()];
    let mut first_free = 0;
    let mut only_a = Vec::new();
    for &(ab, ad) in &a {
        while first_free < b.len() && used[first_free] {
            first_free += 1;
        }
        let lo = b.partition_point(|q| q.0 < ab - 1e-5 * ab.abs() - 1e-9);
        let mut found = None;
        for (k, &(bb, bd)) in b.iter().enumerate().skip(lo.max(first_free)) {
            if bb > ab + 1e-5 * ab.abs() + 1e-9 {
                break;
            }
            if !used[k] && close(ab, bb) && close(ad, bd) {
                found = Some(k);
                break;
            }
        }
        match found {
            Some(k) => used[k] = true,
            None => only_a.push((ab, ad)),
        }
    }
    let only_b = b
        .iter()
        .zip(&used)
        .filter(|(_, u)| !**u)
        .map(|(p, _)| *p)
        .collect();
    (only_a, only_b)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: barcode_diff A.txt B.txt [MAX_DIM]");
        return ExitCode::from(2);
    }
    let read = |p: &str| {
        std::fs::read_to_string(p)
            .map_err(|e| format!("{p}: {e}"))
            .and_then(|t| parse(&t).map_err(|e| format!("{p}: {e}")))
    };
    let (a, b) = match (read(&args[0]), read(&args[1])) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("barcode_diff: {e}");
            return ExitCode::from(2);
        }
    };
    let max_dim = match args.get(2).map(|s| s.parse::<usize>()) {
        Some(Ok(d)) => d,
        Some(Err(_)) => {
            eprintln!("barcode_diff: bad MAX_DIM");
            return ExitCode::from(2);
        }
        None => a.len().max(b.len()).saturating_sub(1),
    };
    let mut ok = true;
    let mut counts = Vec::new();
    for d in 0..=max_dim {
        let (da, db) = (
            a.get(d).map_or(&[][..], Vec::as_slice),
            b.get(d).map_or(&[][..], Vec::as_slice),
        );
        let (only_a, only_b) = unmatched(da, db);
        counts.push(format!("H{d}: {}/{}", da.len(), db.len()));
        if !only_a.is_empty() || !only_b.is_empty() {
            ok = false;
            println!(
                "dim {d}: {} intervals only in {}, {} only in {}; first: {:?} / {:?}",
                only_a.len(),
                args[0],
                only_b.len(),
                args[1],
                &only_a[..only_a.len().min(5)],
                &only_b[..only_b.len().min(5)]
            );
        }
    }
    if ok {
        println!("agree ({})", counts.join(", "));
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
