//! How a solve ends is an honest status; bad input is an error.

use ilqr::testing::{throw_problem, throw_warm_start, RELEASE_TARGETS};
use ilqr::{ControlBounds, Cost, CostExpansion, CostWeights, Dynamics, Error, Ilqr, LinearModel, QuadraticCost, Settings, Status, TerminalExpansion};
use nalgebra::{SMatrix, SVector, Vector1};

#[test]
fn converged_throw() {
    let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[1].1);
    let mut s = Ilqr::new(plant, cost, 400, 1e-3, plant.control_limits(), Settings::default()).unwrap();
    let sol = s.solve(&x0, Some(&throw_warm_start(400))).unwrap();
    assert_eq!(sol.status, Status::Converged);
    assert!(sol.trace.len() >= sol.iterations);
    assert!(sol.trace.windows(2).all(|w| w[1].cost <= w[0].cost), "accepted steps never raise the cost");
}

#[test]
fn iteration_cap_is_max_iterations() {
    let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[0].1);
    let settings = Settings { max_iter: 3, ..Settings::default() };
    let mut s = Ilqr::new(plant, cost, 400, 1e-3, plant.control_limits(), settings).unwrap();
    let sol = s.solve(&x0, Some(&throw_warm_start(400))).unwrap();
    assert_eq!(sol.status, Status::MaxIterations);
    assert!(sol.cost.is_finite() && sol.v[0] == sol.cost);
}

#[test]
fn overflowing_rollout_is_non_finite() {
    let m = LinearModel::new(SMatrix::<f64, 1, 1>::new(1e200), SMatrix::<f64, 1, 1>::new(1.0)).unwrap();
    let mut w = CostWeights::<1, 1>::default();
    w.qf = SMatrix::<f64, 1, 1>::new(1.0);
    let mut s = Ilqr::new(m, QuadraticCost::new(w, None).unwrap(), 10, 0.1, ControlBounds::unbounded(), Settings::default()).unwrap();
    let sol = s.solve(&Vector1::new(1.0), None).unwrap();
    assert_eq!(sol.status, Status::NonFinite);
}

/// A cost that is concave in u where the control has no effect on the state: no
/// regularisation of V_xx can make Q_uu positive definite.
struct Concave;

impl Cost<1, 1> for Concave {
    fn running(&self, _x: &SVector<f64, 1>, u: &SVector<f64, 1>, dt: f64) -> f64 {
        -0.5 * dt * u[0] * u[0]
    }
    fn running_expansion(&self, x: &SVector<f64, 1>, u: &SVector<f64, 1>, dt: f64) -> CostExpansion<1, 1> {
        CostExpansion { l: self.running(x, u, dt), l_u: Vector1::new(-dt * u[0]), l_uu: SMatrix::<f64, 1, 1>::new(-dt), ..Default::default() }
    }
    fn terminal(&self, x: &SVector<f64, 1>) -> f64 {
        0.5 * x[0] * x[0]
    }
    fn terminal_expansion(&self, x: &SVector<f64, 1>) -> TerminalExpansion<1> {
        TerminalExpansion { l: self.terminal(x), l_x: *x, l_xx: SMatrix::<f64, 1, 1>::new(1.0) }
    }
}

#[test]
fn hopeless_curvature_is_diverged_not_a_crash() {
    let m = LinearModel::new(SMatrix::<f64, 1, 1>::new(1.0), SMatrix::<f64, 1, 1>::new(0.0)).unwrap();
    let mut s = Ilqr::new(m, Concave, 20, 0.1, ControlBounds::unbounded(), Settings::default()).unwrap();
    let sol = s.solve(&Vector1::new(0.5), Some(&vec![Vector1::new(0.1); 20])).unwrap();
    assert_eq!(sol.status, Status::Diverged);
}

#[test]
fn bad_input_is_an_error_naming_the_argument() {
    let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[1].1);
    let b = plant.control_limits();
    assert!(matches!(Ilqr::new(plant, cost, 0, 1e-3, b, Settings::default()), Err(Error::Invalid { name: "horizon", .. })));
    assert!(matches!(Ilqr::new(plant, cost, 10, 0.0, b, Settings::default()), Err(Error::NotPositive { name: "dt", .. })));
    assert!(matches!(Ilqr::new(plant, cost, 10, f64::NAN, b, Settings::default()), Err(Error::NotPositive { name: "dt", .. })));
    let inverted = ControlBounds { lo: b.hi, hi: b.lo };
    assert!(matches!(Ilqr::new(plant, cost, 10, 1e-3, inverted, Settings::default()), Err(Error::Invalid { name: "u_min/u_max", .. })));
    let bad = Settings { max_iter: 0, ..Settings::default() };
    assert!(matches!(Ilqr::new(plant, cost, 10, 1e-3, b, bad), Err(Error::Invalid { name: "max_iter", .. })));
    let mut s = Ilqr::new(plant, cost, 10, 1e-3, b, Settings::default()).unwrap();
    let mut nan = x0;
    nan[2] = f64::NAN;
    assert!(matches!(s.solve(&nan, None), Err(Error::NonFinite { name: "x0" })));
    assert!(matches!(s.solve(&x0, Some(&throw_warm_start(9))), Err(Error::Length { name: "u_init", expected: 10, found: 9 })));
}

#[test]
fn solutions_are_send_and_sync_and_solves_are_deterministic_across_threads() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<ilqr::Solution<8, 2>>();
    assert_send_sync::<Ilqr<ilqr::ArmPam, QuadraticCost<8, 2>, 8, 2>>();
    let run = || {
        let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[2].1);
        let mut s = Ilqr::new(plant, cost, 400, 1e-3, plant.control_limits(), Settings::default()).unwrap();
        s.solve(&x0, Some(&throw_warm_start(400))).unwrap().clone()
    };
    let reference = run();
    let handles: Vec<_> = (0..4).map(|_| std::thread::spawn(run)).collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), reference);
    }
}

/// Li & Todorov's muscle arm, reaching 0.5 rad at each joint in 0.5 s from rest at its
/// optimal posture: energy plus terminal error.
fn muscle_reach() -> (ilqr::MuscleArm, QuadraticCost<10, 6>, SVector<f64, 10>) {
    let m = ilqr::MuscleArm::li_todorov();
    let q0 = m.muscles().optimal_angles;
    let mut w = CostWeights::<10, 6>::default();
    w.r = SMatrix::<f64, 6, 6>::identity() * 1e-2;
    w.qf = SMatrix::from_diagonal(&SVector::<f64, 10>::from_column_slice(&[1e4, 1e4, 1e2, 1e2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]));
    w.x_target[0] = q0[0] - 0.5;
    w.x_target[1] = q0[1] + 0.5;
    let mut x0 = SVector::<f64, 10>::zeros();
    x0[0] = q0[0];
    x0[1] = q0[1];
    (m, QuadraticCost::new(w, None).unwrap(), x0)
}

#[test]
fn zero_excitation_start_is_a_stationary_start_not_convergence() {
    // Zero excitation and activation: every muscle's force curve is flat at 0, so the
    // gradient of the cost with respect to every excitation is exactly 0 on its lower bound.
    let (m, cost, x0) = muscle_reach();
    let n = 50;
    let mut s = Ilqr::new(m, cost, n, 0.01, m.control_limits(), Settings { max_iter: 500, ..Settings::default() }).unwrap();
    let cold = s.solve(&x0, None).unwrap().clone();
    println!("zero start: {:?} after {} iterations, cost {:.4}", cold.status, cold.iterations, cold.cost);
    assert_eq!((cold.status, cold.iterations), (Status::StationaryStart, 0));
    assert!(!cold.converged());
    // From 1 % excitation the same reach converges, far below the stationary start's cost.
    let warm = s.solve(&x0, Some(&vec![SVector::repeat(0.01); n])).unwrap().clone();
    println!("1 % start: {:?} after {} iterations, cost {:.3e}", warm.status, warm.iterations, warm.cost);
    assert_eq!(warm.status, Status::Converged);
    assert!(warm.iterations > 0 && warm.cost < 1e-3 * cold.cost);
    // Re-solving from the converged plan takes no step and is convergence, not a stationary
    // start: its excitations on the lower bound are held there by a non-zero gradient.
    let u = warm.u.clone();
    let again = s.solve(&x0, Some(&u)).unwrap();
    assert_eq!(again.status, Status::Converged, "{} iterations", again.iterations);
}

#[test]
fn each_line_search_starts_from_twice_the_last_accepted_step() {
    // The muscle reach from 1 % excitation accepts shortened steps; a search that always
    // began at the full step could follow a step of 2^-k with any longer one.
    let (m, cost, x0) = muscle_reach();
    let n = 50;
    let mut s = Ilqr::new(m, cost, n, 0.01, m.control_limits(), Settings { max_iter: 500, ..Settings::default() }).unwrap();
    let sol = s.solve(&x0, Some(&vec![SVector::repeat(0.01); n])).unwrap();
    assert_eq!(sol.status, Status::Converged);
    let steps: Vec<f64> = sol.trace.iter().map(|e| e.step_length).collect();
    println!("accepted steps (0 = failed search): {steps:?}");
    assert!(steps.iter().any(|&a| a > 0.0 && a < 0.25), "no shortened step: the test would say nothing");
    for w in steps.windows(2) {
        if w[0] > 0.0 && w[1] > 0.0 {
            assert!(w[1] <= (2.0 * w[0]).min(1.0), "{} after {}", w[1], w[0]);
        }
    }
    // Every step length is still a power of two: the search halves from where it starts.
    assert!(steps.iter().filter(|&&a| a > 0.0).all(|a| a.log2().fract() == 0.0));
}
