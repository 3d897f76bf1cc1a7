//! Fuzzes every input parser and the report's option checks; small parsed inputs are also run
//! through the full report (any panic is a bug).
//!
//! Layout of the fuzz input: byte 0 selects the format, byte 1 the dimension (0..=2), edge
//! collapse, thread count (1 or 2), `--ratio` and whether a threshold is given, byte 2 the
//! modulus (valid and invalid ones), byte 3 the threshold (including negative, NaN and infinite
//! values, which must be refused with an error); the rest is the input file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use ripser_rs::input::{InputFormat, ParsedInput, parse_input, parse_reader};
use ripser_rs::RipsOptions;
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

/// Valid and invalid moduli (4, 0, 1, 65537, u32::MAX must be refused).
const MODULI: [u32; 10] = [2, 3, 5, 7, 65521, 4, 0, 1, 65537, u32::MAX];

const THRESHOLDS: [f32; 8] = [0.0, 0.5, 1.0, 2.0, 1e30, f32::INFINITY, -1.0, f32::NAN];

const RATIOS: [f32; 4] = [1.0, 0.0, 2.0, -1.0];

/// Largest input run through the full computation (dimension 2 on 40 points is still fast).
const MAX_POINTS: usize = 40;

fuzz_target!(|data: &[u8]| {
    let (header, rest) = data.split_at(data.len().min(4));
    let byte = |k: usize| header.get(k).copied().unwrap_or(0);
    let format = FORMATS[byte(0) as usize % FORMATS.len()];
    let parsed = parse_input(rest, format);
    // The streaming reader used by the CLI must agree with the in-memory parser.
    let streamed = parse_reader(rest, format);
    assert_eq!(
        parsed.is_ok(),
        streamed.is_ok(),
        "parse_reader disagrees with parse_input"
    );
    let Ok(parsed) = parsed else { return };
    let n = match &parsed {
        ParsedInput::Lower { n, .. }
        | ParsedInput::Points { n, .. }
        | ParsedInput::Sparse { n, .. } => *n,
    };
    if n > MAX_POINTS {
        return;
    }
    let flags = byte(1);
    let threshold =
        (flags & 0x40 != 0).then(|| THRESHOLDS[byte(3) as usize % THRESHOLDS.len()]);
    let modulus = MODULI[byte(2) as usize % MODULI.len()];
    let mut options = RipsOptions::new()
        .max_dim(flags as usize % 3)
        .modulus(modulus)
        .threads(1 + usize::from(flags & 0x08 != 0))
        .collapse(flags & 0x04 != 0)
        .parallel_collapse(flags & 0x80 != 0);
    if let Some(t) = threshold {
        options = options.threshold(f64::from(t));
    }
    let settings = ReportSettings {
        options,
        ratio: RATIOS[(flags as usize >> 4) % RATIOS.len()],
    };
    let result = ripser_report(&parsed, &settings);
    let bad_threshold = threshold.is_some_and(|t| t.is_nan() || t < 0.0);
    let bad_modulus = !matches!(modulus, 2 | 3 | 5 | 7 | 65521);
    if bad_threshold || bad_modulus {
        assert!(result.is_err(), "invalid option accepted: {settings:?}");
    }
});
