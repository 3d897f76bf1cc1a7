//! Parsers never panic: arbitrary bytes and mutated valid inputs through every format (a cheap,
//! always-on complement to the cargo-fuzz target in `fuzz/`).
#![cfg(feature = "cli")]

use proptest::prelude::*;
use ripser_rs::input::{InputFormat, ParsedInput, parse_input};
use ripser_rs::report::{ReportSettings, ripser_report};

const FORMATS: [InputFormat; 7] = [
    InputFormat::LowerDistance,
    InputFormat::UpperDistance,
    InputFormat::Distance,
    InputFormat::PointCloud,
    InputFormat::Sparse,
    InputFormat::Dipha,
    InputFormat::Binary,
];

fn exercise(bytes: &[u8], dim: usize) {
    for f in FORMATS {
        if let Ok(p) = parse_input(bytes, f) {
            let n = match &p {
                ParsedInput::Lower { n, .. }
                | ParsedInput::Points { n, .. }
                | ParsedInput::Sparse { n, .. } => *n,
            };
            if n <= 30 {
                let s = ReportSettings {
                    options: ripser_rs::RipsOptions::new().max_dim(dim),
                    ..ReportSettings::default()
                };
                let _ = ripser_report(&p, &s);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..200), dim in 0usize..3) {
        exercise(&bytes, dim);
    }

    #[test]
    fn texty_bytes(s in "[0-9 ,.\\-e\\n]{0,120}", dim in 0usize..3) {
        exercise(s.as_bytes(), dim);
    }
}

/// Issue 15: a sparse input names its vertex count (largest index + 1) apart from its size; with the memory
/// cap raised past what the system gives, 2^44 vertices were an abort at the first allocation ("memory
/// allocation of ... bytes failed"), now an error naming the vertex count. (2^44 vertices need more than any
/// address space, so no machine runs this for real.)
/// Fixed in ab336d6.
#[test]
fn sparse_vertex_count_beyond_memory_is_an_error_not_an_abort() {
    use ripser_rs::{RipsInput, RipsOptions, RipserError, rips};
    let n = 1usize << 44;
    let edges = [(0usize, n - 1, 1.0f64)];
    for max_dim in [0, 1] {
        let opts = RipsOptions::new()
            .max_dim(max_dim)
            .memory_cap_bytes(u64::MAX);
        let err = rips(&RipsInput::SparseF64 { n, edges: &edges }, &opts).unwrap_err();
        match &err {
            RipserError::Allocation { what, .. } => {
                assert!(what.contains(&n.to_string()), "{err}")
            }
            other => panic!("{other}"),
        }
    }
}
