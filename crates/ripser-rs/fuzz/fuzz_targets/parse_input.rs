//! Fuzzes every input parser; small parsed inputs are also run through the report.
#![no_main]

use libfuzzer_sys::fuzz_target;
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

fuzz_target!(|data: &[u8]| {
    let Some((&sel, rest)) = data.split_first() else { return };
    let format = FORMATS[sel as usize % FORMATS.len()];
    if let Ok(parsed) = parse_input(rest, format) {
        let n = match &parsed {
            ParsedInput::Lower { n, .. } | ParsedInput::Points { n, .. } | ParsedInput::Sparse { n, .. } => *n,
        };
        if n <= 40 {
            let settings = ReportSettings { dim: (sel as usize / 7) % 3, ..ReportSettings::default() };
            let _ = ripser_report(&parsed, &settings);
        }
    }
});
