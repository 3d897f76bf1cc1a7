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
