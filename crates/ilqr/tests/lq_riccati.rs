//! On an LQ problem iLQR must reproduce the discrete Riccati recursion in one step.

use ilqr::{ControlBounds, CostWeights, Ilqr, LinearModel, QuadraticCost, Settings, Status};
use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

fn problem() -> (LinearModel<4, 2>, CostWeights<4, 2>, Vector4<f64>) {
    let dt = 0.01;
    let model = ilqr::testing::coupled_double_integrators(dt);
    let mut w = CostWeights::<4, 2>::default();
    w.r = Matrix2::new(0.5, 0.1, 0.1, 0.3);
    w.q = Matrix4::from_diagonal(&Vector4::new(2.0, 1.0, 0.1, 0.2));
    w.qf = Matrix4::from_diagonal(&Vector4::new(50.0, 40.0, 5.0, 5.0));
    w.x_ref = Vector4::new(0.2, -0.1, 0.0, 0.0);
    w.x_target = Vector4::new(1.0, -0.5, 0.0, 0.0);
    w.u_ref = Vector2::new(0.1, 0.0);
    (model, w, Vector4::new(0.3, 0.4, -1.0, 0.5))
}

#[test]
fn ilqr_matches_the_discrete_riccati_solution_in_one_iteration() {
    let (model, w, x0) = problem();
    let (dt, n) = (0.01, 150);
    let cost = QuadraticCost::new(w, None).unwrap();
    let mut solver = Ilqr::new(model, cost, n, dt, ControlBounds::unbounded(), Settings::default()).unwrap();
    let sol = solver.solve(&x0, None).unwrap();
    assert_eq!(sol.status, Status::Converged);
    assert_eq!(sol.iterations, 1);

    // Riccati recursion on the value V = 1/2 x'Px + p'x + c of the dt-scaled cost.
    let (a, b) = (model.a, model.b);
    let (r, q) = (w.r * dt, w.q * dt);
    let mut p = w.qf;
    let mut pv = -w.qf * w.x_target;
    let mut worst_k: f64 = 0.0;
    let mut worst_v: f64 = 0.0;
    for t in (0..n).rev() {
        let quu = r + b.transpose() * p * b;
        let qux = b.transpose() * p * a;
        let k_fb = -quu.try_inverse().unwrap() * qux;
        let qu_lin = -r * w.u_ref + b.transpose() * pv; // linear term in u
        let k_ff = -quu.try_inverse().unwrap() * qu_lin; // u* = k_ff + K x
        let p_next = q + a.transpose() * p * a + qux.transpose() * k_fb;
        pv = -q * w.x_ref + a.transpose() * pv + qux.transpose() * k_ff;
        p = (p_next + p_next.transpose()) * 0.5;
        worst_k = worst_k.max((sol.gains.feedback[t] - k_fb).amax() / k_fb.amax());
        worst_v = worst_v.max((sol.value.v_xx[t] - p).amax() / p.amax());
        // The optimal control at the nominal state is the affine law.
        let u_star = k_ff + k_fb * sol.x[t];
        assert!((sol.u[t] - u_star).amax() < 1e-9, "u[{t}]");
        // v_x at the nominal = P x + p.
        assert!((sol.value.v_x[t] - (p * sol.x[t] + pv)).amax() < 1e-9 * (1.0 + pv.amax()), "v_x[{t}]");
    }
    println!("LQ: worst relative K error {worst_k:.2e}, V_xx error {worst_v:.2e}");
    assert!(worst_k < 1e-9 && worst_v < 1e-9, "{worst_k} {worst_v}");
    assert!(sol.gains.feedforward.iter().all(|k| k.amax() < 1e-9));
}

#[test]
fn infinite_bounds_give_the_plain_cholesky_gains() {
    let (model, w, x0) = problem();
    let cost = QuadraticCost::new(w, None).unwrap();
    let far = ControlBounds::new(Vector2::repeat(-1e300), Vector2::repeat(1e300)).unwrap();
    let mut a = Ilqr::new(model, cost, 80, 0.01, ControlBounds::unbounded(), Settings::default()).unwrap();
    let mut b = Ilqr::new(model, cost, 80, 0.01, far, Settings::default()).unwrap();
    let sa = a.solve(&x0, None).unwrap().clone();
    let sb = b.solve(&x0, None).unwrap();
    for t in 0..80 {
        assert!((sa.gains.feedback[t] - sb.gains.feedback[t]).amax() <= 1e-12 * sa.gains.feedback[t].amax());
    }
}
