//! `ripser-rs`: a drop-in replacement for the Ripser 1.2 command line.
//!
//! Reads a file (or standard input), prints exactly what Ripser prints; `--json` prints the
//! barcodes as JSON instead. Bad input: a message with the line number on stderr, exit code 1. Output that
//! cannot be written (a full disk): a message on stderr, exit code 1; a closed pipe: quietly, exit code 141.
#![allow(clippy::print_stdout, clippy::print_stderr)]

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;
use ripser_rs::DenseStorage;
use ripser_rs::input::{InputFormat, parse_reader};
use ripser_rs::report::{ReportSettings, ripser_report};

/// Command-line arguments (Ripser's flags plus `--threads`, `--json`, `--collapse`,
/// `--memory-cap-mb`).
#[derive(Parser, Debug)]
#[command(
    name = "ripser-rs",
    version,
    about = "Vietoris-Rips persistence barcodes (Ripser-compatible)"
)]
struct Args {
    /// Input format: lower-distance, upper-distance, distance, point-cloud, dipha, sparse, binary
    /// (prefixes `lower`, `upper`, `dist`, `point` accepted like Ripser).
    #[arg(long, default_value = "distance")]
    format: String,
    /// Compute persistent homology up to dimension k.
    #[arg(long, default_value_t = 1)]
    dim: usize,
    /// Compute Rips complexes up to diameter t.
    #[arg(long)]
    threshold: Option<f32>,
    /// Only show persistence pairs with death/birth ratio > r.
    #[arg(long, default_value_t = 1.0)]
    ratio: f32,
    /// Coefficients in the prime field Z/pZ.
    #[arg(long, default_value_t = 2)]
    modulus: u32,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Print the barcodes as JSON.
    #[arg(long)]
    json: bool,
    /// Edge-collapse pre-pass (same barcode, different print order).
    #[arg(long)]
    collapse: bool,
    /// With --collapse: run its domination tests on the --threads too (same result; on 2 vCPUs
    /// hardly faster than the sequential collapse, for twice the CPU).
    #[arg(long)]
    parallel_collapse: bool,
    /// Memory cap in MiB (default 16384): refuse inputs estimated above it; near it, compact the
    /// reduction's working heaps (slower, same output), and stop (exit code 1) if its memory would
    /// still exceed it.
    #[arg(long, value_name = "MB")]
    memory_cap_mb: Option<u64>,
    /// How a dense matrix is held: auto (full rows up to 16384 points), lower (the lower triangle:
    /// half the memory, slower), square (full rows). Same barcode either way.
    #[arg(long, default_value = "auto", value_name = "FORM")]
    dense_storage: String,
    /// Enumerate edge coboundaries eagerly, as Ripser does (no sorted neighbour rows: 8 bytes per
    /// matrix entry less memory, often several times slower on dense inputs). Same barcode.
    #[arg(long)]
    eager_coboundaries: bool,
    /// Input file (standard input if absent).
    filename: Option<String>,
}

fn format_of(s: &str) -> Option<InputFormat> {
    if s.starts_with("lower") {
        Some(InputFormat::LowerDistance)
    } else if s.starts_with("upper") {
        Some(InputFormat::UpperDistance)
    } else if s.starts_with("dist") {
        Some(InputFormat::Distance)
    } else if s.starts_with("point") {
        Some(InputFormat::PointCloud)
    } else {
        match s {
            "dipha" => Some(InputFormat::Dipha),
            "sparse" => Some(InputFormat::Sparse),
            "binary" => Some(InputFormat::Binary),
            _ => None,
        }
    }
}

fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}

fn run(args: &Args) -> Result<String, String> {
    let format =
        format_of(&args.format).ok_or_else(|| format!("unknown format '{}'", args.format))?;
    if let Some(t) = args.threshold
        && (t.is_nan() || t < 0.0)
    {
        return Err(format!("invalid threshold {t}"));
    }
    if args.ratio.is_nan() {
        return Err("invalid ratio".into());
    }
    let input = match &args.filename {
        Some(f) => {
            let file =
                std::fs::File::open(f).map_err(|e| format!("couldn't open file {f}: {e}"))?;
            parse_reader(std::io::BufReader::with_capacity(1 << 16, file), format)
        }
        None => parse_reader(std::io::stdin().lock(), format),
    }
    .map_err(|e| e.to_string())?;
    let dense_storage = match args.dense_storage.as_str() {
        "auto" => DenseStorage::Auto,
        "lower" => DenseStorage::Lower,
        "square" => DenseStorage::Square,
        other => {
            return Err(format!(
                "unknown dense storage '{other}' (auto, lower or square)"
            ));
        }
    };
    let mut options = ripser_rs::RipsOptions::new()
        .max_dim(args.dim)
        .modulus(args.modulus)
        .threads(args.threads)
        .collapse(args.collapse)
        .parallel_collapse(args.parallel_collapse)
        .memory_cap_bytes(
            args.memory_cap_mb
                .map_or(ripser_rs::DEFAULT_MEMORY_CAP_BYTES, |mb| {
                    mb.saturating_mul(1 << 20)
                }),
        )
        .dense_storage(dense_storage)
        .edge_streams(!args.eager_coboundaries);
    if let Some(t) = args.threshold {
        options = options.threshold(f64::from(t));
    }
    let settings = ReportSettings {
        options,
        ratio: args.ratio,
    };
    let (text, bars) = ripser_report(&input, &settings).map_err(|e| e.to_string())?;
    if !args.json {
        return Ok(text);
    }
    let mut s = String::from("{\"threshold\":");
    s.push_str(&json_number(bars.threshold()));
    s.push_str(",\"n_points\":");
    s.push_str(&bars.n_points().to_string());
    s.push_str(",\"barcodes\":[");
    for dim in 0..=bars.max_dim() {
        if dim > 0 {
            s.push(',');
        }
        s.push('[');
        for (k, iv) in bars.intervals(dim).iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            s.push_str(&format!(
                "[{},{}]",
                json_number(iv.birth),
                json_number(iv.death)
            ));
        }
        s.push(']');
    }
    s.push_str("]}\n");
    Ok(s)
}

/// One line on standard error; a standard error that cannot be written is ignored.
fn complain(msg: &str) {
    let _ = writeln!(std::io::stderr().lock(), "ripser-rs: {msg}");
}

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e) => {
            let code = if e.use_stderr() { 1 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(&args) {
        Ok(out) => {
            let mut stdout = std::io::stdout().lock();
            match stdout
                .write_all(out.as_bytes())
                .and_then(|()| stdout.flush())
            {
                Ok(()) => ExitCode::SUCCESS,
                // A closed pipe (`ripser-rs ... | head -c 10`): quietly, 128 + SIGPIPE.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::from(141),
                Err(e) => {
                    complain(&format!("cannot write standard output: {e}"));
                    ExitCode::from(1)
                }
            }
        }
        Err(msg) => {
            complain(&msg);
            ExitCode::from(1)
        }
    }
}
