//! iLQR on the default throw: the pieces of one iteration over N = 400 knots, and a full
//! solve from the default warm start. iLQG on the wearer's muscle arm (its plan to 2 m,
//! `wearer_plan`): the pieces of one iteration (a rollout, the linearisation, the backward
//! pass), a cold solve from the wearer's first guess, and a re-plan warm-started from the
//! converged plan of a nearby target.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use goalassist_benches::{throw_problem, throw_warm_start, wearer_first_guess, wearer_plan, RELEASE_TARGETS};
use ilqr::backward_pass::backward_pass;
use ilqr::forward_pass::{forward_pass, rollout, Expansions};
use ilqr::{Cost, Dynamics, Ilqr, MotorNoise, Settings};
use std::hint::black_box;

const N: usize = 400;
const DT: f64 = 1e-3;

fn bench(c: &mut Criterion) {
    let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[1].1);
    let bounds = plant.control_limits();
    // A mid-solve nominal: a few iterations in from the warm start.
    let mut s = Ilqr::new(plant, cost, N, DT, bounds, Settings { max_iter: 3, ..Settings::default() }).unwrap();
    let sol = s.solve(&x0, Some(&throw_warm_start(N))).unwrap().clone();
    let (xs, us) = (sol.x.clone(), sol.u.clone());
    let lin: Vec<_> = (0..N).map(|t| plant.linearize(&xs[t], &us[t], DT)).collect();
    let exp: Vec<_> = (0..N).map(|t| cost.running_expansion(&xs[t], &us[t], DT)).collect();
    let term = cost.terminal_expansion(&xs[N]);
    let (mut gains, mut value) = (sol.gains.clone(), sol.value.clone());
    let (mut x_new, mut u_new) = (xs.clone(), us.clone());
    let (no_noise, mut noise_g) = (MotorNoise::none(), vec![Default::default(); N]);

    c.bench_function("armpam_linearize_n400", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for t in 0..N {
                acc += plant.linearize(&xs[t], &us[t], DT).f_x[(2, 4)] + cost.running_expansion(&xs[t], &us[t], DT).l;
            }
            black_box(acc)
        })
    });
    c.bench_function("armpam_backward_pass_n400", |b| {
        b.iter(|| black_box(backward_pass(&lin, &exp, &term, &us, &bounds, 0.0, &mut gains, &mut value, &no_noise, &mut noise_g, None)))
    });
    c.bench_function("armpam_forward_pass_n400", |b| {
        b.iter(|| black_box(forward_pass(&plant, &cost, DT, &bounds, &xs[0], None, &xs, &us, &gains, 1.0, &mut x_new, &mut u_new, None)))
    });
    // One iteration as the solver runs it: one backward pass along the expansions, one
    // full-step forward pass that writes the expansions along its trajectory.
    let ex = Expansions { lin: lin.clone(), exp: exp.clone(), terminal: term };
    let mut trial = ex.clone();
    c.bench_function("armpam_iteration_n400", |b| {
        b.iter(|| {
            let dv = backward_pass(&ex.lin, &ex.exp, &ex.terminal, &us, &bounds, 0.0, &mut gains, &mut value, &no_noise, &mut noise_g, None);
            black_box((dv, forward_pass(&plant, &cost, DT, &bounds, &xs[0], None, &xs, &us, &gains, 1.0, &mut x_new, &mut u_new, Some(&mut trial))))
        })
    });
    c.bench_function("armpam_solve_throw_2m", |b| {
        b.iter_batched(
            || Ilqr::new(plant, cost, N, DT, bounds, Settings::default()).unwrap(),
            |mut solver| black_box(solver.solve(&x0, Some(&throw_warm_start(N))).unwrap().iterations),
            BatchSize::SmallInput,
        )
    });
    let mut xr = xs.clone();
    c.bench_function("armpam_rollout_n400", |b| b.iter(|| black_box(rollout(&plant, &cost, DT, &us, &mut xr, None))));
    muscle_arm(c);
}

fn muscle_arm(c: &mut Criterion) {
    let p = wearer_plan();
    let (n, bounds) = (p.horizon, p.model.control_limits());
    let guess = wearer_first_guess(&p);
    let new_solver = || Ilqr::new(p.model, p.cost, n, p.dt, bounds, Settings::with_tolerance(500, 1e-4)).unwrap().with_motor_noise(p.noise).unwrap();
    // A mid-solve nominal: ten iterations in from the first guess.
    let mut s = Ilqr::new(p.model, p.cost, n, p.dt, bounds, Settings { max_iter: 10, ..Settings::with_tolerance(500, 1e-4) }).unwrap().with_motor_noise(p.noise).unwrap();
    let sol = s.solve(&p.x0, Some(&guess)).unwrap().clone();
    let (xs, us) = (sol.x.clone(), sol.u.clone());
    let lin: Vec<_> = (0..n).map(|t| p.model.linearize(&xs[t], &us[t], p.dt)).collect();
    let exp: Vec<_> = (0..n).map(|t| p.cost.running_expansion(&xs[t], &us[t], p.dt)).collect();
    let term = p.cost.terminal_expansion(&xs[n]);
    let (mut gains, mut value) = (sol.gains.clone(), sol.value.clone());
    let mut noise_g = vec![Default::default(); n];
    let mut xr = xs.clone();
    c.bench_function("muscle_arm_rollout_n400", |b| b.iter(|| black_box(rollout(&p.model, &p.cost, p.dt, &us, &mut xr, None))));
    c.bench_function("muscle_arm_linearize_n400", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for t in 0..n {
                acc += p.model.linearize(&xs[t], &us[t], p.dt).f_x[(2, 4)] + p.cost.running_expansion(&xs[t], &us[t], p.dt).l;
            }
            black_box(acc)
        })
    });
    c.bench_function("muscle_arm_ilqg_backward_pass_n400", |b| {
        b.iter(|| black_box(backward_pass(&lin, &exp, &term, &us, &bounds, 0.0, &mut gains, &mut value, &p.noise, &mut noise_g, None)))
    });
    let mut group = c.benchmark_group("muscle_arm_ilqg");
    group.sample_size(10);
    group.bench_function("solve_cold_2m", |b| {
        b.iter_batched(new_solver, |mut solver| black_box(solver.solve(&p.x0, Some(&guess)).unwrap().iterations), BatchSize::SmallInput)
    });
    // The re-plan: the converged plan for a target 5 cm (shoulder) further, the new target's solve.
    let mut near = p.cost.weights().clone();
    near.x_target[0] += 0.05;
    let near_cost = ilqr::QuadraticCost::new(near, None).unwrap();
    let mut first = Ilqr::new(p.model, near_cost, n, p.dt, bounds, Settings::with_tolerance(500, 1e-4)).unwrap().with_motor_noise(p.noise).unwrap();
    let previous = first.solve(&p.x0, Some(&guess)).unwrap().u.clone();
    group.bench_function("replan_warm_2m", |b| {
        b.iter_batched(new_solver, |mut solver| black_box(solver.solve(&p.x0, Some(&previous)).unwrap().iterations), BatchSize::SmallInput)
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
