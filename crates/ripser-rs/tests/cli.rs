//! The `ripser-rs` binary: Ripser-identical output on oracle files, and clean failures
//! (message with line number on stderr, exit code 1) on bad input.
#![cfg(feature = "cli")]

use std::io::Write;
use std::process::{Command, Stdio};

fn run(args: &[&str], stdin: &[u8]) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ripser-rs"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(stdin)
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn file_and_stdin_match_ripser() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/");
    let expected = std::fs::read_to_string(format!("{dir}dm_int_ties_50.expected.txt")).unwrap();
    let path = format!("{dir}dm_int_ties_50.lower_distance_matrix");
    let (code, out, _) = run(&["--format", "lower-distance", "--dim", "2", &path], b"");
    assert_eq!(code, 0);
    assert_eq!(out, expected);
    let data = std::fs::read(&path).unwrap();
    let (code, out, _) = run(
        &["--format", "lower", "--dim", "2", "--threads", "2"],
        &data,
    );
    assert_eq!(code, 0);
    assert_eq!(out, expected);
}

#[test]
fn bad_inputs_fail_cleanly() {
    let cases: &[(&[&str], &[u8], &str)] = &[
        (&["--format", "lower-distance"], b"1\n2,3\n4,5\n", "line 3"),
        (&["--format", "distance"], b"0 1 2\n1 0\n2 1 0\n", "line 2"),
        (&["--format", "lower-distance"], b"1\n2,-3\n", "line 2"),
        (&["--format", "lower-distance"], b"1\n2,nan\n", "line 2"),
        (&["--format", "point-cloud"], b"0,0\n1,abc\n", "line 2"),
        (&["--format", "point-cloud"], b"0,0\n1\n", "line 2"),
        (&["--format", "sparse"], b"0 1 1\n0 1\n", "line 2"),
        (&["--format", "lower-distance"], b"", "line 1"),
        (&["--format", "lower-distance"], b"\xff\xfe", "line 1"),
        (&["--format", "binary"], b"abc", "line 4"),
        (&["--format", "dipha"], b"not a dipha file", "line 1"),
        (&["--format", "sparse"], b"0 4000000000 1\n", "memory"),
    ];
    for (args, input, needle) in cases {
        let (code, out, err) = run(args, input);
        assert_eq!(code, 1, "{args:?} {input:?}: stdout {out} stderr {err}");
        assert!(
            err.contains(needle),
            "{args:?}: stderr {err:?} lacks {needle}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // Dimension too large for 64-bit simplex indices.
    let mut big = String::new();
    for i in 1..3000 {
        big.push_str(&vec!["1"; i].join(","));
        big.push('\n');
    }
    let (code, _, err) = run(&["--format", "lower", "--dim", "40"], big.as_bytes());
    assert_eq!(code, 1);
    assert!(err.contains("overflow"), "{err}");
    let (code, _, err) = run(&["--modulus", "4"], b"0 1\n1 0\n");
    assert_eq!(code, 1);
    assert!(err.contains("prime"), "{err}");
}

/// `--memory-cap-mb`: a tied input whose up-front estimate fits in 2 MiB but whose eager reduction
/// (`--eager-coboundaries`) outgrows it, even with its working heaps compacted, fails with a clear
/// message and exit code 1; a generous cap gives the normal output, and so does the 2 MiB cap with
/// the default edge streams (whose working heaps stay small).
#[test]
fn memory_cap_flag_stops_reduction() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let n = 160;
    let mut text = String::new();
    for i in 0..n {
        let row: Vec<String> = (0..i)
            .map(|_| rng.random_range(0u32..20).to_string())
            .collect();
        text.push_str(&row.join(","));
        text.push('\n');
    }
    let (code, out, err) = run(
        &[
            "--format",
            "lower",
            "--memory-cap-mb",
            "2",
            "--eager-coboundaries",
        ],
        text.as_bytes(),
    );
    assert_eq!(code, 1, "stdout {out} stderr {err}");
    assert!(
        err.contains("memory cap of 2097152 bytes reached in dimension 1"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let (code, capped, err) = run(
        &["--format", "lower", "--memory-cap-mb", "1024"],
        text.as_bytes(),
    );
    assert_eq!(code, 0, "{err}");
    let (code, free, _) = run(&["--format", "lower"], text.as_bytes());
    assert_eq!(code, 0);
    assert_eq!(capped, free);
    let (code, streamed, err) = run(
        &["--format", "lower", "--memory-cap-mb", "2"],
        text.as_bytes(),
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(streamed, free);
}

/// Issue 15: `ripser-rs > /dev/full` exited 1 with nothing on stderr; it now says why.
/// Fixed in cc8264b.
#[test]
fn stdout_to_dev_full_says_why_on_stderr() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ripser-rs"))
        .arg("--json")
        .stdin(Stdio::piped())
        .stdout(std::fs::File::create("/dev/full").expect("/dev/full"))
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(b"0,1\n1,0\n")
        .expect("write");
    let out = child.wait_with_output().expect("wait");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot write standard output"), "{err}");
}

/// Issue 15: `0 4294967295 1.0` names 2^32 vertices; with the default cap it is refused by the estimate,
/// with a cap raised beyond the system's memory it aborted (signal 6) at the first allocation: now exit 1
/// with the reason. (Needs a machine that cannot reserve the 378 GB those vertices cost.)
/// Fixed in ab336d6.
#[test]
fn sparse_index_near_2_pow_32_fails_cleanly_with_any_cap() {
    for cap in [None, Some("100000000")] {
        let mut args = vec!["--format", "sparse"];
        if let Some(c) = cap {
            args.extend(["--memory-cap-mb", c]);
        }
        let (code, _, err) = run(&args, b"0 4294967295 1.0\n");
        assert_eq!(code, 1, "{err}");
        assert!(
            !err.contains("panicked") && !err.contains("memory allocation"),
            "{err}"
        );
        assert!(
            err.contains("exceeds the cap") || err.contains("vertex index + 1"),
            "{err}"
        );
    }
    let (code, _, err) = run(&["--format", "sparse"], b"0 4294967296 1.0\n");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("line 1") && err.contains("too large"), "{err}");
}
