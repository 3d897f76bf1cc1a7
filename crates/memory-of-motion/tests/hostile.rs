//! Issue 15: hostile files never abort, output that cannot be written never panics, outputs are checked
//! before the work, and runs that would do nothing are refused. Every test runs the real `mom` binary
//! (or the library decoder) and checks for a clean non-zero exit: never 101 (panic) or 134 (abort).

mod common;
use common::mom;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use memory_of_motion::dataset_file;

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("mom-hostile-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
    fn path(&self, f: &str) -> PathBuf {
        self.0.join(f)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/zero_start_v1.momd")
}

const HEADER_LEN: usize = 28;

fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A version-2 dataset file with `payload`, its length and checksum fixed up (so only decoding can fail).
fn forge(valid: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = valid[..HEADER_LEN].to_vec();
    out[12..20].copy_from_slice(&(payload.len() as u64).to_le_bytes());
    out[20..28].copy_from_slice(&fnv(payload).to_le_bytes());
    out.extend_from_slice(payload);
    out
}

fn valid_v2() -> Vec<u8> {
    dataset_file::encode(&dataset_file::load(&fixture()).unwrap()).unwrap()
}

/// The family name (the payload's first field) claiming 2^62 bytes.
fn crafted_v2() -> Vec<u8> {
    let valid = valid_v2();
    let payload = &valid[HEADER_LEN..];
    assert!(payload[0] < 251, "the family name's length is one byte");
    let mut bad = vec![253u8];
    bad.extend_from_slice(&(1u64 << 62).to_le_bytes());
    bad.extend_from_slice(&payload[1..]);
    forge(&valid, &bad)
}

#[test]
fn crafted_string_length_of_2_pow_62_is_an_error_not_an_abort() {
    let bytes = crafted_v2();
    let e = dataset_file::decode(Path::new("x.momd"), &bytes).unwrap_err();
    assert!(e.to_string().contains("larger than the payload"), "{e}");
    let dir = TempDir::new("crafted");
    let f = dir.path("crafted.momd");
    std::fs::write(&f, &bytes).unwrap();
    for args in [
        vec!["cluster", s(&f), "--out", s(&dir.path("c"))],
        vec!["train", s(&f), "--out", s(&dir.path("m.mom"))],
    ] {
        let (code, _, err) = mom(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("crafted.momd"), "{err}");
    }
}

#[test]
fn huge_length_at_every_position_of_a_dataset_never_aborts() {
    let valid = valid_v2();
    let payload = &valid[HEADER_LEN..];
    let mut long = vec![253u8];
    long.extend_from_slice(&(1u64 << 62).to_le_bytes());
    for i in (0..payload.len()).step_by(7) {
        let mut bad = payload[..i].to_vec();
        bad.extend_from_slice(&long);
        bad.extend_from_slice(&payload[i + 1..]);
        let _ = dataset_file::decode(Path::new("x.momd"), &forge(&valid, &bad));
    }
}

#[test]
fn random_corruptions_of_a_dataset_file_never_panic() {
    let valid = valid_v2();
    let payload = &valid[HEADER_LEN..];
    // xorshift64*: deterministic, no dev-dependency.
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        state.wrapping_mul(0x2545_f491_4f6c_dd1d)
    };
    for _ in 0..3000 {
        let mut bad = payload.to_vec();
        for _ in 0..1 + next() % 4 {
            let i = (next() % bad.len() as u64) as usize;
            bad[i] = next() as u8;
        }
        if next() % 4 == 0 {
            bad.truncate((next() % bad.len() as u64) as usize);
        }
        // Checksum fixed up: the decoder itself must refuse (or accept a still-valid dataset).
        let _ = dataset_file::decode(Path::new("x.momd"), &forge(&valid, &bad));
        // Checksum not fixed up: always an error.
        let mut raw = valid.clone();
        raw.truncate(HEADER_LEN);
        raw.extend_from_slice(&bad);
        if bad != payload {
            assert!(dataset_file::decode(Path::new("x.momd"), &raw).is_err());
        }
    }
}

fn tiny_generate(out: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "generate",
        "cartpole",
        "--zero-start",
        "--starts",
        "2",
        "--per-start",
        "1",
        "--max-iter",
        "50",
        "--out",
        s(out),
    ];
    args.extend_from_slice(extra);
    mom(&args)
}

#[test]
fn solve_to_dev_full_is_a_clear_error_not_a_panic() {
    let out = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args([
            "solve",
            "--problem",
            "paper-cartpole",
            "--x0",
            "0,0,0,0",
            "--json",
        ])
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("standard output"), "{err}");
}

#[test]
fn solve_into_a_closed_pipe_exits_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args([
            "solve",
            "--problem",
            "paper-cartpole",
            "--x0",
            "0.1,0,0,0",
            "--json",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn generate_with_stderr_full_still_succeeds() {
    let dir = TempDir::new("stderr-full");
    let ds = dir.path("d.momd");
    let out = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args([
            "generate",
            "cartpole",
            "--zero-start",
            "--starts",
            "2",
            "--per-start",
            "1",
        ])
        .args(["--out", s(&ds)])
        .stderr(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(ds.exists());
}

#[test]
fn generate_threads_beyond_the_limit_are_refused() {
    let dir = TempDir::new("threads");
    let (code, _, err) = tiny_generate(&dir.path("d.momd"), &["--threads", "5000"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--threads 5000"), "{err}");
    let (code, _, err) = tiny_generate(&dir.path("d.momd"), &["--threads", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(!dir.path("d.momd").exists());
}

#[test]
fn generate_max_iter_zero_is_refused() {
    let dir = TempDir::new("max-iter-0");
    let ds = dir.path("d.momd");
    let (code, _, err) = mom(&[
        "generate",
        "cartpole",
        "--starts",
        "2",
        "--max-iter",
        "0",
        "--out",
        s(&ds),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--max-iter 0"), "{err}");
    assert!(!ds.exists());
}

#[test]
fn generate_to_an_unwritable_place_fails_before_solving() {
    let dir = TempDir::new("gen-unwritable");
    let file = dir.path("a-file");
    std::fs::write(&file, b"x").unwrap();
    let target = file.join("d.momd");
    let t = std::time::Instant::now();
    // 100000 starts would take minutes: the refusal must come first.
    let (code, _, err) = mom(&[
        "generate",
        "cartpole",
        "--starts",
        "100000",
        "--out",
        s(&target),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a-file"), "{err}");
    assert!(t.elapsed().as_secs() < 20, "took {:?}", t.elapsed());
    // A dataset folder that is a directory.
    let (code, _, err) = tiny_generate(&dir.0, &[]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn generate_npy_to_an_unwritable_place_leaves_no_dataset() {
    let dir = TempDir::new("npy-unwritable");
    let file = dir.path("a-file");
    std::fs::write(&file, b"x").unwrap();
    let ds = dir.path("d.momd");
    let (code, _, err) = tiny_generate(&ds, &["--npy", s(&file)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a-file"), "{err}");
    assert!(!ds.exists(), "the dataset was left behind");
    // A good --npy folder gets the arrays and no staging folder is left.
    let npy = dir.path("npy");
    let (code, _, err) = tiny_generate(&ds, &["--npy", s(&npy)]);
    assert_eq!(code, 0, "{err}");
    let mut names: Vec<String> = std::fs::read_dir(&npy)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["controls.npy", "states.npy", "x0s.npy"]);
}

#[test]
fn cluster_to_an_unwritable_place_fails_before_clustering_and_leaves_nothing() {
    let dir = TempDir::new("cluster-out");
    let file = dir.path("a-file");
    std::fs::write(&file, b"x").unwrap();
    let (code, _, err) = mom(&["cluster", s(&fixture()), "--out", s(&file)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a-file"), "{err}");
    // A successful run leaves exactly its outputs, no staging folder.
    let out = dir.path("c");
    let (code, _, err) = mom(&["cluster", s(&fixture()), "--out", s(&out)]);
    assert_eq!(code, 0, "{err}");
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.contains(&"clusters.json".to_string()), "{names:?}");
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
}

#[test]
fn cluster_threads_beyond_the_limit_are_refused() {
    let dir = TempDir::new("cluster-threads");
    let (code, _, err) = mom(&[
        "cluster",
        s(&fixture()),
        "--out",
        s(&dir.path("c")),
        "--threads",
        "100000",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--threads"), "{err}");
}

#[test]
fn train_error_names_the_target_not_the_temporary_file() {
    let dir = TempDir::new("train-out");
    let file = dir.path("a-file");
    std::fs::write(&file, b"x").unwrap();
    let target = file.join("m.mom");
    let (code, _, err) = mom(&["train", s(&fixture()), "--out", s(&target)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("a-file"), "{err}");
    assert!(!err.contains(".tmp-"), "{err}");
}
