//! A whole throw of `ThrowRun`: its ticks allocate nothing, venting through `run_vented` is
//! ticking 0 MPa bit for bit (so a robot held at 0 MPa gives the no-assist throw), the wearer
//! does not react to a push before its delays, and a bad set-up is refused by name.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use ilqr::testing::{default_muscle_arm, default_muscle_arm_pam};
use nalgebra::{SMatrix, SVector, Vector2, Vector4};
use wearer::command::{Gain, State};
use wearer::electrodes::Emg;
use wearer::motor_noise::Excitation;
use wearer::plant::PlantState;
use wearer::{Draws, Electrodes, Error, FeedbackPlan, InternalModel, MotorNoise, Plant, ReleasePlane, ReleaseRule, SensorNoise, ThrowRun, ThrowSetup};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const EMD: usize = 20;
const PROPRIO: usize = 30;
const VISION: usize = 120;
const ONSET: usize = 100;
const LATEST: usize = 400;

/// Standard-normal-sized numbers from a fixed recipe (no random stream needed).
fn draw(k: usize) -> f64 {
    ((k as f64 * 12.9898).sin() * 43_758.545).fract() * 2.0
}

fn rows<const N: usize>(n: usize, salt: usize, scale: f64) -> Vec<SVector<f64, N>> {
    (0..n).map(|r| SVector::from_fn(|c, _| scale * draw(salt + r * N + c))).collect()
}

/// The default wearer in the default PAMs, a posture feedback around its hold and another
/// feedforward from the onset, under which the hand moves back through the release plane.
fn setup() -> ThrowSetup {
    let n_ref = LATEST + EMD + 1;
    let mut x_hold = State::zeros();
    x_hold[0] = 0.3;
    x_hold[1] = 1.2;
    x_hold.fixed_rows_mut::<6>(4).fill(0.1);
    let u_ref = (0..n_ref).map(|j| if j < ONSET { Excitation::repeat(0.1) } else { Excitation::from([0.6, 0.05, 0.4, 0.05, 0.5, 0.05]) }).collect();
    let gains = vec![Gain::from_fn(|r, c| if c < 4 { -0.05 * (r as f64 - 2.5) } else { 0.0 }); n_ref];
    let mut x0 = PlantState::zeros();
    x0.fixed_rows_mut::<10>(0).copy_from(&x_hold);
    let mixing = SMatrix::<f64, 8, 6>::from_fn(|r, c| if r % 6 == c { 1.0 } else if (r + 1) % 6 == c { 0.2 } else { 0.0 });
    ThrowSetup {
        plant: Plant::Worn(default_muscle_arm_pam()),
        x0,
        u_hold: Excitation::repeat(0.1),
        model: InternalModel { rest: default_muscle_arm(), moving: default_muscle_arm(), onset: ONSET as i64 },
        dt: 1e-3,
        emd: EMD,
        proprio_delay: PROPRIO,
        vision_delay: VISION,
        sensor_noise: SensorNoise { angle: 0.02, velocity: 0.1, motor: MotorNoise::new(0.05, 0.01).unwrap() },
        vision_noise: 0.05,
        lengths: [0.3, 0.35],
        release: ReleaseRule::Sensed { plane: ReleasePlane { point: Vector2::new(0.37, 0.0), direction: Vector2::new(-1.0, 0.0), lengths: [0.3, 0.35] }, jitter: 3 },
        onset: ONSET,
        latest: LATEST,
        feedback: FeedbackPlan::new(u_ref, vec![x_hold; n_ref], gains, vec![0.0; n_ref], None).unwrap(),
        electrodes: Electrodes::new(mixing, Emg::repeat(1e-3), -1.5).unwrap(),
        draws: Draws {
            motor: rows(n_ref, 1, 1.0),
            proprio: rows::<4>(LATEST + 1, 2, 0.01),
            vision: rows::<2>(LATEST + 1, 3, 0.02),
            carrier: rows(2 * LATEST + 1, 4, 1.0),
            sensor: rows(2 * LATEST + 1, 5, 1e-5),
            pressure: rows::<2>(LATEST + 1, 6, 0.005),
        },
    }
}

#[test]
fn a_tick_allocates_nothing() {
    let mut run = ThrowRun::new(setup()).unwrap();
    let before = allocations();
    let mut ticks = 0;
    while run.tick(&Vector2::new(0.2, 0.1)).is_ok() {
        ticks += 1;
    }
    let after = allocations();
    assert!(ticks > 200, "the throw must run for this to mean anything ({ticks} ticks)");
    assert_eq!(after - before, 0, "{} allocations in {ticks} ticks", after - before);
}

#[test]
fn venting_to_the_release_is_ticking_zero_pressure_bit_for_bit() {
    let mut vented = ThrowRun::new(setup()).unwrap();
    vented.run_vented();
    let mut ticked = ThrowRun::new(setup()).unwrap();
    while ticked.tick(&Vector2::zeros()).is_ok() {}
    assert!(vented.done() && vented.release().trigger().is_some(), "released by the plane");
    assert_eq!(vented.records(), ticked.records());
    assert_eq!(vented.release(), ticked.release());
    assert_eq!(ticked.tick(&Vector2::zeros()), Err(Error::Over));
}

#[test]
fn a_push_on_the_arm_is_not_answered_before_the_delays() {
    // A 1 rad/s kick at tick t0, sensed from t0 + 1: commands issued at tick i act at i + emd
    // and answer the kick from i = t0 + 1 + d_p on.
    let t0 = 60;
    let runs: Vec<ThrowRun> = [false, true]
        .iter()
        .map(|&kick| {
            let mut run = ThrowRun::new(setup()).unwrap();
            for i in 0..t0 + 80 {
                if kick && i == t0 {
                    let mut x = *run.state();
                    x[2] += 1.0;
                    run.set_state(x).unwrap();
                }
                run.tick(&Vector2::zeros()).unwrap();
            }
            run
        })
        .collect();
    let (a, b) = (&runs[0].records().intended, &runs[1].records().intended);
    let first = (0..t0 + 80).find(|&i| a[i + EMD] != b[i + EMD]);
    assert_eq!(first, Some(t0 + 1 + PROPRIO));
}

#[test]
fn bad_set_ups_are_refused_naming_what_is_wrong() {
    let mut s = setup();
    s.draws.motor.pop();
    assert_eq!(ThrowRun::new(s).err(), Some(Error::Rows { name: "xi", expected: LATEST + EMD + 1, found: LATEST + EMD }));
    let mut s = setup();
    s.draws.proprio[3] = Vector4::repeat(f64::NAN);
    assert!(matches!(ThrowRun::new(s), Err(Error::NonFinite { .. })));
    let mut s = setup();
    s.vision_delay = PROPRIO - 1;
    assert!(matches!(ThrowRun::new(s), Err(Error::Invalid { name: "delays", .. })));
    let mut s = setup();
    s.plant = Plant::Alone(default_muscle_arm());
    s.x0[10] = 0.3; // a pressure on a plant without PAMs
    assert!(matches!(ThrowRun::new(s), Err(Error::Invalid { name: "x0", .. })));
    let mut run = ThrowRun::new(setup()).unwrap();
    assert!(run.set_state(PlantState::repeat(f64::INFINITY)).is_err());
}

