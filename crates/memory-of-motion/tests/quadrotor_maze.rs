//! The maze family: collision-free RRT-Connect guesses, clear refusals, accepted solutions that reach the goal.

use memory_of_motion::families::QuadrotorMazeFamily;
use memory_of_motion::rrt_connect::{edge_free, resample, rrt_connect, shortcut};
use memory_of_motion::{GenerationParams, MomError, NoProgress, ProblemFamily, generate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn planned_paths_are_collision_free_at_a_fine_resolution() {
    let sc = QuadrotorMazeFamily::default();
    let free = |q: &[f64; 3]| sc.position_free(q);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..5 {
        let x0 = sc.sample_start(&mut rng);
        let start = [x0[0], x0[1], x0[2]];
        assert!(free(&start));
        let path = rrt_connect(start, [1.75, 1.75, 1.75], &free, &sc.rrt, &mut rng).unwrap();
        let path = shortcut(&path, &free, &sc.rrt, &mut rng);
        // 1 cm checks: far finer than the 0.4 m capsule radius.
        for w in path.windows(2) {
            assert!(edge_free(&w[0], &w[1], 0.01, &free));
        }
        let knots = resample(&path, 50);
        for w in knots.windows(2) {
            assert!(edge_free(&w[0], &w[1], 0.01, &free));
        }
    }
}

#[test]
fn a_start_inside_an_obstacle_is_refused() {
    let sc = QuadrotorMazeFamily::default();
    let mut x0 = vec![0.0; 12];
    x0[0] = -2.0; // on the x capsule
    let err = sc.problem(&x0).unwrap_err();
    assert!(
        matches!(err, MomError::StartInCollision { position } if position[0] == -2.0),
        "{err}"
    );
    assert!(sc.problem(&[0.0; 3]).is_err());
}

#[test]
fn an_unreachable_goal_is_a_recorded_rejection() {
    let mut sc = QuadrotorMazeFamily::default();
    sc.rrt.max_samples = 3;
    // A goal inside an obstacle: the planner refuses, the attempt is rejected, nothing panics or hangs.
    sc.task.quadrotor.goal[..3].copy_from_slice(&[0.0, 0.0, 0.0]);
    let params = GenerationParams {
        n_starts: 2,
        solutions_per_start: 1,
        max_attempts_per_start: 2,
        max_iter: 50,
        seed: 1,
        threads: 1,
    };
    let ds = generate(&sc, &params, &NoProgress).unwrap();
    assert_eq!(ds.len(), 0);
    assert_eq!(ds.n_attempts, 4);
}

#[test]
fn generated_solutions_reach_the_goal_without_collision() {
    let sc = QuadrotorMazeFamily::default();
    let params = GenerationParams {
        n_starts: 4,
        solutions_per_start: 1,
        max_attempts_per_start: 1,
        max_iter: 1000,
        seed: 5,
        threads: 2,
    };
    let ds = generate(&sc, &params, &NoProgress).unwrap();
    assert!(ds.len() >= 3, "only {} of 4 accepted", ds.len());
    let maze = dynamics::Maze::paper();
    for i in 0..ds.len() {
        let xs = ds.states_of(i);
        let last = &xs[xs.len() - 12..];
        let err = ((last[0] - 1.75f64).powi(2)
            + (last[1] - 1.75f64).powi(2)
            + (last[2] - 1.75f64).powi(2))
        .sqrt();
        assert!(err <= 0.02, "solution {i} ends {err} m from the goal");
        for k in xs.chunks(12) {
            assert!(!maze.collides([k[0], k[1], k[2]], [k[3], k[4], k[5]]));
        }
        assert!(ds.controls_of(i).iter().all(|&u| u <= 5.1));
    }
}

/// The authors' formulation is a recorded setting: datasets generated under it say so and rebuild it;
/// datasets of the project's maze record nothing new (their bytes are unchanged).
#[test]
fn the_authors_formulation_is_recorded_and_rebuilt_from_a_dataset() {
    use memory_of_motion::Registry;
    use memory_of_motion::families::{Formulation, authors_solver_params};
    let exact = QuadrotorMazeFamily::default();
    assert!(!exact.settings().unwrap().contains("formulation"));
    assert!(exact.solver_params().is_none());
    let authors = QuadrotorMazeFamily::authors();
    let settings = authors.settings().unwrap();
    assert!(
        settings.contains("\"formulation\":\"authors\""),
        "{settings}"
    );
    assert_eq!(authors.solver_params(), Some(authors_solver_params()));
    assert!(authors.description().contains("authors' formulation"));
    assert_eq!(
        authors.maze.attitude(),
        dynamics::AttitudeConvention::Zyx,
        "the authors' body is posed by the floating base's RPY joints"
    );
    assert_eq!(
        authors.task.collision_jacobian,
        dynamics::CollisionJacobian::Exotica
    );
    assert!(authors.task.exotica_control_jacobian);
    // Switching back gives the project's maze again.
    let back = QuadrotorMazeFamily::authors().with_formulation(Formulation::Exact);
    assert_eq!(back.settings().unwrap(), exact.settings().unwrap());
    assert_eq!(
        back.task.collision_jacobian,
        dynamics::CollisionJacobian::Exact
    );

    let params = GenerationParams {
        n_starts: 3,
        solutions_per_start: 1,
        max_attempts_per_start: 1,
        max_iter: 1000,
        seed: 5,
        threads: 1,
    };
    let ds = generate(&authors, &params, &NoProgress).unwrap();
    assert_eq!(ds.family_settings, settings);
    let rebuilt = Registry::builtin().family_of(&ds).unwrap();
    assert_eq!(rebuilt.settings().unwrap(), settings);
    assert_eq!(rebuilt.solver_params(), Some(authors_solver_params()));
    // An unknown formulation is a clear error.
    let bad = settings.replace("\"authors\"", "\"exotic\"");
    let err = Registry::builtin()
        .build("quadrotor-maze", &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("exotic"), "{err}");
}

/// EXOTica's BoxFDDP settings of the authors' `quadrotor_maze.xml`.
#[test]
fn the_authors_solver_settings_are_exoticas() {
    let p = memory_of_motion::families::authors_solver_params();
    assert_eq!(p.init_reg, Some(0.1));
    assert_eq!(p.alphas.len(), 11);
    assert_eq!(p.alphas[0], 1.0);
    assert!((p.alphas[10] - 1e-3).abs() < 1e-15);
    assert!((p.alphas[1] - 10f64.powf(-0.3)).abs() < 1e-15);
    assert_eq!((p.th_stop, p.th_grad, p.max_iter), (1e-5, 1e-5, 1000));
    assert!(p.check().is_ok());
}
