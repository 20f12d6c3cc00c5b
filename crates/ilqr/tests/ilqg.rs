//! Generalised iLQG (signal-dependent motor noise): zero noise is iLQR, the LQ case is the
//! exact Riccati recursion of control-multiplicative noise, and run closed loop with the
//! noise it was planned for the iLQG policy beats the iLQR policy (seeded Monte Carlo).

use ilqr::testing::{default_subject_arm, rng, throw_problem, throw_warm_start, RELEASE_TARGETS};
use ilqr::{ControlBounds, Cost, CostWeights, Dynamics, Error, Ilqr, LinearModel, MotorNoise, QuadraticCost, Settings, Solution, Status};
use nalgebra::{Matrix2, Matrix4, SMatrix, SVector, Vector2, Vector4};
use rand::rngs::StdRng;
use rand::RngExt;

fn normal(r: &mut StdRng) -> f64 {
    // Box-Muller; 1 - U keeps the logarithm finite.
    let (u1, u2): (f64, f64) = (1.0 - r.random::<f64>(), r.random::<f64>());
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Monte Carlo of the closed-loop policy `u = clamp(u_bar + K (x - x_bar))` with the command
/// perturbed by `eps ~ N(0, sigma(u)^2)` before the plant. Every call with the same `seed` sees
/// the same standard-normal draws (common random numbers), so two policies compare paired.
/// Returns per-sample total costs and final states.
#[allow(clippy::too_many_arguments)]
fn closed_loop<M: Dynamics<NX, NU>, C: Cost<NX, NU>, const NX: usize, const NU: usize>(
    model: &M,
    cost: &C,
    dt: f64,
    bounds: &ControlBounds<NU>,
    sol: &Solution<NX, NU>,
    noise: &MotorNoise<NU>,
    samples: usize,
    seed: u64,
) -> (Vec<f64>, Vec<SVector<f64, NX>>) {
    let mut r = rng(seed);
    let (mut costs, mut ends) = (Vec::with_capacity(samples), Vec::with_capacity(samples));
    for _ in 0..samples {
        let mut x = sol.x[0];
        let mut total = 0.0;
        for t in 0..sol.u.len() {
            let u = bounds.clamp(&(sol.u[t] + sol.gains.feedback[t] * (x - sol.x[t])));
            let z = SVector::<f64, NU>::from_fn(|_, _| normal(&mut r));
            total += cost.running(&x, &u, dt);
            x = model.step(&x, &(u + noise.std_dev(&u).component_mul(&z)), dt);
        }
        costs.push(total + cost.terminal(&x));
        ends.push(x);
    }
    (costs, ends)
}

/// Paired Monte Carlo of the iLQG and iLQR policies under the same noise and draws.
struct Comparison {
    /// Mean and standard error of the total cost, iLQG then iLQR.
    ilqg: (f64, f64),
    ilqr: (f64, f64),
    /// Mean and standard error of the per-sample cost difference iLQR - iLQG.
    gain: (f64, f64),
    /// Endpoint variance (trace over the first two states), iLQG then iLQR.
    spread: (f64, f64),
}

#[allow(clippy::too_many_arguments)]
fn compare<M: Dynamics<NX, NU>, C: Cost<NX, NU>, const NX: usize, const NU: usize>(
    model: &M,
    cost: &C,
    dt: f64,
    bounds: &ControlBounds<NU>,
    (ilqg, ilqr): (&Solution<NX, NU>, &Solution<NX, NU>),
    noise: &MotorNoise<NU>,
    samples: usize,
    seed: u64,
) -> Comparison {
    let (cg, eg) = closed_loop(model, cost, dt, bounds, ilqg, noise, samples, seed);
    let (cr, er) = closed_loop(model, cost, dt, bounds, ilqr, noise, samples, seed);
    let diff: Vec<f64> = cr.iter().zip(&cg).map(|(r, g)| r - g).collect();
    Comparison { ilqg: mean_se(&cg), ilqr: mean_se(&cr), gain: mean_se(&diff), spread: (spread(&eg, 2), spread(&er, 2)) }
}

fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Sample covariance trace of the first `k` entries of the final states.
fn spread<const NX: usize>(ends: &[SVector<f64, NX>], k: usize) -> f64 {
    let n = ends.len() as f64;
    let mean: SVector<f64, NX> = ends.iter().sum::<SVector<f64, NX>>() / n;
    ends.iter().map(|x| (0..k).map(|i| (x[i] - mean[i]).powi(2)).sum::<f64>()).sum::<f64>() / (n - 1.0)
}

#[allow(clippy::too_many_arguments)]
fn solve<M: Dynamics<NX, NU>, C: Cost<NX, NU>, const NX: usize, const NU: usize>(
    model: M,
    cost: C,
    n: usize,
    dt: f64,
    bounds: ControlBounds<NU>,
    noise: MotorNoise<NU>,
    x0: &SVector<f64, NX>,
    u_init: Option<&[SVector<f64, NU>]>,
) -> Solution<NX, NU> {
    let settings = Settings { max_iter: 500, ..Settings::default() };
    let mut s = Ilqr::new(model, cost, n, dt, bounds, settings).unwrap().with_motor_noise(noise).unwrap();
    s.solve(x0, u_init).unwrap().clone()
}

#[test]
fn zero_noise_is_ilqr_bit_for_bit_and_small_noise_is_close() {
    let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[2].1);
    let (bounds, warm) = (plant.control_limits(), throw_warm_start(400));
    let ilqr = solve(plant, cost, 400, 1e-3, bounds, MotorNoise::none(), &x0, Some(&warm));
    let mut plain = Ilqr::new(plant, cost, 400, 1e-3, bounds, Settings { max_iter: 500, ..Settings::default() }).unwrap();
    assert_eq!(plain.solve(&x0, Some(&warm)).unwrap(), &ilqr, "Ilqr::new and zero noise must be the same solve");
    let explicit = MotorNoise::new(SVector::zeros(), SVector::zeros()).unwrap();
    assert_eq!(solve(plant, cost, 400, 1e-3, bounds, explicit, &x0, Some(&warm)), ilqr);
    assert_eq!(ilqr.status, Status::Converged);
    assert_eq!(ilqr.noise_cost, 0.0);

    // The iLQG optimum and its expected cost move away from iLQR's as sigma^2: ten times the
    // noise, a hundred times the change.
    let mut change = vec![];
    for scale in [1e-4, 1e-3] {
        let noise = MotorNoise::new(SVector::repeat(scale), SVector::zeros()).unwrap();
        let g = solve(plant, cost, 400, 1e-3, bounds, noise, &x0, Some(&warm));
        assert_eq!(g.status, Status::Converged);
        let du = g.u.iter().zip(&ilqr.u).map(|(a, b)| (a - b).amax()).fold(0.0, f64::max);
        let rel_cost = (g.cost + g.noise_cost - ilqr.cost) / ilqr.cost;
        println!("throw, scale {scale:.0e}: max |u_ilqg - u_ilqr| {du:.3e} MPa, expected cost / iLQR cost - 1 = {rel_cost:.3e}");
        assert!(g.noise_cost > 0.0 && rel_cost > 0.0);
        change.push((du, rel_cost));
    }
    let (du_ratio, cost_ratio) = (change[1].0 / change[0].0, change[1].1 / change[0].1);
    println!("throw: ratios for 10x noise: control change {du_ratio:.1}, expected-cost change {cost_ratio:.1}");
    assert!((70.0..130.0).contains(&du_ratio) && (90.0..110.0).contains(&cost_ratio), "{du_ratio} {cost_ratio}");
}

#[test]
fn motor_noise_is_validated() {
    let bad = [(-1.0, 0.0, "noise.scale"), (f64::NAN, 0.0, "noise.scale"), (0.0, f64::INFINITY, "noise.constant"), (0.0, -1e-9, "noise.constant")];
    for (s, c, name) in bad {
        let e = MotorNoise::<2>::new(Vector2::new(0.1, s), Vector2::new(c, 0.0)).unwrap_err();
        assert!(matches!(e, Error::Invalid { name: n, .. } if n == name), "{e:?}");
        let m = LinearModel::new(Matrix2::identity(), Matrix2::identity()).unwrap();
        let cost = QuadraticCost::new(CostWeights::<2, 2>::default(), None).unwrap();
        let solver = Ilqr::new(m, cost, 5, 0.1, ControlBounds::unbounded(), Settings::default()).unwrap();
        assert!(solver.with_motor_noise(MotorNoise { scale: Vector2::new(0.1, s), constant: Vector2::new(c, 0.0) }).is_err());
    }
}

/// LQ with control-multiplicative noise: `x' = A x + B (u + eps)`, `eps_i ~ N(0, s_i^2 u_i^2)`.
struct Lq {
    a: Matrix4<f64>,
    b: SMatrix<f64, 4, 2>,
    w: CostWeights<4, 2>,
    s: Vector2<f64>,
    dt: f64,
    n: usize,
}

fn lq() -> (Lq, Vector4<f64>) {
    let dt = 0.02;
    let ilqr::LinearModel { a, b } = ilqr::testing::coupled_double_integrators(dt);
    let w = CostWeights::<4, 2> {
        r: Matrix2::new(0.05, 0.01, 0.01, 0.03),
        q: Matrix4::from_diagonal(&Vector4::new(0.2, 0.1, 0.0, 0.0)),
        qf: Matrix4::from_diagonal(&Vector4::new(400.0, 400.0, 20.0, 20.0)),
        x_target: Vector4::new(1.0, -0.5, 0.0, 0.0),
        ..Default::default()
    };
    (Lq { a, b, w, s: Vector2::new(0.5, 0.8), dt, n: 60 }, Vector4::new(0.0, 0.3, 0.0, 0.0))
}

/// Optimal gains, value Hessians and `V_0(x0)` of the multiplicative-noise LQ problem
/// (`u_ref = x_ref = 0`), by its exact Riccati recursion on `V = 1/2 x'Px + p'x + c`:
/// `H = B'PB`, `Q_uu = R + H + diag(s^2 diag H)`, `Q_ux = B'PA`, `q_u = B'p`,
/// `K = -Q_uu^-1 Q_ux`, `k = -Q_uu^-1 q_u`, `P <- Q + A'PA + Q_ux'K`, `p <- A'p + Q_ux'k`,
/// `c <- c + 1/2 q_u'k`.
fn multiplicative_riccati(p: &Lq, x0: &Vector4<f64>) -> (Vec<SMatrix<f64, 2, 4>>, Vec<Matrix4<f64>>, f64) {
    let (r, q) = (p.w.r * p.dt, p.w.q * p.dt);
    let mut pm = p.w.qf;
    let mut pv = -p.w.qf * p.w.x_target;
    let mut c = 0.5 * p.w.x_target.dot(&(p.w.qf * p.w.x_target));
    let (mut ks, mut ps) = (vec![SMatrix::zeros(); p.n], vec![Matrix4::zeros(); p.n + 1]);
    ps[p.n] = pm;
    for t in (0..p.n).rev() {
        let h = p.b.transpose() * pm * p.b;
        let quu = r + h + Matrix2::from_diagonal(&p.s.component_mul(&p.s).component_mul(&h.diagonal()));
        let qux = p.b.transpose() * pm * p.a;
        let qu = p.b.transpose() * pv;
        let inv = quu.try_inverse().unwrap();
        let (kfb, kff) = (-inv * qux, -inv * qu);
        let next = q + p.a.transpose() * pm * p.a + qux.transpose() * kfb;
        pv = p.a.transpose() * pv + qux.transpose() * kff;
        c += 0.5 * qu.dot(&kff);
        pm = (next + next.transpose()) * 0.5;
        ks[t] = kfb;
        ps[t] = pm;
    }
    (ks, ps, 0.5 * x0.dot(&(pm * x0)) + pv.dot(x0) + c)
}

/// Exact expected cost of the affine policy `u = u_bar + K (x - x_bar)` under the same noise:
/// with `u = K x + m`, `D = diag(s^2 diag(B'SB))`, `A_cl = A + BK`,
/// `S <- Q + K'(R + D)K + A_cl'S A_cl`, `w <- K'(R + D)m + A_cl'(S B m + w)`,
/// `c <- c + 1/2 m'(R + D)m + 1/2 m'B'SBm + w'Bm`.
fn policy_cost(p: &Lq, sol: &Solution<4, 2>) -> f64 {
    let (r, q) = (p.w.r * p.dt, p.w.q * p.dt);
    let mut s = p.w.qf;
    let mut w = -p.w.qf * p.w.x_target;
    let mut c = 0.5 * p.w.x_target.dot(&(p.w.qf * p.w.x_target));
    for t in (0..p.n).rev() {
        let k = sol.gains.feedback[t];
        let m = sol.u[t] - k * sol.x[t];
        let h = p.b.transpose() * s * p.b;
        let rd = r + Matrix2::from_diagonal(&p.s.component_mul(&p.s).component_mul(&h.diagonal()));
        let acl = p.a + p.b * k;
        let bm = p.b * m;
        c += 0.5 * m.dot(&(rd * m)) + 0.5 * bm.dot(&(s * bm)) + w.dot(&bm);
        w = k.transpose() * rd * m + acl.transpose() * (s * bm + w);
        let next = q + k.transpose() * rd * k + acl.transpose() * s * acl;
        s = (next + next.transpose()) * 0.5;
    }
    let x0 = sol.x[0];
    0.5 * x0.dot(&(s * x0)) + w.dot(&x0) + c
}

#[test]
fn lq_with_multiplicative_noise_is_the_exact_riccati_recursion_and_beats_lqr_in_monte_carlo() {
    let (p, x0) = lq();
    let model = LinearModel::new(p.a, p.b).unwrap();
    let cost = QuadraticCost::new(p.w, None).unwrap();
    let noise = MotorNoise::new(p.s, Vector2::zeros()).unwrap();
    let (b, n, dt) = (ControlBounds::unbounded(), p.n, p.dt);
    let ilqg = solve(model, cost, n, dt, b, noise, &x0, None);
    let ilqr = solve(model, cost, n, dt, b, MotorNoise::none(), &x0, None);
    assert_eq!((ilqg.status, ilqg.iterations), (Status::Converged, 1), "the expansion is exact: one Newton step");

    let (ks, ps, v0) = multiplicative_riccati(&p, &x0);
    let worst_k = (0..n).map(|t| (ilqg.gains.feedback[t] - ks[t]).amax() / ks[t].amax()).fold(0.0, f64::max);
    let worst_p = (0..=n).map(|t| (ilqg.value.v_xx[t] - ps[t]).amax() / ps[t].amax()).fold(0.0, f64::max);
    let expected = ilqg.cost + ilqg.noise_cost;
    println!("multiplicative LQ: K rel err {worst_k:.2e}, V_xx rel err {worst_p:.2e}, E[J] {expected:.10} vs closed form {v0:.10}");
    assert!(worst_k < 1e-9 && worst_p < 1e-9);
    assert!((expected - v0).abs() < 1e-10 * v0);
    // The exact evaluation of the returned policy is the same number.
    let exact_ilqg = policy_cost(&p, &ilqg);
    let exact_ilqr = policy_cost(&p, &ilqr);
    assert!((exact_ilqg - v0).abs() < 1e-10 * v0, "{exact_ilqg} {v0}");
    assert!(exact_ilqg < 0.95 * exact_ilqr, "{exact_ilqg} {exact_ilqr}");

    // Monte Carlo with the same draws for both policies.
    let samples = 20_000;
    let c = compare(&model, &cost, dt, &b, (&ilqg, &ilqr), &noise, samples, 7);
    let (((mg, seg), (mr, ser)), (md, sed), (vg, vr)) = ((c.ilqg, c.ilqr), c.gain, c.spread);
    println!(
        "multiplicative LQ, N = {samples}: E[J] iLQG {mg:.5} +- {seg:.5} (exact {exact_ilqg:.5}), iLQR {mr:.5} +- {ser:.5} (exact {exact_ilqr:.5}); \
         paired gain {md:.5} +- {sed:.5}; endpoint variance ratio iLQG/iLQR {:.3}",
        vg / vr
    );
    assert!((mg - exact_ilqg).abs() < 4.0 * seg && (mr - exact_ilqr).abs() < 4.0 * ser);
    assert!(md > 5.0 * sed, "iLQG's lower expected cost must be resolved by the sample");
    // Not asserted: iLQG buys its lower expected cost with less effort, here at a slightly
    // larger endpoint spread (the ratio is printed).
    let _ = (vg, vr);
}

/// A 0.5 s reach of the default subject's arm against gravity (torque-driven), energy plus a
/// terminal state cost, as in Li & Todorov's reaching examples.
fn reach() -> (ilqr::TwoLinkArm, QuadraticCost<4, 2>, Vector4<f64>, MotorNoise<2>) {
    let w = CostWeights::<4, 2> {
        r: Matrix2::identity() * 1e-2,
        qf: Matrix4::from_diagonal(&Vector4::new(1e3, 1e3, 10.0, 10.0)),
        x_target: Vector4::new(1.2, 1.4, 0.0, 0.0),
        ..Default::default()
    };
    let noise = MotorNoise::new(Vector2::repeat(0.2), Vector2::repeat(0.05)).unwrap();
    (default_subject_arm(), QuadraticCost::new(w, None).unwrap(), Vector4::new(0.3, 0.6, 0.0, 0.0), noise)
}

#[test]
fn arm_reach_under_signal_dependent_noise_ilqg_has_lower_endpoint_variance_and_cost() {
    let (arm, cost, x0, noise) = reach();
    let (n, dt, b) = (50, 0.01, ControlBounds::unbounded());
    let ilqg = solve(arm, cost, n, dt, b, noise, &x0, None);
    let ilqr = solve(arm, cost, n, dt, b, MotorNoise::none(), &x0, None);
    assert_eq!(ilqg.status, Status::Converged);
    assert_eq!(ilqr.status, Status::Converged);
    let samples = 4_000;
    let c = compare(&arm, &cost, dt, &b, (&ilqg, &ilqr), &noise, samples, 11);
    let (((mg, seg), (mr, ser)), (md, sed), (vg, vr)) = ((c.ilqg, c.ilqr), c.gain, c.spread);
    println!(
        "arm reach, N = {samples}: E[J] iLQG {mg:.4} +- {seg:.4} (predicted {:.4}), iLQR {mr:.4} +- {ser:.4} (predicted {:.4} noise-free); \
         paired gain {md:.4} +- {sed:.4}; endpoint angle variance iLQG {vg:.3e}, iLQR {vr:.3e}, ratio {:.3}",
        ilqg.cost + ilqg.noise_cost,
        ilqr.cost,
        vg / vr
    );
    assert!(md > 5.0 * sed, "iLQG's lower expected cost must be resolved by the sample");
    assert!(vg < 0.9 * vr);
    // The second-order prediction is close to what the noisy plant delivers.
    assert!(((ilqg.cost + ilqg.noise_cost) - mg).abs() < 0.1 * mg);
}
