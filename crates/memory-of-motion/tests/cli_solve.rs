//! `mom solve` end to end: results as Crocoddyl's on oracle cases (`--crocoddyl`), clear errors with exit code 2.

mod common;
use common::mom;

use std::process::Command;

use serde_json::Value;

fn solve_json(args: &[&str]) -> Value {
    let (code, out, err) = mom(args);
    assert_eq!(code, 0, "stderr: {err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn paper_cartpole_cold_start_matches_crocoddyl() {
    // Oracle case rand0_cold: 10 iterations, cost 279.80838871773614.
    let v = solve_json(&[
        "solve",
        "--problem",
        "paper-cartpole",
        "--x0",
        "-0.5453279550656607,-1.1513413075988739,1.1894618293309365,0.5537203787921494",
        "--crocoddyl",
        "--json",
    ]);
    assert_eq!(v["converged"], true);
    assert_eq!(v["iterations"], 10);
    let cost = v["cost"].as_f64().unwrap();
    assert!((cost - 279.80838871773614).abs() < 1e-8 * 279.8);
    assert_eq!(v["xs"].as_array().unwrap().len(), 50);
    assert_eq!(v["us"].as_array().unwrap().len(), 49);
    assert_eq!(v["reason"], "converged");
}

#[test]
fn paper_quadrotor_hover_start_matches_crocoddyl() {
    // Oracle case quad0_cold: 83 iterations, cost 17.482446127403144.
    let v = solve_json(&[
        "solve",
        "--problem",
        "paper-quadrotor",
        "--x0",
        "-1.4167182101590865,-2.1015502286475156,-1.4497884236529934,0,0,0,0,0,0,0,0,0",
        "--crocoddyl",
        "--json",
    ]);
    assert_eq!(v["iterations"], 83);
    let cost = v["cost"].as_f64().unwrap();
    assert!((cost - 17.482446127403144).abs() < 1e-8 * 17.5);
}

#[test]
fn control_guess_is_rolled_out_and_feasible() {
    // The zero-start case seed 0 with its random controls: 44 iterations, cost 1.1772644194807738.
    let us = "[1.369616873214543, -2.302132862361297, -4.590264760638053, -4.834723644714709, 3.1327023920027237, 4.127555772777217, 1.066357757671799, 2.294965609839984, 0.4362499146542289, 4.350724237877682, 3.158535541215322, -4.9726149982985195, 3.574042765875694, -4.664144246945357, 2.29655446429944, -3.24344379397441, 3.631789223498865, 0.41461220249091735, -2.002881094626152, -0.773127788023416, -4.71680328854537, -3.757167235004361, 1.706244146936303, 1.4718951157425009, 1.1538511148125385, -1.1632244573811654, 4.972099357892111, 4.808353387762301, 1.8554198448069474, 1.504592762678163, 1.8844673057094008, -1.1107857602089624, -3.6490349497758876, 2.214883401940817, 0.25354322475725866, -1.8975812444104436, -0.14164641168210945, 3.894878343490003, 4.340435159562496, -1.4220480329092977, 0.7152983072976093, -1.7813060892405783, 0.9430003019969675, -1.6208877449286674, -1.0838099947183877, 3.902743520047924, -2.7284240646662026, 1.2318714468604242, -4.159846564176152]";
    let dir = std::env::temp_dir().join(format!("mom-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("init.json");
    std::fs::write(&path, format!("{{\"us\": {us}}}")).unwrap();
    let v = solve_json(&[
        "solve",
        "--problem",
        "paper-cartpole",
        "--x0",
        "0,0,0,0",
        "--init",
        path.to_str().unwrap(),
        "--crocoddyl",
        "--json",
    ]);
    assert_eq!(v["iterations"], 44);
    assert!((v["cost"].as_f64().unwrap() - 1.1772644194807738).abs() < 1e-8);
    // The same controls with the cold states: an infeasible warm start still converges.
    let xs = vec!["[0,0,0,0]"; 50].join(",");
    std::fs::write(&path, format!("{{\"us\": {us}, \"xs\": [{xs}]}}")).unwrap();
    let v = solve_json(&[
        "solve",
        "--problem",
        "paper-cartpole",
        "--x0",
        "0,0,0,0",
        "--init",
        path.to_str().unwrap(),
        "--crocoddyl",
        "--json",
    ]);
    assert_eq!(v["converged"], true);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_solver_variant_runs() {
    for solver in ["boxfddp", "boxddp", "fddp", "ddp"] {
        let v = solve_json(&[
            "solve",
            "--problem",
            "paper-cartpole",
            "--x0",
            "0.1,0.2,0,0",
            "--solver",
            solver,
            "--max-iter",
            "50",
            "--json",
        ]);
        assert!(v["iterations"].as_u64().unwrap() <= 50, "{solver}");
        assert!(v["reason"].is_string());
    }
}

#[test]
fn iteration_limit_gives_converged_false_with_reason() {
    let v = solve_json(&[
        "solve",
        "--problem",
        "paper-quadrotor",
        "--x0",
        "-1,-2,-1,0,0,0,0,0,0,0,0,0",
        "--max-iter",
        "3",
        "--json",
    ]);
    assert_eq!(v["converged"], false);
    assert_eq!(v["iterations"], 3);
    assert_eq!(v["reason"], "max_iterations");
}

#[test]
fn bad_input_is_a_clear_error_with_exit_code_2() {
    let dir = std::env::temp_dir().join(format!("mom-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad_json = dir.join("bad.json");
    std::fs::write(&bad_json, "{\"us\": [1, 2").unwrap();
    let short = dir.join("short.json");
    std::fs::write(&short, "{\"us\": [[1.0], [2.0]]}").unwrap();
    let nan_guess = dir.join("nan.json");
    std::fs::write(
        &nan_guess,
        format!("{{\"us\": [{}]}}", vec!["NaN"; 49].join(",")),
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["solve", "--problem", "paper-cartpole", "--x0", "0,0,0"],
            "4 states",
        ),
        (
            vec!["solve", "--problem", "paper-cartpole", "--x0", "0,nan,0,0"],
            "x0[1] is not finite",
        ),
        (
            vec!["solve", "--problem", "paper-cartpole", "--x0", "0,inf,0,0"],
            "not finite",
        ),
        (
            vec!["solve", "--problem", "paper-cartpole", "--x0", "0,abc,0,0"],
            "not a number",
        ),
        (
            vec!["solve", "--problem", "moon-lander", "--x0", "0"],
            "invalid value",
        ),
        (
            vec![
                "solve",
                "--problem",
                "paper-cartpole",
                "--x0",
                "0,0,0,0",
                "--solver",
                "ilqr",
            ],
            "invalid value",
        ),
        (
            vec![
                "solve",
                "--problem",
                "paper-cartpole",
                "--x0",
                "0,0,0,0",
                "--u-lb",
                "5",
                "--u-ub",
                "1",
            ],
            "lower bound 5 is not <= upper bound 1",
        ),
        (
            vec![
                "solve",
                "--problem",
                "paper-cartpole",
                "--x0",
                "0,0,0,0",
                "--init",
                bad_json.to_str().unwrap(),
            ],
            "not valid JSON",
        ),
        (
            vec![
                "solve",
                "--problem",
                "paper-cartpole",
                "--x0",
                "0,0,0,0",
                "--init",
                short.to_str().unwrap(),
            ],
            "number of controls",
        ),
        (
            vec![
                "solve",
                "--problem",
                "paper-cartpole",
                "--x0",
                "0,0,0,0",
                "--init",
                nan_guess.to_str().unwrap(),
            ],
            "a guess must be finite",
        ),
        (
            vec![
                "solve",
                "--problem",
                "paper-cartpole",
                "--x0",
                "0,0,0,0",
                "--init",
                "/nonexistent/guess.json",
            ],
            "No such file",
        ),
        (
            vec![
                "solve",
                "--problem",
                "paper-cartpole",
                "--x0",
                "0,0,0,0",
                "--max-iter",
                "0",
            ],
            "at least 1",
        ),
    ];
    for (args, needle) in cases {
        let (code, _, err) = mom(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: `{err}` lacks `{needle}`");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn interrupted_generation_leaves_no_file_behind() {
    let dir = std::env::temp_dir().join(format!("mom-interrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("big.momd");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mom"))
        .args([
            "generate",
            "cartpole",
            "--starts",
            "100000",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    child.kill().unwrap();
    child.wait().unwrap();
    let entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(Result::ok)
        .collect();
    assert!(
        entries.is_empty(),
        "left behind: {:?}",
        entries.iter().map(|e| e.file_name()).collect::<Vec<_>>()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn generate_twice_gives_identical_bytes_and_npy_files() {
    let dir = std::env::temp_dir().join(format!("mom-gen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("zero.momd");
    let (out_s, dir_s) = (out.to_str().unwrap(), dir.to_str().unwrap());
    let args = [
        "generate",
        "cartpole",
        "--zero-start",
        "--starts",
        "2",
        "--per-start",
        "1",
        "--seed",
        "3",
        "--out",
        out_s,
    ];
    let (code, _, err) = mom(&[&args[..], &["--npy", dir_s]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(out.exists() && dir.join("states.npy").exists() && dir.join("controls.npy").exists());
    let first = std::fs::read(&out).unwrap();
    let (code, _, err) = mom(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), first, "same seed, same bytes");
    std::fs::remove_dir_all(&dir).unwrap();
}
