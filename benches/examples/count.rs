//! A fixed workload for instruction counts (`valgrind --tool=callgrind`), repeatable on a
//! loaded machine where criterion's timings are not: `count tick|step|solve`.
//! tick: 10 000 assisting controller ticks; step: 100 000 ArmPam steps and 100 000
//! linearisations; solve: one default throw solve (2 m) from the warm start; reach50 /
//! reach500: 20 solves of the torque-driven reach of `benches/compare_peers.py` (N = 50,
//! dt = 10 ms / N = 500, dt = 1 ms, tol 1e-12) on a reused solver.

use goalassist_benches::{controller, default_arm_pam, measurement, throw_problem, throw_warm_start, RELEASE_TARGETS};
use ilqr::{ControlBounds, CostWeights, Dynamics, Ilqr, QuadraticCost, Settings, TwoLinkArm, TwoLinkArmParams};
use nalgebra::{Matrix2, Matrix4, SVector, Vector4};
use std::hint::black_box;

fn main() {
    let what = std::env::args().nth(1).unwrap_or_default();
    match what.as_str() {
        "tick" => {
            let mut ctrl = controller();
            let (rest, moving) = (measurement(false), measurement(true));
            for _ in 0..25 {
                ctrl.reset();
                for j in 0..120 {
                    ctrl.tick(j as f64 * 1e-3, &rest);
                }
                for j in 0..399 {
                    black_box(ctrl.tick(0.12 + j as f64 * 1e-3, black_box(&moving)));
                }
            }
        }
        "step" => {
            let plant = default_arm_pam();
            let mut x = SVector::<f64, 8>::from([0.2, 0.9, 3.0, 4.0, 0.3, 0.5, 0.3, 0.5]);
            let u = SVector::<f64, 2>::new(0.4, 0.6);
            for _ in 0..100_000 {
                black_box(plant.step(black_box(&x), black_box(&u), 1e-3));
                black_box(plant.linearize(black_box(&x), black_box(&u), 1e-3));
                x = black_box(x);
            }
        }
        "solve" => {
            let (plant, cost, x0) = throw_problem(RELEASE_TARGETS[1].1);
            let mut s = Ilqr::new(plant, cost, 400, 1e-3, plant.control_limits(), Settings::default()).unwrap();
            black_box(s.solve(&x0, Some(&throw_warm_start(400))).unwrap().iterations);
        }
        "reach50" | "reach500" => {
            let (n, dt) = if what == "reach50" { (50, 1e-2) } else { (500, 1e-3) };
            let (arm, cost, x0) = reach_problem();
            let settings = Settings::with_tolerance(1000, 1e-12);
            let mut s = Ilqr::new(arm, cost, n, dt, ControlBounds::unbounded(), settings).unwrap();
            let t0 = std::time::Instant::now();
            for _ in 0..20 {
                black_box(s.solve(black_box(&x0), None).unwrap().iterations);
            }
            let us = t0.elapsed().as_secs_f64() * 1e6 / 20.0;
            eprintln!("{what}: {} outer iterations, cost {:.12}, {us:.1} us per solve", s.solution().trace.len(), s.solution().cost);
        }
        _ => eprintln!("usage: count tick|step|solve|reach50|reach500"),
    }
}

/// `tests/reference/peers.py::reach_problem`: the default subject's arm without damping, from
/// hanging to `q = (1.2, 1.0), qd = (3, 2)` in 0.5 s.
fn reach_problem() -> (TwoLinkArm, QuadraticCost<4, 2>, Vector4<f64>) {
    let arm = TwoLinkArm::new(TwoLinkArmParams { damping: [0.0, 0.0], ..*ilqr::testing::default_subject_arm().params() }).unwrap();
    let mut w = CostWeights::<4, 2>::default();
    w.r = Matrix2::identity() * 0.1;
    w.q = Matrix4::from_diagonal(&Vector4::new(0.0, 0.0, 0.01, 0.01));
    w.qf = Matrix4::from_diagonal(&Vector4::new(2e4, 2e4, 2e3, 2e3));
    w.x_target = Vector4::new(1.2, 1.0, 3.0, 2.0);
    (arm, QuadraticCost::new(w, None).unwrap(), Vector4::new(0.0, 0.1, 0.0, 0.0))
}
