//! The state warm start (multiple shooting with gaps, as crocoddyl's FDDP).
//!
//! On an LQ problem the gap-carrying backward pass is the exact Newton step of the
//! multiple-shooting problem: from any state and control guess, one full step lands on the
//! Riccati optimum (which single shooting also reaches in one step from its rollout), and
//! the expected-reduction model predicts that step's cost change exactly.

use ilqr::testing::{default_subject_arm, rng, uniform};
use ilqr::{ControlBounds, Cost, CostWeights, Dynamics, Ilqr, LinearModel, QuadraticCost, Settings, Status};
use nalgebra::{Matrix2, Matrix4, SVector, Vector2, Vector4};

fn lq() -> (LinearModel<4, 2>, QuadraticCost<4, 2>, Vector4<f64>) {
    let dt = 0.01;
    let model = ilqr::testing::coupled_double_integrators(dt);
    let w = CostWeights::<4, 2> {
        r: Matrix2::new(0.5, 0.1, 0.1, 0.3),
        q: Matrix4::from_diagonal(&Vector4::new(2.0, 1.0, 0.1, 0.2)),
        qf: Matrix4::from_diagonal(&Vector4::new(50.0, 40.0, 5.0, 5.0)),
        x_ref: Vector4::new(0.2, -0.1, 0.0, 0.0),
        x_target: Vector4::new(1.0, -0.5, 0.0, 0.0),
        u_ref: Vector2::new(0.1, 0.0),
        ..Default::default()
    };
    (model, QuadraticCost::new(w, None).unwrap(), Vector4::new(0.3, 0.4, -1.0, 0.5))
}

fn guess<const N: usize>(seed: u64, len: usize, scale: f64) -> Vec<SVector<f64, N>> {
    let mut r = rng(seed);
    (0..len).map(|_| uniform::<N>(&mut r, &[-scale; N], &[scale; N])).collect()
}

fn price<M: Dynamics<4, 2>, C: Cost<4, 2>>(cost: &C, dt: f64, x: &[SVector<f64, 4>], u: &[SVector<f64, 2>]) -> f64 {
    let run: f64 = x.iter().zip(u).map(|(x, u)| cost.running(x, u, dt)).sum();
    run + cost.terminal(&x[u.len()])
}

fn assert_is_a_rollout<M: Dynamics<4, 2>>(model: &M, dt: f64, x0: &Vector4<f64>, x: &[Vector4<f64>], u: &[Vector2<f64>]) {
    assert_eq!(x[0], *x0);
    for t in 0..u.len() {
        assert_eq!(x[t + 1], model.step(&x[t], &u[t], dt), "knot {}", t + 1);
    }
}

#[test]
fn lq_from_any_state_guess_one_full_step_is_the_riccati_optimum() {
    let (model, cost, x0) = lq();
    let (dt, n) = (0.01, 120);
    let mut single = Ilqr::new(model, cost, n, dt, ControlBounds::unbounded(), Settings::default()).unwrap();
    let reference = single.solve(&x0, None).unwrap().clone();
    assert_eq!(reference.iterations, 1);

    let (xs, us) = (guess::<4>(1, n + 1, 3.0), guess::<2>(2, n, 5.0));
    let start_cost = price::<LinearModel<4, 2>, _>(&cost, dt, &xs, &us);
    let mut multi = Ilqr::new(model, cost, n, dt, ControlBounds::unbounded(), Settings::default()).unwrap();
    let sol = multi.solve_from(&x0, Some(&us), Some(&xs)).unwrap();
    assert_eq!(sol.status, Status::Converged);
    // The first step is full and closes every gap; it is already the optimum.
    assert_eq!(sol.trace[0].step_length, 1.0);
    let first = sol.trace[0].cost;
    assert!((first - reference.cost).abs() <= 1e-12 * reference.cost, "{first} vs {}", reference.cost);
    // The FDDP model of the reduction is exact on LQ at the full step.
    let predicted = sol.trace[0].expected_reduction;
    let actual = start_cost - first;
    assert!((predicted - actual).abs() <= 1e-9 * actual.abs(), "predicted {predicted}, actual {actual}");
    let du = sol.u.iter().zip(&reference.u).map(|(a, b)| (a - b).amax()).fold(0.0, f64::max);
    let dx = sol.x.iter().zip(&reference.x).map(|(a, b)| (a - b).amax()).fold(0.0, f64::max);
    assert!(du < 1e-9 && dx < 1e-9, "du {du:e} dx {dx:e}");
    assert_is_a_rollout(&model, dt, &x0, &sol.x, &sol.u);
}

#[test]
fn box_limited_lq_from_a_state_guess_reaches_the_single_shooting_optimum() {
    let (model, cost, x0) = lq();
    let (dt, n) = (0.01, 120);
    let bounds = ControlBounds::new(Vector2::new(-2.0, -0.6), Vector2::new(2.0, 0.6)).unwrap();
    let tight = Settings { tol_cost: 1e-14, tol_feedforward: 1e-14, ..Settings::default() };
    let mut single = Ilqr::new(model, cost, n, dt, bounds, tight).unwrap();
    let reference = single.solve(&x0, None).unwrap().clone();
    assert_eq!(reference.status, Status::Converged);
    let active = reference.u.iter().filter(|u| (u[1].abs() - 0.6).abs() < 1e-12).count();
    assert!(active > 10, "the box must be active for this to mean anything ({active} knots)");

    let mut multi = Ilqr::new(model, cost, n, dt, bounds, tight).unwrap();
    let sol = multi.solve_from(&x0, Some(&guess::<2>(4, n, 5.0)), Some(&guess::<4>(3, n + 1, 3.0))).unwrap();
    assert_eq!(sol.status, Status::Converged);
    assert!(sol.u.iter().all(|u| (0..2).all(|i| u[i] >= bounds.lo[i] && u[i] <= bounds.hi[i])));
    assert!((sol.cost - reference.cost).abs() <= 1e-10 * reference.cost, "{} vs {}", sol.cost, reference.cost);
    let du = sol.u.iter().zip(&reference.u).map(|(a, b)| (a - b).amax()).fold(0.0, f64::max);
    assert!(du < 1e-6, "du {du:e}");
    assert_is_a_rollout(&model, dt, &x0, &sol.x, &sol.u);
}

/// The default subject's arm against gravity, hanging still, asked to reach a posture: the
/// held state with zero torque is far from any trajectory (the arm would fall).
fn arm_reach() -> (ilqr::TwoLinkArm, QuadraticCost<4, 2>, Vector4<f64>) {
    let w = CostWeights::<4, 2> {
        r: Matrix2::identity() * 0.1,
        q: Matrix4::from_diagonal(&Vector4::new(0.0, 0.0, 0.01, 0.01)),
        qf: Matrix4::from_diagonal(&Vector4::new(2e4, 2e4, 2e3, 2e3)),
        x_target: Vector4::new(1.2, 1.0, 3.0, 2.0),
        ..Default::default()
    };
    (default_subject_arm(), QuadraticCost::new(w, None).unwrap(), Vector4::new(0.0, 0.1, 0.0, 0.0))
}

#[test]
fn nonlinear_arm_from_the_held_state_closes_its_gaps_and_converges_to_a_stationary_rollout() {
    let (arm, cost, x0) = arm_reach();
    let (dt, n) = (0.01, 50);
    let held = vec![x0; n + 1];
    let mut s = Ilqr::new(arm, cost, n, dt, ControlBounds::unbounded(), Settings { tol_cost: 1e-12, tol_feedforward: 1e-12, ..Settings::default() }).unwrap();
    let sol = s.solve_from(&x0, None, Some(&held)).unwrap();
    assert_eq!(sol.status, Status::Converged);
    assert!(sol.trace.iter().any(|e| e.step_length == 1.0));
    assert_is_a_rollout(&arm, dt, &x0, &sol.x, &sol.u);
    // Stationary: re-solving from its controls (single shooting) does not move.
    let kmax = sol.gains.feedforward.iter().map(|k| k.amax()).fold(0.0, f64::max);
    println!("held start: {} iterations, cost {}, max |k| {kmax:e}", sol.iterations, sol.cost);
    let u = sol.u.clone();
    let cost_ms = sol.cost;
    let again = s.solve(&x0, Some(&u)).unwrap();
    assert!((again.cost - cost_ms).abs() <= 1e-10 * cost_ms, "{} vs {cost_ms}", again.cost);
}

#[test]
fn a_guess_that_is_the_rollout_changes_nothing_but_the_start() {
    // x_init = rollout(u_init): no gaps, and the solve converges to the same optimum as single
    // shooting from u_init.
    let (arm, cost, x0) = arm_reach();
    let (dt, n) = (0.01, 50);
    let u = vec![Vector2::new(5.0, 1.0); n];
    let mut x = vec![x0; n + 1];
    for t in 0..n {
        x[t + 1] = arm.step(&x[t], &u[t], dt);
    }
    let tight = Settings { tol_cost: 1e-13, tol_feedforward: 1e-13, ..Settings::default() };
    let mut a = Ilqr::new(arm, cost, n, dt, ControlBounds::unbounded(), tight).unwrap();
    let mut b = Ilqr::new(arm, cost, n, dt, ControlBounds::unbounded(), tight).unwrap();
    let single = a.solve(&x0, Some(&u)).unwrap();
    let multi = b.solve_from(&x0, Some(&u), Some(&x)).unwrap();
    assert_eq!(single.status, Status::Converged);
    assert_eq!(multi.status, Status::Converged);
    assert!((single.cost - multi.cost).abs() <= 1e-10 * single.cost, "{} vs {}", single.cost, multi.cost);
}

#[test]
fn a_guess_that_is_already_the_optimum_is_taken_at_once() {
    // Re-planning from a previous solution's states and controls.
    let (arm, cost, x0) = arm_reach();
    let (dt, n) = (0.01, 50);
    let mut s = Ilqr::new(arm, cost, n, dt, ControlBounds::unbounded(), Settings::with_tolerance(200, 1e-12)).unwrap();
    let first = s.solve(&x0, None).unwrap().clone();
    assert_eq!(first.status, Status::Converged);
    let again = s.solve_from(&x0, Some(&first.u), Some(&first.x)).unwrap();
    assert_eq!(again.status, Status::Converged);
    assert!(again.trace.len() <= 3, "{} iterations", again.trace.len());
    assert!((again.cost - first.cost).abs() <= 1e-10 * first.cost, "{} vs {}", again.cost, first.cost);
}

#[test]
fn a_solve_capped_before_the_gaps_close_returns_a_rollout() {
    let (arm, cost, x0) = arm_reach();
    let (dt, n) = (0.01, 50);
    // A guess far off (states of 20 rad/s): with one iteration the gaps cannot all close.
    let xs = guess::<4>(9, n + 1, 20.0);
    let mut s = Ilqr::new(arm, cost, n, dt, ControlBounds::unbounded(), Settings { max_iter: 1, ..Settings::default() }).unwrap();
    let sol = s.solve_from(&x0, None, Some(&xs)).unwrap();
    assert_eq!(sol.status, Status::MaxIterations);
    assert_is_a_rollout(&arm, dt, &x0, &sol.x, &sol.u);
    assert!((sol.cost - price::<ilqr::TwoLinkArm, _>(&cost, dt, &sol.x, &sol.u)).abs() <= 1e-12 * sol.cost);
}

#[test]
fn bad_state_guesses_are_refused_by_name() {
    let (model, cost, x0) = lq();
    let mut s = Ilqr::new(model, cost, 10, 0.01, ControlBounds::unbounded(), Settings::default()).unwrap();
    let e = s.solve_from(&x0, None, Some(&vec![x0; 10])).unwrap_err().to_string();
    assert!(e.contains("x_init") && e.contains("11"), "{e}");
    let mut bad = vec![x0; 11];
    bad[3][1] = f64::NAN;
    assert!(s.solve_from(&x0, None, Some(&bad)).unwrap_err().to_string().contains("x_init"));
}

#[test]
fn settings_with_tolerance_set_both_stopping_tests() {
    let s = Settings::with_tolerance(50, 1e-10);
    assert_eq!((s.max_iter, s.tol_cost, s.tol_feedforward), (50, 1e-10, 1e-10));
    assert_eq!(Settings { max_iter: 50, tol_cost: 1e-10, tol_feedforward: 1e-10, ..Settings::default() }, s);
    assert!(s.validate().is_ok());
    let e = Settings::with_tolerance(0, 1e-8).validate().unwrap_err().to_string();
    assert!(e.contains("max_iter"), "{e}");
    let e = Settings::with_tolerance(10, f64::NAN).validate().unwrap_err().to_string();
    assert!(e.contains("tol"), "{e}");
    assert!(Settings { closing_rise: 0.5, ..Settings::default() }.validate().unwrap_err().to_string().contains("closing_rise"));
}
