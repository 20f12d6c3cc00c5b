//! One throw of the simulated wearer, one 1 ms tick at a time.
//!
//! At tick `i` the wearer (in this order): records the true state; senses it (joint state with
//! noise into the proprioceptive delay line, the hand with noise into the visual one); moves
//! its lagged estimate on by one tick with the delayed samples; predicts the state at
//! `j = i + emd`, the tick its command will act at; tests the release rule on that prediction;
//! issues `u_j` (the feedback plan, clipped); records the efference copy (the mean drive of
//! `u_j`), what reaches the muscles at `j` (`u_j` with its motor noise) and the EMG of the
//! noisy command issued now (two 2 kHz samples, one at tick 0). `tick(command)` then steps the
//! true plant with the excitation acting at `i` and the robot's PAM command made safe.
//!
//! Every random draw comes in with the set-up (`Draws`), one row per tick (per EMG sample for
//! the carrier and amplifier noise): the throw is a function of its set-up.

use ilqr::models::two_link_arm::hand_position;
use ilqr::MuscleArm;
use nalgebra::{Vector2, Vector4};

use crate::command::{FeedbackPlan, State};
use crate::electrodes::{Electrodes, Emg};
use crate::error::Error;
use crate::estimator::{DelayedEstimator, EfferenceCopy, InternalModel, SensorNoise, Vision};
use crate::motor_noise::{Excitation, MotorNoise};
use crate::plant::{Plant, PlantState};
use crate::release::{Release, ReleaseBy, ReleaseRule};
use crate::sensing::DelayLine;

/// The noise of one throw, drawn beforehand (by the caller's random streams).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Draws {
    /// Standard normal motor noise per tick a command acts at (`n_ref` rows).
    pub motor: Vec<Excitation>,
    /// Proprioceptive noise (rad, rad/s) per tick (`latest + 1` rows).
    pub proprio: Vec<Vector4<f64>>,
    /// Visual noise of the hand (m) per tick (`latest + 1` rows).
    pub vision: Vec<Vector2<f64>>,
    /// EMG carrier and amplifier noise per 2 kHz sample (`2 latest + 1` rows).
    pub carrier: Vec<Emg>,
    pub sensor: Vec<Emg>,
    /// Error of the pressure sensors (MPa) per tick (`latest + 1` rows; zeros without the robot).
    pub pressure: Vec<Vector2<f64>>,
}

/// Everything a throw needs, fixed before its first tick.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrowSetup {
    pub plant: Plant,
    /// The true state at tick 0 (the hold), in the plant's first `nx` entries.
    pub x0: PlantState,
    /// The excitations of the hold (acting before the first command does).
    pub u_hold: Excitation,
    pub model: InternalModel<MuscleArm>,
    pub dt: f64,
    /// Electro-mechanical, proprioceptive and visual delays (ticks).
    pub emd: usize,
    pub proprio_delay: usize,
    pub vision_delay: usize,
    /// Noise the estimator assumes on the senses, and the motor noise (true and assumed).
    pub sensor_noise: SensorNoise,
    pub vision_noise: f64,
    /// Upper arm and forearm-to-ball lengths (m): the hand the wearer sees.
    pub lengths: [f64; 2],
    pub release: ReleaseRule,
    /// The movement onset (the release rule is off before it).
    pub onset: usize,
    /// The latest release tick (the guard; the release tick of the clock rule).
    pub latest: usize,
    pub feedback: FeedbackPlan,
    pub electrodes: Electrodes,
    pub draws: Draws,
}

/// Per-tick records, preallocated for the longest throw.
#[derive(Debug, Clone, PartialEq)]
pub struct Records {
    /// True plant state at each tick.
    pub states: Vec<PlantState>,
    /// The joint state as sensed (with noise) at each tick.
    pub sensed: Vec<Vector4<f64>>,
    /// The lagged estimate after each tick's update (of tick `i - d_p`).
    pub estimates: Vec<State>,
    /// Raw EMG (V) per 2 kHz sample.
    pub emg: Vec<Emg>,
    /// The safe PAM command applied during each tick (MPa).
    pub pressure_ref: Vec<Vector2<f64>>,
    /// By the tick a command acts at: as issued, its mean drive (the efference copy), and what
    /// reached the muscles.
    pub intended: Vec<Excitation>,
    pub expected: Vec<Excitation>,
    pub actual: Vec<Excitation>,
}

#[derive(Debug, Clone)]
pub struct ThrowRun {
    plant: Plant,
    dt: f64,
    emd: usize,
    noise: MotorNoise,
    lengths: [f64; 2],
    feedback: FeedbackPlan,
    electrodes: Electrodes,
    draws: Draws,
    estimator: DelayedEstimator<MuscleArm, 10, 6>,
    proprio: DelayLine<4>,
    vision: DelayLine<2>,
    release: Release,
    records: Records,
    x: PlantState,
    i: usize,
}

fn check_rows(name: &'static str, found: usize, expected: usize) -> Result<(), Error> {
    if found == expected {
        Ok(())
    } else {
        Err(Error::Rows { name, expected, found })
    }
}

impl ThrowRun {
    /// Check the set-up, allocate every record and arrive at tick 0.
    pub fn new(s: ThrowSetup) -> Result<Self, Error> {
        Self::check(&s)?;
        let (n_ticks, n_ref, n_emg) = (s.latest + 1, s.latest + s.emd + 1, 2 * s.latest + 1);
        let mut records = Records {
            states: vec![PlantState::zeros(); n_ticks],
            sensed: vec![Vector4::zeros(); n_ticks],
            estimates: vec![State::zeros(); n_ticks],
            emg: vec![Emg::zeros(); n_emg],
            pressure_ref: vec![Vector2::zeros(); n_ticks],
            intended: vec![Excitation::zeros(); n_ref],
            expected: vec![Excitation::zeros(); n_ref],
            actual: vec![Excitation::zeros(); n_ref],
        };
        // Before the first command acts, the hold does.
        let expected_hold = s.sensor_noise.motor.expected(&s.u_hold);
        for t in 0..s.emd {
            records.intended[t] = s.u_hold;
            records.expected[t] = expected_hold;
            records.actual[t] = s.sensor_noise.motor.perturb(&s.u_hold, &s.draws.motor[t]);
        }
        let joints = s.x0.fixed_rows::<4>(0).into_owned();
        let mut estimate0 = State::zeros();
        estimate0.fixed_rows_mut::<4>(0).copy_from(&joints);
        estimate0.fixed_rows_mut::<6>(4).copy_from(&expected_hold);
        let vision = Vision { lengths: s.lengths, noise: s.vision_noise, lag: s.vision_delay - s.proprio_delay };
        // The estimate runs d_p ticks behind; its first update is of tick -d_p.
        let estimator = DelayedEstimator::new(s.model, estimate0, s.dt, -(s.proprio_delay as i64) - 1, s.sensor_noise, Some(vision))?;
        let hand = hand_position(s.lengths, &Vector2::new(s.x0[0], s.x0[1]));
        let mut run = Self {
            plant: s.plant,
            dt: s.dt,
            emd: s.emd,
            noise: s.sensor_noise.motor,
            lengths: s.lengths,
            feedback: s.feedback,
            electrodes: s.electrodes,
            draws: s.draws,
            estimator,
            proprio: DelayLine::new(s.proprio_delay, joints),
            vision: DelayLine::new(s.vision_delay, hand),
            release: Release::new(s.release, s.onset, s.latest),
            records,
            x: s.x0,
            i: 0,
        };
        run.arrive();
        Ok(run)
    }

    fn check(s: &ThrowSetup) -> Result<(), Error> {
        let limit = ilqr::limits::MAX_HORIZON;
        for (name, v) in [("latest", s.latest), ("emd", s.emd), ("vision_delay", s.vision_delay)] {
            if v > limit {
                return crate::error::invalid(name, format!("must be at most {limit} ticks, got {v}"));
            }
        }
        let (n_ticks, n_ref, n_emg) = (s.latest + 1, s.latest + s.emd + 1, 2 * s.latest + 1);
        if !(s.dt.is_finite() && s.dt > 0.0) {
            return crate::error::invalid("dt", format!("must be finite and > 0, got {}", s.dt));
        }
        if s.proprio_delay == 0 || s.vision_delay < s.proprio_delay {
            return crate::error::invalid("delays", format!("need 1 <= proprioceptive <= visual delay, got {} and {}", s.proprio_delay, s.vision_delay));
        }
        if s.onset > s.latest {
            return crate::error::invalid("onset", format!("must not be after the latest release tick {}, got {}", s.latest, s.onset));
        }
        // Named as the Python arguments are.
        check_rows("u_ref", s.feedback.len(), n_ref)?;
        check_rows("xi", s.draws.motor.len(), n_ref)?;
        check_rows("proprio_noise", s.draws.proprio.len(), n_ticks)?;
        check_rows("vision_draws", s.draws.vision.len(), n_ticks)?;
        check_rows("carrier", s.draws.carrier.len(), n_emg)?;
        check_rows("sensor", s.draws.sensor.len(), n_emg)?;
        check_rows("pressure_noise", s.draws.pressure.len(), n_ticks)?;
        let d = &s.draws;
        let finite = d.motor.iter().flat_map(|v| v.iter()).chain(d.proprio.iter().flat_map(|v| v.iter())).chain(d.vision.iter().flat_map(|v| v.iter()));
        let finite = finite.chain(d.carrier.iter().flat_map(|v| v.iter())).chain(d.sensor.iter().flat_map(|v| v.iter())).chain(d.pressure.iter().flat_map(|v| v.iter()));
        if !finite.chain(s.x0.iter()).chain(s.u_hold.iter()).all(|v| v.is_finite()) {
            return Err(Error::NonFinite { name: "draws/x0/u_hold" });
        }
        if s.x0.iter().skip(s.plant.nx()).any(|&v| v != 0.0) {
            return crate::error::invalid("x0", format!("the plant has {} states; the rest must be 0", s.plant.nx()));
        }
        Ok(())
    }

    /// The wearer's part of the current tick (module docs).
    fn arrive(&mut self) {
        let i = self.i;
        self.records.states[i] = self.x;
        let y = self.x.fixed_rows::<4>(0) + self.draws.proprio[i];
        self.records.sensed[i] = y;
        self.proprio.push(y);
        self.vision.push(hand_position(self.lengths, &Vector2::new(self.x[0], self.x[1])) + self.draws.vision[i]);
        let commands = EfferenceCopy(&self.records.expected);
        self.estimator.update(commands, &self.proprio.delayed(), Some(&self.vision.delayed()));
        self.records.estimates[i] = *self.estimator.x();
        // The estimate is of tick i - d_p; the command acts at j = i + emd.
        let j = i + self.emd;
        let x_hat = self.estimator.predict(commands, self.proprio.delay() + self.emd);
        self.release.check(i, j, &Vector2::new(x_hat[0], x_hat[1]));
        let u = self.feedback.command(j, &x_hat);
        self.records.intended[j] = u;
        self.records.expected[j] = self.noise.expected(&u);
        self.records.actual[j] = self.noise.perturb(&u, &self.draws.motor[j]);
        for row in Self::emg_rows_of(i) {
            // Row r carries the command issued at tick r / 2 (it acts emd ticks later).
            let issued = &self.records.actual[row / 2 + self.emd];
            self.records.emg[row] = self.electrodes.sample(issued, &self.draws.carrier[row], &self.draws.sensor[row]);
        }
    }

    /// The 2 kHz EMG samples new at tick `i`.
    fn emg_rows_of(i: usize) -> std::ops::Range<usize> {
        (2 * i).saturating_sub(1)..2 * i + 1
    }

    /// Apply the PAM `command` (MPa; made safe) for one tick and arrive at the next.
    pub fn tick(&mut self, command: &Vector2<f64>) -> Result<(), Error> {
        if self.done() {
            return Err(Error::Over);
        }
        let i = self.i;
        let pressure_ref = self.plant.safe_pressure(command);
        self.records.pressure_ref[i] = pressure_ref;
        self.x = self.plant.step(&self.x, &self.records.actual[i], &pressure_ref, self.dt);
        self.i += 1;
        self.arrive();
        Ok(())
    }

    /// Tick with the PAMs vented until the release.
    pub fn run_vented(&mut self) {
        while self.tick(&Vector2::zeros()).is_ok() {}
    }

    /// The ball is released: no more ticks.
    pub fn done(&self) -> bool {
        self.i == self.release.tick()
    }

    /// The current tick.
    pub fn tick_index(&self) -> usize {
        self.i
    }

    pub fn release(&self) -> &Release {
        &self.release
    }

    pub fn release_by(&self) -> ReleaseBy {
        self.release.by()
    }

    /// The true state now.
    pub fn state(&self) -> &PlantState {
        &self.x
    }

    /// Replace the true state (an outside push on the arm); the wearer senses it from the next
    /// tick on. Non-finite entries or entries beyond the plant's states are refused.
    pub fn set_state(&mut self, x: PlantState) -> Result<(), Error> {
        if x.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite { name: "x" });
        }
        if x.iter().skip(self.plant.nx()).any(|&v| v != 0.0) {
            return crate::error::invalid("x", format!("the plant has {} states", self.plant.nx()));
        }
        self.x = x;
        Ok(())
    }

    /// The raw EMG samples new at the current tick (two, one at tick 0).
    pub fn emg_now(&self) -> &[Emg] {
        &self.records.emg[Self::emg_rows_of(self.i)]
    }

    /// The pressures the robot's sensors read now, with their error (zeros without the robot).
    pub fn sensed_pressure(&self) -> Vector2<f64> {
        if self.plant.has_robot() {
            self.plant.pressures(&self.x) + self.draws.pressure[self.i]
        } else {
            Vector2::zeros()
        }
    }

    pub fn records(&self) -> &Records {
        &self.records
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }
}
