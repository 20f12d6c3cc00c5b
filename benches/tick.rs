//! One control tick: an LBC blend of two ArmPam policies, and a full `AssistController::tick`
//! in each assist mode (lbc-clock, lbc-phase, transparent, emg-proportional) and in lbc-clock
//! with the goal estimate refined during the movement
//! (criterion reports the median; p99.9 comes from `tick_latency`). The arm is held at the
//! start, so lbc-phase aligns every knot each tick: its worst case.

use criterion::{criterion_group, criterion_main, Criterion};
use goalassist_benches::{controller_in, measurement, refining_controller, throw_bank};
use nalgebra::SVector;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let bank = throw_bank(lbc::DEFAULT_TEMPERATURE);
    let x = SVector::<f64, 8>::from([-0.2, 0.5, 3.0, 2.0, 0.3, 0.2, 0.3, 0.2]);
    let w = [0.4, 0.6];
    let mut alphas = [0.0; 2];
    let mut k = 0usize;
    c.bench_function("blend_tick_2_policies", |b| {
        b.iter(|| {
            k = (k + 1) % 400;
            black_box(bank.control(black_box(&x), k, &w, &mut alphas).unwrap())
        })
    });

    // Controller in its assisting phase (onset detected, blending every tick), one bench per
    // assist mode: the rest ticks that lead up to each onset are run outside the timed part.
    // And lbc-clock refining its goal estimate (a 30-sample window mean every 10 ticks, the
    // weights moved every tick).
    for (name, mode) in [("controller_tick", "lbc-clock"), ("controller_tick_lbc_phase", "lbc-phase"), ("controller_tick_transparent", "transparent"), ("controller_tick_emg_proportional", "emg-proportional"), ("controller_tick_refined", "refined")] {
        let mut ctrl = if mode == "refined" { refining_controller() } else { controller_in(mode) };
        let (rest, moving) = (measurement(false), measurement(true));
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                let mut done = 0u64;
                while done < iters {
                    ctrl.reset();
                    for j in 0..120 {
                        ctrl.tick(j as f64 * 1e-3, &rest);
                    }
                    let n = (iters - done).min(399);
                    let t0 = std::time::Instant::now();
                    for j in 0..n {
                        black_box(ctrl.tick(0.12 + j as f64 * 1e-3, black_box(&moving)));
                    }
                    total += t0.elapsed();
                    done += n;
                }
                total
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
