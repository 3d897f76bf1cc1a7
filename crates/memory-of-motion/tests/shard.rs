//! Issue 20, the library: shards of a generation run merge into the dataset one process writes, byte for
//! byte; refused merges name the file and the reason; checkpoints resume to the same bytes and a
//! checkpoint of another run is refused, untouched.

use std::path::{Path, PathBuf};

use memory_of_motion::shard::{
    decode_shard, encode_shard, load_checkpoint, load_shard, remove_checkpoint, save_checkpoint,
    save_shard,
};
use memory_of_motion::{
    CheckpointOptions, Family, GenerationParams, MomError, NoProgress, Shard, ShardSpec,
    dataset_file, generate, generate_shard, generate_shard_resumable, merge, merge_files,
};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let p = std::env::temp_dir().join(format!("mom-shard-{}-{name}", std::process::id()));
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

fn family(name: &str) -> Family {
    name.parse().unwrap()
}

fn params(n_starts: usize, seed: u64) -> GenerationParams {
    GenerationParams {
        n_starts,
        solutions_per_start: 2,
        max_attempts_per_start: 3,
        max_iter: 40,
        seed,
        threads: 2,
    }
}

fn shards_of(f: &Family, p: &GenerationParams, count: usize) -> Vec<Shard> {
    (0..count)
        .map(|i| generate_shard(&**f, p, ShardSpec::new(i, count).unwrap(), &NoProgress).unwrap())
        .collect()
}

fn named(shards: Vec<Shard>) -> Vec<(PathBuf, Shard)> {
    shards
        .into_iter()
        .map(|s| {
            (
                PathBuf::from(format!("shard-{}", s.header.shard.index())),
                s,
            )
        })
        .collect()
}

#[test]
fn shard_ranges_partition_the_starts_in_order() {
    for n in 0..40 {
        for count in 1..=12 {
            let mut next = 0;
            for i in 0..count {
                let r = ShardSpec::new(i, count).unwrap().range(n);
                assert_eq!(r.start, next, "n {n} shard {i}/{count}");
                assert!(r.len() == n / count || r.len() == n / count + 1);
                next = r.end;
            }
            assert_eq!(next, n);
        }
    }
    let big = ShardSpec::new(3, 7).unwrap().range(usize::MAX);
    assert!(big.start < big.end);
}

#[test]
fn shard_specs_parse_and_refuse_clearly() {
    assert_eq!("0/1".parse::<ShardSpec>().unwrap(), ShardSpec::whole());
    assert_eq!(
        " 3 / 8 ".parse::<ShardSpec>().unwrap(),
        ShardSpec::new(3, 8).unwrap()
    );
    for (bad, says) in [
        ("4/4", "below the count"),
        ("0/0", "at least 1"),
        ("3", "expected I/N"),
        ("-1/4", "index"),
        ("a/4", "index"),
        ("1/b", "count"),
        ("1/99999999999", "maximum"),
    ] {
        let e = bad.parse::<ShardSpec>().unwrap_err();
        assert!(matches!(e, MomError::BadShardSpec { .. }), "{bad}: {e}");
        let m = e.to_string();
        assert!(m.contains(says) && m.contains(bad.trim()), "{bad}: {m}");
    }
}

#[test]
fn slurm_variables_give_the_shard_or_a_clear_error() {
    let vars = |v: Vec<(&'static str, &'static str)>| {
        move |n: &str| v.iter().find(|(k, _)| *k == n).map(|(_, x)| x.to_string())
    };
    let ok = ShardSpec::from_slurm_vars(vars(vec![
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
    ]))
    .unwrap();
    assert_eq!(ok, Some(ShardSpec::new(2, 4).unwrap()));
    assert_eq!(ShardSpec::from_slurm_vars(vars(vec![])).unwrap(), None);
    for (v, names) in [
        (vec![("SLURM_ARRAY_TASK_ID", "2")], "SLURM_ARRAY_TASK_ID"),
        (
            vec![("SLURM_ARRAY_TASK_COUNT", "2")],
            "SLURM_ARRAY_TASK_COUNT",
        ),
        (
            vec![
                ("SLURM_ARRAY_TASK_ID", "x"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ],
            "SLURM_ARRAY_TASK_ID=x",
        ),
        (
            vec![
                ("SLURM_ARRAY_TASK_ID", "4"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
            ],
            "SLURM_ARRAY_TASK_ID=4",
        ),
        (
            vec![
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
                ("SLURM_ARRAY_TASK_MIN", "3"),
                ("SLURM_ARRAY_TASK_MAX", "7"),
            ],
            "SLURM_ARRAY_TASK_MIN=3",
        ),
        (
            vec![
                ("SLURM_ARRAY_TASK_ID", "0"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
                ("SLURM_ARRAY_TASK_MAX", "6"),
            ],
            "SLURM_ARRAY_TASK_MAX=6",
        ),
    ] {
        let e = ShardSpec::from_slurm_vars(vars(v)).unwrap_err();
        assert!(matches!(e, MomError::BadEnvironment { .. }), "{e}");
        assert!(e.to_string().contains(names), "{e}");
    }
}

/// For random start counts and every shard count 1..=5 (and one beyond the start count), the merge of
/// the shards, given in a random order, is the generated dataset, byte for byte.
fn merge_equals_generate(name: &str, cases: usize, seed: u64) {
    let f = family(name);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for case in 0..cases {
        let n = rng.random_range(3..=7usize);
        let mut p = params(n, rng.random_range(0..1000u64));
        p.threads = rng.random_range(1..=2usize);
        let whole = dataset_file::encode(&generate(&*f, &p, &NoProgress).unwrap()).unwrap();
        for count in (1..=5).chain([n + 2]) {
            let mut shards = named(shards_of(&f, &p, count));
            shards.shuffle(&mut rng);
            let merged = merge(shards).unwrap();
            assert_eq!(
                dataset_file::encode(&merged).unwrap(),
                whole,
                "{name} case {case}: {n} starts, {count} shards"
            );
        }
    }
}

#[test]
fn merge_of_any_sharding_equals_generate_byte_for_byte_cartpole() {
    merge_equals_generate("paper-cartpole", 2, 1);
    merge_equals_generate("crocoddyl-cartpole", 1, 2);
}

/// The quadrotor maze (planner guesses, a 12-D state): 4 shards and 3 shards of a 6-start run, given in
/// a random order, merge into the generated dataset, byte for byte.
#[test]
fn merge_of_four_shards_equals_generate_byte_for_byte_quadrotor() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for name in ["quadrotor-maze", "paper-quadrotor"] {
        let f = family(name);
        let mut p = params(6, 11);
        p.solutions_per_start = 1;
        p.max_attempts_per_start = 2;
        p.max_iter = 100;
        let whole_ds = generate(&*f, &p, &NoProgress).unwrap();
        assert!(!whole_ds.is_empty(), "{name}: no solution");
        let whole = dataset_file::encode(&whole_ds).unwrap();
        for count in [4, 3] {
            let mut shards = named(shards_of(&f, &p, count));
            shards.shuffle(&mut rng);
            let merged = merge(shards).unwrap();
            assert_eq!(
                dataset_file::encode(&merged).unwrap(),
                whole,
                "{name}: {count} shards"
            );
        }
    }
}

#[test]
fn shard_files_round_trip_and_merge_from_files() {
    let dir = TempDir::new("files");
    let f = family("paper-cartpole");
    let p = params(5, 3);
    let whole = dataset_file::encode(&generate(&*f, &p, &NoProgress).unwrap()).unwrap();
    let mut paths = Vec::new();
    for s in shards_of(&f, &p, 3) {
        let path = dir.path(&format!("s{}.momshard", s.header.shard.index()));
        save_shard(&path, &s).unwrap();
        assert_eq!(load_shard(&path).unwrap(), s);
        paths.push(path);
    }
    paths.reverse();
    assert_eq!(
        dataset_file::encode(&merge_files(&paths).unwrap()).unwrap(),
        whole
    );
    // No temporary file is left beside them.
    let names: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 3, "{names:?}");
}

fn refused(paths: &[PathBuf]) -> String {
    merge_files(paths).unwrap_err().to_string()
}

#[test]
fn refused_merges_name_the_file_and_the_reason() {
    let dir = TempDir::new("refused");
    let f = family("paper-cartpole");
    let p = params(4, 5);
    let write = |name: &str, s: &Shard| {
        let path = dir.path(name);
        save_shard(&path, s).unwrap();
        path
    };
    let shards = shards_of(&f, &p, 3);
    let good: Vec<PathBuf> = shards
        .iter()
        .enumerate()
        .map(|(i, s)| write(&format!("good{i}.shard"), s))
        .collect();

    // Missing: names the shard.
    let e = refused(&good[..2]);
    assert!(e.contains("missing") && e.contains("2/3"), "{e}");
    // Duplicated: names both files.
    let dup = write("dup.shard", &shards[1]);
    let e = refused(&[
        good[0].clone(),
        good[1].clone(),
        dup.clone(),
        good[2].clone(),
    ]);
    assert!(
        e.contains("dup.shard") && e.contains("good1.shard") && e.contains("twice"),
        "{e}"
    );
    // The same file twice.
    let e = refused(&[good[0].clone(), good[1].clone(), good[1].clone()]);
    assert!(e.contains("good1.shard") && e.contains("twice"), "{e}");
    // Another seed, another iteration limit, another family, another shard count.
    let other_seed = write(
        "seed.shard",
        &generate_shard(
            &*f,
            &params(4, 6),
            ShardSpec::new(2, 3).unwrap(),
            &NoProgress,
        )
        .unwrap(),
    );
    let e = refused(&[good[0].clone(), good[1].clone(), other_seed]);
    assert!(
        e.contains("seed.shard") && e.contains("seed 6 here, 5 there"),
        "{e}"
    );
    let mut p_iter = params(4, 5);
    p_iter.max_iter = 41;
    let other_iter = write(
        "iter.shard",
        &generate_shard(&*f, &p_iter, ShardSpec::new(2, 3).unwrap(), &NoProgress).unwrap(),
    );
    let e = refused(&[good[0].clone(), good[1].clone(), other_iter]);
    assert!(
        e.contains("iter.shard") && e.contains("iteration limit 41"),
        "{e}"
    );
    let other_family = write(
        "family.shard",
        &generate_shard(
            &*family("crocoddyl-cartpole"),
            &p,
            ShardSpec::new(2, 3).unwrap(),
            &NoProgress,
        )
        .unwrap(),
    );
    let e = refused(&[good[0].clone(), good[1].clone(), other_family]);
    assert!(
        e.contains("family.shard") && e.contains("family crocoddyl-cartpole"),
        "{e}"
    );
    let other_count = write(
        "count.shard",
        &generate_shard(&*f, &p, ShardSpec::new(2, 4).unwrap(), &NoProgress).unwrap(),
    );
    let e = refused(&[good[0].clone(), good[1].clone(), other_count]);
    assert!(
        e.contains("count.shard") && e.contains("shard count 4 here, 3 there"),
        "{e}"
    );
    // A different thread count is the same run.
    let mut p_threads = p.clone();
    p_threads.threads = 1;
    let threads = write(
        "threads.shard",
        &generate_shard(&*f, &p_threads, ShardSpec::new(2, 3).unwrap(), &NoProgress).unwrap(),
    );
    merge_files(&[good[0].clone(), good[1].clone(), threads]).unwrap();

    // Corrupt (one byte flipped), truncated, absent, another version, a dataset file.
    let bytes = std::fs::read(&good[2]).unwrap();
    let mut flipped = bytes.clone();
    let last = flipped.len() - 1;
    flipped[last] ^= 1;
    let corrupt = dir.path("corrupt.shard");
    std::fs::write(&corrupt, &flipped).unwrap();
    let e = refused(&[good[0].clone(), good[1].clone(), corrupt]);
    assert!(e.contains("corrupt.shard") && e.contains("checksum"), "{e}");
    let truncated = dir.path("truncated.shard");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let e = refused(&[good[0].clone(), truncated]);
    assert!(
        e.contains("truncated.shard") && e.contains("truncated"),
        "{e}"
    );
    let e = refused(&[good[0].clone(), dir.path("absent.shard")]);
    assert!(e.contains("absent.shard"), "{e}");
    let mut v2 = bytes.clone();
    v2[8..12].copy_from_slice(&2u32.to_le_bytes());
    let version = dir.path("version.shard");
    std::fs::write(&version, &v2).unwrap();
    let e = refused(&[good[0].clone(), version]);
    assert!(
        e.contains("version.shard") && e.contains("shard format version 2"),
        "{e}"
    );
    let ds = dir.path("data.momd");
    dataset_file::save(&ds, &generate(&*f, &p, &NoProgress).unwrap()).unwrap();
    let e = refused(&[good[0].clone(), ds]);
    assert!(
        e.contains("data.momd") && e.contains("a dataset file, not"),
        "{e}"
    );
    assert!(refused(&[]).contains("no shards"));
}

#[test]
fn an_incomplete_shard_is_neither_saved_nor_read_nor_merged() {
    let f = family("paper-cartpole");
    let p = params(4, 7);
    let mut s = generate_shard(&*f, &p, ShardSpec::new(0, 1).unwrap(), &NoProgress).unwrap();
    s.starts.pop();
    let e = save_shard(Path::new("/nonexistent/x"), &s).unwrap_err();
    assert!(e.to_string().contains("incomplete"), "{e}");
    let bytes = encode_shard(&s).unwrap();
    let e = decode_shard(Path::new("part.shard"), &bytes).unwrap_err();
    assert!(e.to_string().contains("part.shard") && e.to_string().contains("incomplete"));
    let e = merge(vec![("part.shard".into(), s)]).unwrap_err();
    assert!(e.to_string().contains("part.shard") && e.to_string().contains("incomplete"));
}

#[test]
fn a_checkpoint_resumes_to_the_same_shard_and_another_runs_is_refused_untouched() {
    let dir = TempDir::new("checkpoint");
    let f = family("paper-cartpole");
    let p = params(6, 8);
    let spec = ShardSpec::new(1, 2).unwrap();
    let full = generate_shard(&*f, &p, spec, &NoProgress).unwrap();
    let c = CheckpointOptions {
        path: dir.path("run.checkpoint"),
        every: std::time::Duration::ZERO,
    };
    // Every subset of finished starts resumes to the same bytes (with another thread count too).
    for keep in [vec![], vec![0], vec![1, 2], vec![0, 1, 2]] {
        let mut partial = full.clone();
        partial.starts = keep.iter().map(|&k| full.starts[k].clone()).collect();
        save_checkpoint(&c.path, &partial).unwrap();
        assert_eq!(load_checkpoint(&c.path).unwrap(), partial);
        let mut q = p.clone();
        q.threads = 1;
        let resumed = generate_shard_resumable(&*f, &q, spec, &NoProgress, Some(&c)).unwrap();
        assert_eq!(
            encode_shard(&resumed).unwrap(),
            encode_shard(&full).unwrap(),
            "kept {keep:?}"
        );
        // The run wrote its checkpoint as it went (interval 0): all its starts.
        assert_eq!(
            load_checkpoint(&c.path).unwrap().starts.len(),
            full.starts.len()
        );
    }
    remove_checkpoint(&c.path).unwrap();
    assert!(!c.path.exists());

    // A checkpoint of another seed, another shard, or a corrupt one: refused, left as it is.
    let mut other = generate_shard(&*f, &params(6, 9), spec, &NoProgress).unwrap();
    other.starts.truncate(1);
    save_checkpoint(&c.path, &other).unwrap();
    let before = std::fs::read(&c.path).unwrap();
    let e = generate_shard_resumable(&*f, &p, spec, &NoProgress, Some(&c)).unwrap_err();
    assert!(matches!(e, MomError::CheckpointMismatch { .. }), "{e}");
    assert!(
        e.to_string().contains("run.checkpoint") && e.to_string().contains("seed 9"),
        "{e}"
    );
    assert_eq!(std::fs::read(&c.path).unwrap(), before);
    let e = generate_shard_resumable(
        &*f,
        &p,
        ShardSpec::new(0, 2).unwrap(),
        &NoProgress,
        Some(&c),
    )
    .unwrap_err();
    assert!(e.to_string().contains("seed"), "{e}");
    let mut same_run_other_shard = full.clone();
    same_run_other_shard.starts.clear();
    save_checkpoint(&c.path, &same_run_other_shard).unwrap();
    let e = generate_shard_resumable(
        &*f,
        &p,
        ShardSpec::new(0, 2).unwrap(),
        &NoProgress,
        Some(&c),
    )
    .unwrap_err();
    assert!(e.to_string().contains("shard 1/2"), "{e}");
    let mut junk = std::fs::read(&c.path).unwrap();
    let last = junk.len() - 1;
    junk[last] ^= 0xff;
    std::fs::write(&c.path, &junk).unwrap();
    let e = generate_shard_resumable(&*f, &p, spec, &NoProgress, Some(&c)).unwrap_err();
    assert!(e.to_string().contains("run.checkpoint"), "{e}");
    assert_eq!(std::fs::read(&c.path).unwrap(), junk);
    // A shard file is not a checkpoint.
    save_shard(&c.path, &full).unwrap();
    let e = load_checkpoint(&c.path).unwrap_err();
    assert!(e.to_string().contains("a shard file, not"), "{e}");
}

#[test]
fn a_run_of_more_starts_than_a_dataset_can_number_is_refused_before_any_work() {
    let f = family("paper-cartpole");
    let p = params(u32::MAX as usize + 1, 1);
    let e = generate_shard(&*f, &p, ShardSpec::new(0, 1 << 20).unwrap(), &NoProgress).unwrap_err();
    assert!(
        matches!(
            e,
            MomError::InvalidParam {
                name: "n_starts",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("4294967295"), "{e}");
}
