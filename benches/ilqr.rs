//! iLQR on the default throw: the pieces of one iteration over N = 400 knots, and a full
//! solve from the default warm start.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use goalassist_benches::{throw_problem, throw_warm_start, RELEASE_TARGETS};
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
}

criterion_group!(benches, bench);
criterion_main!(benches);
