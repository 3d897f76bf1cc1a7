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

/// The write end of a pipe whose read end is already closed: every write fails with a broken pipe. (The
/// read end was once closed after the child started; a child that wrote its few bytes into the pipe's
/// buffer first exited 0: a race the test lost under a faster solver.)
fn closed_pipe() -> Stdio {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    Stdio::from(writer)
}

#[test]
fn solve_into_a_closed_pipe_exits_quietly() {
    let out = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args([
            "solve",
            "--problem",
            "paper-cartpole",
            "--x0",
            "0.1,0,0,0",
            "--json",
        ])
        .stdout(closed_pipe())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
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

/// A model trained once (on the fixture) for the tests of model files and predictions; the folder is kept
/// for the test process's life.
fn trained_model() -> PathBuf {
    static MODEL: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    MODEL
        .get_or_init(|| {
            let dir =
                std::env::temp_dir().join(format!("mom-hostile-{}-model", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            let model = dir.join("m.mom");
            let (code, _, err) = mom(&["train", s(&fixture()), "--out", s(&model)]);
            assert_eq!(code, 0, "{err}");
            model
        })
        .clone()
}

/// A model file's header line (as JSON) and payload.
fn split_model(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let nl = bytes.iter().position(|&b| b == b'\n').unwrap();
    (
        serde_json::from_slice(&bytes[..nl]).unwrap(),
        bytes[nl + 1..].to_vec(),
    )
}

/// A model file of `header` and `payload`, the length and checksum fixed up.
fn forge_model(mut header: serde_json::Value, payload: &[u8]) -> Vec<u8> {
    header["payload_len"] = payload.len().into();
    header["payload_fnv1a64"] = format!("{:016x}", fnv(payload)).into();
    let mut out = serde_json::to_vec(&header).unwrap();
    out.push(b'\n');
    out.extend_from_slice(payload);
    out
}

fn warmstart(model: &Path, x0: &str) -> (i32, String, String) {
    mom(&[
        "warmstart",
        "--model",
        s(model),
        "--x0",
        x0,
        "--method",
        "mlp",
        "--json",
    ])
}

/// Issue 15: a model file with a valid checksum whose family name claims 2^62 bytes aborted
/// `mom warmstart` with "memory allocation of 4611686018427387904 bytes failed".
/// Fixed in a8da2f8.
#[test]
fn crafted_model_string_length_of_2_pow_62_is_an_error_not_an_abort() {
    let (header, payload) = split_model(&std::fs::read(trained_model()).unwrap());
    assert!(payload[0] < 251, "the family name's length is one byte");
    let mut bad = vec![253u8];
    bad.extend_from_slice(&(1u64 << 62).to_le_bytes());
    bad.extend_from_slice(&payload[1..]);
    let dir = TempDir::new("crafted-model");
    let f = dir.path("crafted.mom");
    std::fs::write(&f, forge_model(header, &bad)).unwrap();
    let (code, _, err) = warmstart(&f, "0,0,0,0");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("crafted.mom"), "{err}");
    assert!(err.contains("larger than the payload"), "{err}");
}

/// Issue 15: a model header naming another family than its payload's was ignored.
/// Fixed in db9998b.
#[test]
fn model_header_family_differing_from_its_payload_is_refused() {
    let (mut header, payload) = split_model(&std::fs::read(trained_model()).unwrap());
    header["system"] = "quadrotor-maze".into();
    let dir = TempDir::new("family-mismatch");
    let f = dir.path("m.mom");
    std::fs::write(&f, forge_model(header, &payload)).unwrap();
    let (code, _, err) = warmstart(&f, "0,0,0,0");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("quadrotor-maze"), "{err}");
    assert!(err.contains("m.mom"), "{err}");
}

/// Issue 15: `mom warmstart ... > /dev/full` panicked (exit 101).
/// Fixed in 341cf2b.
#[test]
fn warmstart_to_dev_full_is_a_clear_error_not_a_panic() {
    let out = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args(["warmstart", "--model", s(&trained_model())])
        .args(["--x0", "0,0,0,0", "--method", "knn", "--json"])
        .stdout(std::fs::File::create("/dev/full").unwrap())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("standard output"), "{err}");
}

/// Issue 15: a start far outside the training range gave predicted controls around 1e301; they are clamped
/// to the bounds, with a warning naming the dimension.
/// Fixed in db9998b.
#[test]
fn far_out_of_range_x0_gives_clamped_controls_and_a_warning() {
    let (code, out, err) = warmstart(&trained_model(), "1e300,0,0,0");
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("x0[0]"), "{err}");
    assert!(err.contains("clamped"), "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let us = v["us"].as_array().unwrap();
    assert!(!us.is_empty());
    for u in us {
        for c in u.as_array().unwrap() {
            let c = c.as_f64().expect("a finite control");
            assert!(c.abs() < 1e3, "control {c} not clamped");
        }
    }
    // Inside the range: no warning.
    let (code, _, err) = warmstart(&trained_model(), "0,0,0,0");
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("warning"), "{err}");
}

/// The fixture, changed by `edit`, written (encoded without checks) to `dir/name`.
fn edited_dataset(
    dir: &TempDir,
    name: &str,
    edit: impl FnOnce(&mut memory_of_motion::Dataset),
) -> PathBuf {
    let mut ds = dataset_file::load(&fixture()).unwrap();
    edit(&mut ds);
    let f = dir.path(name);
    std::fs::write(&f, dataset_file::encode(&ds).unwrap()).unwrap();
    f
}

/// Issue 15: a dataset with a NaN cost, a start index beyond its starts or an unknown family trained (the
/// last failed only at `warmstart --solve`).
/// Fixed in db9998b.
#[test]
fn nan_cost_bad_start_index_and_unknown_family_are_refused_at_training() {
    let dir = TempDir::new("silent");
    let cases = [
        (
            edited_dataset(&dir, "nan.momd", |d| d.costs[1] = f64::NAN),
            "non-finite cost NaN of solution 1",
        ),
        (
            edited_dataset(&dir, "start.momd", |d| d.start_index[0] = 1_000_000),
            "start index 1000000",
        ),
        (
            edited_dataset(&dir, "state.momd", |d| {
                let i = d.knots() * d.nx + 2 * d.nx + 1; // solution 1, knot 2, dimension 1
                d.states[i] = f64::INFINITY;
            }),
            "solution 1, knot 2, dimension 1",
        ),
        (
            edited_dataset(&dir, "family.momd", |d| d.family = "no-such-family".into()),
            "no-such-family",
        ),
    ];
    for (f, want) in cases {
        let (code, _, err) = mom(&["train", s(&f), "--out", s(&dir.path("m.mom"))]);
        assert_eq!(code, 2, "{}: {err}", f.display());
        assert!(err.contains(want), "{}: {err}", f.display());
        assert!(!dir.path("m.mom").exists());
    }
}

fn labels_file(dir: &TempDir, labels: &[u64]) -> PathBuf {
    let f = dir.path("labels.json");
    std::fs::write(&f, serde_json::to_vec(labels).unwrap()).unwrap();
    f
}

/// Issue 15: a label of 2^32 aborted `mom train` (a vector of 2^32 classes was allocated).
/// Fixed in 341cf2b.
#[test]
fn label_of_2_pow_32_is_a_clean_error_naming_the_labels_file() {
    let dir = TempDir::new("labels");
    let n = dataset_file::load(&fixture()).unwrap().len();
    let mut labels = vec![0u64; n];
    labels[1] = 1 << 32;
    let f = labels_file(&dir, &labels);
    let (code, _, err) = mom(&[
        "train",
        s(&fixture()),
        "--labels",
        s(&f),
        "--out",
        s(&dir.path("m.mom")),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("labels.json"), "{err}");
    assert!(err.contains("4294967296"), "{err}");
}

/// Issue 15: one-member classes failed at training with "too few samples for a validation split"; their
/// experts now train without a validation split, and the command says which classes those are.
/// Fixed in db9998b.
#[test]
fn one_member_classes_train_without_a_validation_split() {
    let dir = TempDir::new("tiny-classes");
    let n = dataset_file::load(&fixture()).unwrap().len();
    assert!(n >= 3);
    let mut labels: Vec<u64> = vec![0; n];
    labels[1] = 1;
    labels[2] = 2;
    let f = labels_file(&dir, &labels);
    let model = dir.path("m.mom");
    let (code, _, err) = mom(&[
        "train",
        s(&fixture()),
        "--labels",
        s(&f),
        "--out",
        s(&model),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("class 1 (1)") && err.contains("class 2 (1)"),
        "{err}"
    );
    assert!(err.contains("without a validation split"), "{err}");
    let (code, _, err) = warmstart(&model, "0,0,0,0");
    assert_eq!(code, 0, "{err}");
}

fn npy(dir: &TempDir, name: &str, data: &[f64], shape: &[u64], extra: &[u8]) -> PathBuf {
    let mut bytes = memory_of_motion::npy_bytes(data, shape).unwrap();
    bytes.extend_from_slice(extra);
    let f = dir.path(name);
    std::fs::write(&f, bytes).unwrap();
    f
}

/// Issue 15: `mom cluster` accepted `--dims 0,0,1`, `--cutoff-ratio 2`, a `.npy` with trailing bytes, and
/// reported a value beyond the f32 range by the segment matrix's index.
/// Fixed in db9998b.
#[test]
fn cluster_refuses_repeated_dims_bad_ratio_trailing_bytes_and_huge_values() {
    let dir = TempDir::new("cluster-silent");
    let data: Vec<f64> = (0..4 * 5 * 3).map(|v| f64::from(v).sin()).collect();
    let good = npy(&dir, "good.npy", &data, &[4, 5, 3], &[]);
    let out = dir.path("c");
    for (extra, want) in [
        (vec!["--dims", "0,0,1"], "repeats dimension 0"),
        (vec!["--cutoff-ratio", "2"], "cutoff_ratio"),
        (vec!["--scale", "1e9,1,1"], "--scale entry 0"),
    ] {
        let mut args = vec!["cluster", s(&good), "--out", s(&out)];
        args.extend_from_slice(&extra);
        let (code, _, err) = mom(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(!out.join("clusters.json").exists());
    }
    let trailing = npy(&dir, "trailing.npy", &data, &[4, 5, 3], b"junk");
    let (code, _, err) = mom(&["cluster", s(&trailing), "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("trailing.npy") && err.contains("4 trailing bytes"),
        "{err}"
    );
    let mut huge = data.clone();
    huge[(2 * 5 + 3) * 3 + 1] = 1e300; // trajectory 2, knot 3, dimension 1
    let huge = npy(&dir, "huge.npy", &huge, &[4, 5, 3], &[]);
    let (code, _, err) = mom(&["cluster", s(&huge), "--out", s(&out)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("trajectory 2, knot 3, dimension 1"), "{err}");
    // The good file clusters.
    let (code, _, err) = mom(&["cluster", s(&good), "--out", s(&out)]);
    assert_eq!(code, 0, "{err}");
}

/// Issue 15: `mom solve ... | head -c 10` panicked; like a closed pipe it ends quietly with 141.
/// Fixed in 341cf2b; the test's own race (the pipe closed after the child had written) fixed in ae24eff.
#[test]
fn warmstart_into_a_closed_pipe_exits_quietly() {
    let out = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args(["warmstart", "--model", s(&trained_model())])
        .args(["--x0", "0,0,0,0", "--json"])
        .stdout(closed_pipe())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// Issue 15, found by the `dataset_decode` fuzz target: a clustered dataset whose stored clustering held a
/// NaN (bars, lifetimes, the join tolerance) or options that cannot run (knot stride 0) decoded, and did not
/// equal itself once re-encoded.
/// Fixed in c4c2546 and e74b4fc.
#[test]
fn fuzz_dataset_with_nan_in_its_clustering_is_refused_or_round_trips() {
    for name in ["dataset_roundtrip_nan_clustering", "dataset_roundtrip_2"] {
        let input = std::fs::read(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data/fuzz")
                .join(name),
        )
        .unwrap();
        // The fuzz target's mode byte 1: the rest is a version-2 payload under a valid header.
        let file = forge(&valid_v2(), &input[1..]);
        match dataset_file::decode(Path::new("x.momd"), &file) {
            Err(e) => assert!(e.to_string().contains("x.momd"), "{name}: {e}"),
            Ok(ds) => {
                let again =
                    dataset_file::decode(Path::new("x.momd"), &dataset_file::encode(&ds).unwrap())
                        .unwrap();
                assert!(again == ds, "{name}: does not round-trip");
            }
        }
    }
}
