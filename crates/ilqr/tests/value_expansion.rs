//! The returned value expansion is the cost-to-go and its local quadratic model.

use ilqr::testing::{throw_problem, throw_warm_start, RELEASE_TARGETS};
use ilqr::{Dynamics, Ilqr, Settings, Status};
use nalgebra::SVector;

const N: usize = 400;
const DT: f64 = 1e-3;

fn solver(target: [f64; 4]) -> (Ilqr<ilqr::ArmPam, ilqr::QuadraticCost<8, 2>, 8, 2>, SVector<f64, 8>) {
    let (plant, cost, x0) = throw_problem(target);
    let bounds = plant.control_limits();
    let settings = Settings { max_iter: 500, tol_cost: 1e-12, tol_feedforward: 1e-10, ..Settings::default() };
    (Ilqr::new(plant, cost, N, DT, bounds, settings).unwrap(), x0)
}

#[test]
fn v0_is_the_cost_of_the_returned_trajectory() {
    let (mut s, x0) = solver(RELEASE_TARGETS[1].1);
    let plant = *s.model();
    let sol = s.solve(&x0, Some(&throw_warm_start(N))).unwrap();
    assert_eq!(sol.status, Status::Converged);
    assert_eq!(sol.v[0], sol.cost);
    // Replaying the controls gives the states.
    let mut x = x0;
    for t in 0..N {
        x = plant.step(&x, &sol.u[t], DT);
        assert_eq!(x, sol.x[t + 1]);
    }
    assert!(sol.v.windows(2).all(|w| w[0] >= w[1]), "cost-to-go only falls along the horizon");
}

#[test]
fn quadratic_model_predicts_the_cost_of_re_solving_from_a_perturbed_start() {
    // v(x0 + dx) ~ v + vx dx + 1/2 dx' vxx dx. iLQR's vxx is the Gauss-Newton curvature (it
    // drops V_x . f_xx), so on the nonlinear plant the quadratic term explains most, not all,
    // of the second-order change; on LQ problems it is exact (next test).
    let (mut s, x0) = solver(RELEASE_TARGETS[1].1);
    let base = s.solve(&x0, Some(&throw_warm_start(N))).unwrap().clone();
    let dir = SVector::<f64, 8>::from([0.7, -0.4, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0]).normalize();
    let mut residuals = vec![];
    for eps in [4e-3, 2e-3, 1e-3] {
        let dx = dir * eps;
        let resolved = s.solve(&(x0 + dx), Some(&base.u)).unwrap();
        assert_eq!(resolved.status, Status::Converged);
        let first = base.v[0] + base.value.v_x[0].dot(&dx);
        let second = first + 0.5 * dx.dot(&(base.value.v_xx[0] * dx));
        let (r1, r2) = ((resolved.cost - first).abs(), (resolved.cost - second).abs());
        println!("eps {eps:.0e}: |dv| {:.3e}, first-order residual {r1:.3e}, second-order residual {r2:.3e}", (resolved.cost - base.v[0]).abs());
        assert!(r2 < 0.1 * r1, "the quadratic term must explain >= 90 % of the first-order residual");
        residuals.push((r1, r2));
    }
    // The first-order residual is second order in dx: halving dx divides it by ~4.
    for w in residuals.windows(2) {
        assert!((w[0].0 / w[1].0 - 4.0).abs() < 0.2, "{residuals:?}");
    }
}

#[test]
fn quadratic_model_is_exact_on_an_lq_problem() {
    use ilqr::{ControlBounds, CostWeights, LinearModel, QuadraticCost};
    use nalgebra::{Matrix2, SMatrix, Vector2};
    let a = Matrix2::new(1.0, 0.01, -0.02, 0.99);
    let b = SMatrix::<f64, 2, 1>::new(0.0, 0.01);
    let mut w = CostWeights::<2, 1>::default();
    w.r = SMatrix::<f64, 1, 1>::new(0.3);
    w.q = Matrix2::identity();
    w.qf = Matrix2::new(20.0, 1.0, 1.0, 5.0);
    w.x_target = Vector2::new(1.0, 0.0);
    let cost = QuadraticCost::new(w, None).unwrap();
    let mut s = Ilqr::new(LinearModel::new(a, b).unwrap(), cost, 200, 0.01, ControlBounds::unbounded(), Settings::default()).unwrap();
    let x0 = Vector2::new(0.2, -0.3);
    let base = s.solve(&x0, None).unwrap().clone();
    let dx = Vector2::new(0.3, -0.2);
    let predicted = base.v[0] + base.value.v_x[0].dot(&dx) + 0.5 * dx.dot(&(base.value.v_xx[0] * dx));
    let resolved = s.solve(&(x0 + dx), None).unwrap().cost;
    assert!((resolved - predicted).abs() < 1e-10 * resolved.abs(), "{resolved} vs {predicted}");
}

#[test]
fn value_gradient_is_the_gradient_of_the_optimal_cost() {
    // v_x[0] is the gradient of the optimal cost with respect to the start.
    let (mut s, x0) = solver(RELEASE_TARGETS[0].1);
    let base = s.solve(&x0, Some(&throw_warm_start(N))).unwrap().clone();
    let h = 1e-5;
    for j in [0usize, 1, 2, 3] {
        let mut e = SVector::<f64, 8>::zeros();
        e[j] = h;
        let up = s.solve(&(x0 + e), Some(&base.u)).unwrap().cost;
        let down = s.solve(&(x0 - e), Some(&base.u)).unwrap().cost;
        let fd = (up - down) / (2.0 * h);
        let g = base.value.v_x[0][j];
        println!("vx[{j}] = {g:.6e}, finite difference {fd:.6e}");
        assert!((fd - g).abs() <= 1e-4 * g.abs().max(1.0), "vx[{j}]");
    }
}
