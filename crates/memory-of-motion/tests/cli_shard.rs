//! Issue 20, the command line: `mom generate --shard I/N` (or a SLURM job array's variables) and
//! `mom merge` write the dataset a single `mom generate` writes, byte for byte; a refused merge names the
//! file and why; a run killed with SIGKILL at several points (between checkpoints, during a checkpoint's
//! write, several times in a row) is continued by the same command to the same bytes, and no partially
//! written file ever stands under the final name.

mod common;
use common::mom;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use memory_of_motion::shard::{load_checkpoint, load_shard};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("mom-cli-shard-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Self(p)
    }
    fn path(&self, f: &str) -> PathBuf {
        self.0.join(f)
    }
    /// The names in the folder, sorted.
    fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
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

/// `mom generate FAMILY --starts N ... --out OUT` plus `extra`.
fn generate_args<'a>(
    family: &'a str,
    starts: &'a str,
    out: &'a Path,
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut v = vec![
        "generate",
        family,
        "--starts",
        starts,
        "--seed",
        "17",
        "--max-iter",
        "60",
        "--out",
        s(out),
    ];
    if family.contains("cartpole") {
        v.extend(["--per-start", "2", "--max-attempts", "4"]);
    }
    v.extend_from_slice(extra);
    v
}

fn ok(args: &[&str]) -> String {
    let (code, out, err) = mom(args);
    assert_eq!(code, 0, "mom {args:?}: {out}{err}");
    err
}

fn refused(args: &[&str]) -> String {
    let (code, out, err) = mom(args);
    assert_eq!(code, 2, "mom {args:?} should be refused: {out}{err}");
    err
}

/// For cart-pole and the quadrotor maze: 4 shards generated separately (2 threads, 1 thread, in a random
/// order) and merged in a random order equal the single run's dataset, byte for byte, and so does their
/// `.npy` export.
#[test]
fn four_shards_merged_equal_one_generate_byte_for_byte() {
    let mut rng = ChaCha8Rng::seed_from_u64(20);
    for (family, starts) in [("paper-cartpole", "9"), ("quadrotor-maze", "6")] {
        let dir = TempDir::new(&format!("merge-{family}"));
        let whole = dir.path("whole.momd");
        ok(&generate_args(family, starts, &whole, &["--threads", "2"]));
        let mut order: Vec<usize> = (0..4).collect();
        order.shuffle(&mut rng);
        let mut shards = Vec::new();
        for i in order {
            let shard = dir.path(&format!("shard-{i}.momshard"));
            let spec = format!("{i}/4");
            let threads = if i % 2 == 0 { "1" } else { "2" };
            let err = ok(&generate_args(
                family,
                starts,
                &shard,
                &["--shard", &spec, "--threads", threads],
            ));
            assert!(err.contains(&format!("shard {i}/4")), "{err}");
            let read = load_shard(&shard).unwrap();
            assert_eq!(read.header.family, family);
            assert_eq!(read.header.params.seed, 17);
            assert_eq!(read.header.shard.to_string(), spec);
            shards.push(shard);
        }
        shards.shuffle(&mut rng);
        let merged = dir.path("merged.momd");
        let mut args = vec!["merge"];
        args.extend(shards.iter().map(|p| s(p)));
        let npy = dir.path("npy");
        args.extend(["--out", s(&merged), "--npy", s(&npy)]);
        ok(&args);
        let (a, b) = (
            std::fs::read(&whole).unwrap(),
            std::fs::read(&merged).unwrap(),
        );
        assert!(
            a == b,
            "{family}: merged dataset differs from the single run's"
        );
        let npy_whole = dir.path("npy-whole");
        ok(&[
            "generate",
            family,
            "--starts",
            starts,
            "--seed",
            "17",
            "--max-iter",
            "60",
            "--out",
            s(&dir.path("again.momd")),
            "--npy",
            s(&npy_whole),
        ]
        .into_iter()
        .chain(if family.contains("cartpole") {
            vec!["--per-start", "2", "--max-attempts", "4"]
        } else {
            vec![]
        })
        .collect::<Vec<_>>());
        for f in ["states.npy", "controls.npy", "x0s.npy"] {
            assert_eq!(
                std::fs::read(npy.join(f)).unwrap(),
                std::fs::read(npy_whole.join(f)).unwrap(),
                "{family}: {f}"
            );
        }
        // No checkpoint is left once the shards are written.
        assert!(
            dir.names().iter().all(|n| !n.contains("checkpoint")),
            "{:?}",
            dir.names()
        );
    }
}

/// Inside a SLURM job array (`--array=0-2`), `mom generate` without `--shard` writes the task's shard; a
/// resubmission of some tasks only (the array does not start at 0) is refused, naming the variable.
#[test]
fn slurm_array_variables_choose_the_shard() {
    let dir = TempDir::new("slurm");
    let run = |out: &Path, vars: &[(&str, &str)]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_mom"));
        c.args(generate_args(
            "paper-cartpole",
            "5",
            out,
            &["--threads", "1"],
        ));
        for v in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_COUNT",
            "SLURM_ARRAY_TASK_MIN",
            "SLURM_ARRAY_TASK_MAX",
        ] {
            c.env_remove(v);
        }
        c.envs(vars.iter().copied());
        let o = c.output().unwrap();
        (
            o.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let mut shards = Vec::new();
    for i in ["0", "1", "2"] {
        let out = dir.path(&format!("task-{i}"));
        let (code, err) = run(
            &out,
            &[
                ("SLURM_ARRAY_TASK_ID", i),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "2"),
            ],
        );
        assert_eq!(code, 0, "{err}");
        assert_eq!(
            load_shard(&out).unwrap().header.shard.to_string(),
            format!("{i}/3")
        );
        shards.push(out);
    }
    let whole = dir.path("whole.momd");
    ok(&generate_args(
        "paper-cartpole",
        "5",
        &whole,
        &["--threads", "1"],
    ));
    let merged = dir.path("merged.momd");
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(|p| s(p)));
    args.extend(["--out", s(&merged)]);
    ok(&args);
    assert!(std::fs::read(&whole).unwrap() == std::fs::read(&merged).unwrap());
    // `sbatch --array=2` (a rerun of task 2 alone): its task count 1 is not the shard count.
    let out = dir.path("rerun");
    let (code, err) = run(
        &out,
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
            ("SLURM_ARRAY_TASK_MIN", "2"),
            ("SLURM_ARRAY_TASK_MAX", "2"),
        ],
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("SLURM_ARRAY_TASK_MIN=2") && err.contains("--shard"),
        "{err}"
    );
    assert!(!out.exists());
    // An explicit --shard wins over the variables.
    let mut c = Command::new(env!("CARGO_BIN_EXE_mom"));
    c.args(generate_args(
        "paper-cartpole",
        "5",
        &out,
        &["--threads", "1", "--shard", "2/3"],
    ))
    .envs([
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "1"),
        ("SLURM_ARRAY_TASK_MIN", "2"),
        ("SLURM_ARRAY_TASK_MAX", "2"),
    ]);
    assert!(c.output().unwrap().status.success());
    assert!(std::fs::read(&out).unwrap() == std::fs::read(&shards[2]).unwrap());
}

/// A refused merge exits with code 2 and names the offending file and the reason; nothing is written.
#[test]
fn refused_merges_name_the_file_and_write_nothing() {
    let dir = TempDir::new("refused");
    let shard = |i: usize, seed: &str| {
        let out = dir.path(&format!("s{i}-seed{seed}.momshard"));
        let spec = format!("{i}/3");
        let mut args = generate_args(
            "paper-cartpole",
            "4",
            &out,
            &["--shard", &spec, "--threads", "1"],
        );
        let at = args.iter().position(|a| *a == "17").unwrap();
        args[at] = seed;
        ok(&args);
        out
    };
    let good: Vec<PathBuf> = (0..3).map(|i| shard(i, "17")).collect();
    let other = shard(2, "18");
    let out = dir.path("merged.momd");
    let merge = |files: &[&Path]| {
        let mut args = vec!["merge"];
        args.extend(files.iter().map(|p| s(p)));
        args.extend(["--out", s(&out)]);
        refused(&args)
    };
    let e = merge(&[&good[0], &good[1]]);
    assert!(e.contains("missing") && e.contains("2/3"), "{e}");
    let e = merge(&[&good[0], &good[1], &other]);
    assert!(
        e.contains("s2-seed18.momshard") && e.contains("seed 18 here, 17 there"),
        "{e}"
    );
    let e = merge(&[&good[0], &good[1], &good[2], &good[1]]);
    assert!(
        e.contains("s1-seed17.momshard") && e.contains("twice"),
        "{e}"
    );
    let mut bytes = std::fs::read(&good[2]).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x10;
    let corrupt = dir.path("corrupt.momshard");
    std::fs::write(&corrupt, &bytes).unwrap();
    let e = merge(&[&good[0], &good[1], &corrupt]);
    assert!(
        e.contains("corrupt.momshard") && e.contains("checksum"),
        "{e}"
    );
    let e = merge(&[&good[0], &good[1], &dir.path("absent.momshard")]);
    assert!(e.contains("absent.momshard"), "{e}");
    assert!(!out.exists());
    // The output may not be one of the shards; --npy is for the merge, not for a shard.
    let e = refused(&["merge", s(&good[0]), "--out", s(&good[0])]);
    assert!(e.contains("is one of the shards"), "{e}");
    let e = refused(&generate_args(
        "paper-cartpole",
        "4",
        &dir.path("x"),
        &["--shard", "0/2", "--npy", s(&dir.path("npy"))],
    ));
    assert!(e.contains("--npy") && e.contains("mom merge"), "{e}");
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_mom"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The starts in the checkpoint (0 while there is none); a checkpoint that exists always reads.
fn checkpointed(path: &Path) -> usize {
    if path.exists() {
        match load_checkpoint(path) {
            Ok(c) => c.starts.len(),
            // Renamed away between the test and the read: the run finished.
            Err(_) if !path.exists() => 0,
            Err(e) => panic!("a checkpoint that does not read: {e}"),
        }
    } else {
        0
    }
}

/// SIGKILL when the checkpoint holds at least `at_least` starts and then `jitter` has passed (at once for
/// 0); returns the starts the checkpoint held just before the kill. Panics if the run ends first.
fn kill_when(mut child: Child, checkpoint: &Path, at_least: usize, jitter: Duration) -> usize {
    let t = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                use std::io::Read;
                e.read_to_string(&mut err).unwrap();
            }
            panic!("the run ended ({status}) before the kill at {at_least} starts: {err}");
        }
        let n = checkpointed(checkpoint);
        if n >= at_least || t.elapsed() > Duration::from_secs(120) {
            std::thread::sleep(jitter);
            let n = checkpointed(checkpoint);
            child.kill().unwrap(); // SIGKILL
            child.wait().unwrap();
            return n;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// What stands in the folder after a kill: never the output; a checkpoint that reads; hidden
/// temporary files of interrupted checkpoint writes. Returns whether such a temporary file is there.
fn after_kill(dir: &TempDir, checkpoint: &Path) -> bool {
    let mut tmp = false;
    for n in dir.names() {
        assert!(n != "out", "a killed run left its output");
        if n.starts_with(".out.checkpoint.tmp-") {
            tmp = true;
        } else {
            assert!(
                n == "out.checkpoint" || n == "whole",
                "unexpected file {n} after a kill: {:?}",
                dir.names()
            );
        }
    }
    checkpointed(checkpoint);
    tmp
}

/// A run killed with SIGKILL several times (before its first checkpoint, after its first start, at two
/// random points with a random delay, so that some kills land during a checkpoint's write, and a few
/// starts before the end) and continued each time by the same command (with another thread count than the
/// reference) writes the dataset, or the shard, that an uninterrupted run writes, byte for byte; every
/// continuation keeps the checkpoint's starts.
#[test]
fn a_run_killed_at_several_points_resumes_to_the_same_bytes() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // The cart-pole with its default 10 solutions and 100 attempts per start (a few seconds), and shard
    // 1/2 of a quadrotor-maze run.
    let cases: [(&str, &[&str], usize); 2] = [
        (
            "paper-cartpole",
            &[
                "--starts",
                "40",
                "--per-start",
                "10",
                "--max-attempts",
                "100",
            ],
            40,
        ),
        ("quadrotor-maze", &["--starts", "40", "--shard", "1/2"], 20),
    ];
    for (family, sizes, n_total) in cases {
        let dir = TempDir::new(&format!("kill-{family}"));
        let command = |out: &Path, threads: &'static str| {
            let mut v: Vec<String> = ["generate", family, "--seed", "5", "--max-iter", "60"]
                .iter()
                .chain(sizes)
                .map(|a| a.to_string())
                .collect();
            v.extend(["--threads", threads, "--out", s(out)].map(String::from));
            v
        };
        let whole = dir.path("whole");
        let reference_args = command(&whole, "2");
        ok(&reference_args
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>());
        let reference = std::fs::read(&whole).unwrap();
        let out = dir.path("out");
        let checkpoint = dir.path("out.checkpoint");
        let mut args = command(&out, "1");
        args.extend(["--checkpoint-every", "0"].map(String::from));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let r1 = rng.random_range(2..n_total / 2);
        let r2 = rng.random_range(n_total / 2..n_total - 4);
        let plan = [
            (0, 0),
            (1, 0),
            (r1, rng.random_range(0..3000)),
            (r2, rng.random_range(0..3000)),
            (n_total - 4, 0),
        ];
        let mut last = 0;
        let mut kills_in_writes = 0;
        for (at_least, jitter_us) in plan {
            let n = kill_when(
                spawn(&args),
                &checkpoint,
                at_least,
                Duration::from_micros(jitter_us),
            );
            kills_in_writes += usize::from(after_kill(&dir, &checkpoint));
            let now = checkpointed(&checkpoint);
            assert!(
                now >= at_least && now >= n && now >= last,
                "{family}: checkpoint of {now} starts after a kill at {at_least} (had {last})"
            );
            last = now;
        }
        assert!(last >= n_total - 4, "{family}: {last} starts checkpointed");
        let err = ok(&args);
        assert!(err.contains("resuming from"), "{err}");
        assert!(
            std::fs::read(&out).unwrap() == reference,
            "{family}: the resumed output differs from the uninterrupted run's"
        );
        // The checkpoint and the temporary files of interrupted writes are gone.
        assert_eq!(
            dir.names(),
            vec!["out".to_owned(), "whole".to_owned()],
            "{family} ({kills_in_writes} kills during a write)"
        );
    }
}

/// A checkpoint of another run is neither resumed nor overwritten: the run is refused, naming it.
#[test]
fn a_checkpoint_of_another_run_is_refused_and_kept() {
    let dir = TempDir::new("other");
    let out = dir.path("out");
    let checkpoint = dir.path("out.checkpoint");
    let args = generate_args(
        "quadrotor-maze",
        "30",
        &out,
        &["--threads", "1", "--checkpoint-every", "0"],
    );
    assert!(kill_when(spawn(&args), &checkpoint, 1, Duration::ZERO) >= 1);
    let before = std::fs::read(&checkpoint).unwrap();
    let mut other = args.clone();
    let at = other.iter().position(|a| *a == "17").unwrap();
    other[at] = "18";
    let e = refused(&other);
    assert!(
        e.contains("out.checkpoint") && e.contains("another run") && e.contains("seed"),
        "{e}"
    );
    assert_eq!(std::fs::read(&checkpoint).unwrap(), before);
    assert!(!out.exists());
    // --no-checkpoint ignores it (and leaves it); the same run then resumes from it.
    let mut fresh = other.clone();
    fresh.retain(|a| *a != "--checkpoint-every" && *a != "0");
    fresh.push("--no-checkpoint");
    ok(&fresh);
    assert_eq!(std::fs::read(&checkpoint).unwrap(), before);
    let err = ok(&args);
    assert!(err.contains("resuming from"), "{err}");
    assert!(!checkpoint.exists());
}
