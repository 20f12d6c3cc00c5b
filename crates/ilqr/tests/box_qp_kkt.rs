//! With active control limits the solution satisfies the first-order (KKT) conditions of
//! the control-constrained problem: the projected gradient of the total cost vanishes.

use ilqr::testing::{default_subject_arm, throw_problem, throw_warm_start, RELEASE_TARGETS};
use ilqr::{ControlBounds, Cost, CostWeights, Dynamics, Ilqr, QuadraticCost, Settings, Status};
use nalgebra::{Matrix4, SVector, Vector2, Vector4};

/// Gradient of `J(u) = sum l(x_t, u_t) + l_N(x_N)` along the open-loop rollout, by the adjoint.
fn cost_gradient<M: Dynamics<NX, NU>, C: Cost<NX, NU>, const NX: usize, const NU: usize>(
    model: &M,
    cost: &C,
    dt: f64,
    x: &[SVector<f64, NX>],
    u: &[SVector<f64, NU>],
) -> Vec<SVector<f64, NU>> {
    let n = u.len();
    let mut lambda = cost.terminal_expansion(&x[n]).l_x;
    let mut g = vec![SVector::zeros(); n];
    for t in (0..n).rev() {
        let lin = model.linearize(&x[t], &u[t], dt);
        let e = cost.running_expansion(&x[t], &u[t], dt);
        g[t] = e.l_u + lin.f_u.transpose() * lambda;
        lambda = e.l_x + lin.f_x.transpose() * lambda;
    }
    g
}

/// Worst violation of the KKT sign conditions, relative to `scale`; and the active count.
fn kkt_violation<const NU: usize>(g: &[SVector<f64, NU>], u: &[SVector<f64, NU>], b: &ControlBounds<NU>, scale: f64) -> (f64, usize) {
    let mut worst: f64 = 0.0;
    let mut active = 0;
    for (gt, ut) in g.iter().zip(u) {
        for j in 0..NU {
            assert!(ut[j] >= b.lo[j] && ut[j] <= b.hi[j], "u outside its limits");
            let v = if ut[j] <= b.lo[j] {
                active += 1;
                (-gt[j]).max(0.0) // at the lower limit the cost may only rise inward
            } else if ut[j] >= b.hi[j] {
                active += 1;
                gt[j].max(0.0)
            } else {
                gt[j].abs()
            };
            worst = worst.max(v / scale);
        }
    }
    (worst, active)
}

#[test]
fn throw_policies_satisfy_the_box_constrained_optimality_conditions() {
    for (d, target) in RELEASE_TARGETS {
        let (plant, cost, x0) = throw_problem(target);
        let bounds = plant.control_limits();
        let settings = Settings { max_iter: 500, tol_cost: 1e-12, tol_feedforward: 1e-10, ..Settings::default() };
        let mut s = Ilqr::new(plant, cost, 400, 1e-3, bounds, settings).unwrap();
        let warm = throw_warm_start(400);
        // Gradient scale: the cost gradient at the warm start.
        let mut x_warm = vec![x0];
        for u in &warm {
            let next = plant.step(x_warm.last().unwrap(), u, 1e-3);
            x_warm.push(next);
        }
        let scale = cost_gradient(&plant, &cost, 1e-3, &x_warm, &warm).iter().map(|g| g.amax()).fold(0.0, f64::max);
        let sol = s.solve(&x0, Some(&warm)).unwrap();
        assert_eq!(sol.status, Status::Converged);
        let g = cost_gradient(&plant, &cost, 1e-3, &sol.x, &sol.u);
        let (worst, active) = kkt_violation(&g, &sol.u, &bounds, scale);
        println!("{d} m: {active} of 800 controls on a limit, projected gradient {worst:.2e} of the initial gradient ({scale:.2e})");
        assert!(active > 0, "the limits must be active for this test to mean anything");
        assert!(worst < 1e-6, "{worst}");
    }
}

#[test]
fn torque_limited_reach_saturates_both_limits_and_is_kkt() {
    // A fast swing-up with torque limits tight enough to bind on both sides.
    let arm = default_subject_arm();
    let mut w = CostWeights::<4, 2>::default();
    w.r = nalgebra::Matrix2::identity() * 1e-3;
    w.qf = Matrix4::from_diagonal(&Vector4::new(1e3, 1e3, 10.0, 10.0));
    w.x_target = Vector4::new(1.5, 0.5, 0.0, 0.0);
    let cost = QuadraticCost::new(w, None).unwrap();
    let bounds = ControlBounds::new(Vector2::new(-12.0, -4.0), Vector2::new(12.0, 4.0)).unwrap();
    let settings = Settings { max_iter: 500, tol_cost: 1e-13, tol_feedforward: 1e-10, ..Settings::default() };
    let mut s = Ilqr::new(arm, cost, 300, 2e-3, bounds, settings).unwrap();
    let x0 = Vector4::new(0.0, 0.2, 0.0, 0.0);
    let zero = vec![Vector2::zeros(); 300];
    let mut xs = vec![x0];
    for u in &zero {
        let next = arm.step(xs.last().unwrap(), u, 2e-3);
        xs.push(next);
    }
    let scale = cost_gradient(&arm, &cost, 2e-3, &xs, &zero).iter().map(|g| g.amax()).fold(0.0, f64::max);
    let sol = s.solve(&x0, None).unwrap();
    assert_eq!(sol.status, Status::Converged, "{:?}", sol.status);
    let g = cost_gradient(&arm, &cost, 2e-3, &sol.x, &sol.u);
    let (worst, active) = kkt_violation(&g, &sol.u, &bounds, scale);
    let (at_lo, at_hi) = sol.u.iter().fold((0, 0), |(l, h), u| {
        (l + (0..2).filter(|&j| u[j] <= bounds.lo[j]).count(), h + (0..2).filter(|&j| u[j] >= bounds.hi[j]).count())
    });
    println!("arm reach: {at_lo} at the lower limit, {at_hi} at the upper, projected gradient {worst:.2e}");
    assert!(at_lo > 0 && at_hi > 0 && active == at_lo + at_hi);
    assert!(worst < 1e-6, "{worst}");
    // A control resting on its limit carries no feedback in that dimension.
    for (k, u) in sol.gains.feedback.iter().zip(&sol.u) {
        for j in 0..2 {
            if u[j] <= bounds.lo[j] || u[j] >= bounds.hi[j] {
                assert_eq!(k.row(j).amax(), 0.0);
            }
        }
    }
}
