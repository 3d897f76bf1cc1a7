//! Every Ripser oracle case: our report must equal Ripser's standard output byte for byte, and the
//! library intervals must equal Ripser's as multisets (at printing precision).
#![cfg(feature = "cli")]

use ripser_rs::RipsOptions;
use ripser_rs::input::{InputFormat, parse_input};
use ripser_rs::report::{ReportSettings, ripser_report};
use ripser_rs::ripser_printf::format_g6;

const CASES: &[(&str, &str, InputFormat)] = &[
    ("pc_figure8_20", "point_cloud", InputFormat::PointCloud),
    ("pc_sphere_150", "point_cloud", InputFormat::PointCloud),
    ("pc_torus_300", "point_cloud", InputFormat::PointCloud),
    (
        "dm_int_ties_50",
        "lower_distance_matrix",
        InputFormat::LowerDistance,
    ),
    (
        "dm_duplicates_90",
        "lower_distance_matrix",
        InputFormat::LowerDistance,
    ),
    (
        "traj_210",
        "lower_distance_matrix",
        InputFormat::LowerDistance,
    ),
];

fn data(name: &str) -> Vec<u8> {
    let p = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// Parses Ripser's output into per-dimension sorted interval strings.
fn intervals_by_dim(text: &str) -> Vec<Vec<String>> {
    let mut dims: Vec<Vec<String>> = Vec::new();
    for line in text.lines() {
        if line.starts_with("persistence intervals in dim") {
            dims.push(Vec::new());
        } else if line.starts_with(" [")
            && let Some(d) = dims.last_mut()
        {
            d.push(line.to_string());
        }
    }
    for d in &mut dims {
        d.sort();
    }
    dims
}

fn run_case(
    name: &str,
    ext: &str,
    fmt: InputFormat,
    settings: &ReportSettings,
) -> (String, String) {
    let input = parse_input(&data(&format!("{name}.{ext}")), fmt).expect("parse");
    let (text, bars) = ripser_report(&input, settings).expect("compute");
    let expected = String::from_utf8(data(&format!("{name}.expected.txt"))).expect("utf8");
    // Multiset check through the library API.
    let exp = intervals_by_dim(&expected);
    for (dim, want) in exp.iter().enumerate() {
        let mut got: Vec<String> = bars
            .intervals(dim)
            .iter()
            .map(|iv| {
                if iv.is_essential() {
                    format!(" [{}, )", format_g6(iv.birth))
                } else {
                    format!(" [{},{})", format_g6(iv.birth), format_g6(iv.death))
                }
            })
            .collect();
        got.sort();
        assert_eq!(&got, want, "{name}: dim {dim} intervals differ");
    }
    (text, expected)
}

#[test]
fn oracle_outputs_identical() {
    let settings = ReportSettings {
        options: RipsOptions::new().max_dim(2),
        ..ReportSettings::default()
    };
    for &(name, ext, fmt) in CASES {
        let (text, expected) = run_case(name, ext, fmt, &settings);
        assert_eq!(text, expected, "{name}: output differs from Ripser");
    }
}

#[test]
fn oracle_outputs_identical_with_threads() {
    let settings = ReportSettings {
        options: RipsOptions::new().max_dim(2).threads(2),
        ..ReportSettings::default()
    };
    for &(name, ext, fmt) in CASES {
        let (text, expected) = run_case(name, ext, fmt, &settings);
        assert_eq!(
            text, expected,
            "{name}: output differs from Ripser (2 threads)"
        );
    }
}

#[test]
fn oracle_intervals_with_collapse() {
    let settings = ReportSettings {
        options: RipsOptions::new().max_dim(2).collapse(true),
        ..ReportSettings::default()
    };
    for &(name, ext, fmt) in CASES {
        // Collapse changes the reporting order only: compare multisets.
        let _ = run_case(name, ext, fmt, &settings);
    }
}
