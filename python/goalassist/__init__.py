"""goalassist: intention-driven optimal assistive control of pneumatic exoskeletons.

Plant models (Rust core)
    TwoLinkArm, PamParams, ArmPam, LinearModel, MuscleArm, MuscleArmPam, PRESSURE_MAX (the PAMs' 0.8 MPa)
Wearer and task
    Subject, ExoskeletonLinks, ThrowTask, ball_flight, BallFlight
Optimal control
    Cost, solve, Solution, MotorNoise, Solver, solve_many, ThrowWeights, plan_throw, Policy
Blending and the online controller (Rust core)
    BlendedPolicy, WeightMap, calibrate_weights, calibrated_range, goal_weights, AssistController,
    plan_bank, BankDesign,
    save_policies, load_policies, PolicyFileError
EMG and motor-goal estimation
    CausalEnvelope, envelope, mvc_amplitude, percent_mvc, motion_onset,
    Trial, TrialSet, TrialFileError, save_trials, load_trials, read_c3d,
    onset_features, trial_features, feature_window, select_latency, LatencySelection,
    GoalEstimator, EstimatorFileError
Seeing a throw
    animate_throw, ThrowAnimation, draw_throw, plot_trial
Warnings
    OutOfRangeWarning
Recordings and the controller they feed
    load_any_trials, load_recording, read_xdf, Recording, RecordingFileError, assist_controller

Applications built on these names (imported by their own names, never loaded by this module):
``goalassist.wearer`` (the simulated wearer, `SimulatedSubject`), ``goalassist.study`` (the
simulated assist study, `run_study`) and ``goalassist.realtime`` (the live loop on LSL streams).
"""

from importlib.metadata import PackageNotFoundError as _PackageNotFoundError
from importlib.metadata import version as _version

try:
    __version__ = _version("goalassist")
except _PackageNotFoundError:  # run from a source tree that was never installed
    __version__ = "0+unknown"

from ._core import PRESSURE_MAX, ArmPam, AssistController, BlendedPolicy, LinearModel, MuscleArm, MuscleArmPam, PamParams, PolicyFileError, TwoLinkArm, WeightMap
from ._lazy import lazy_names
from ._validation import OutOfRangeWarning

#: Where each public name lives. They load on first use (PEP 562), so that ``import goalassist``
#: costs the Rust core and numpy only: the plotting (matplotlib), signal processing (scipy),
#: estimation (scikit-learn) and file-reading code load when a name of theirs is used.
_HOMES = {
    "animation": ("ThrowAnimation", "animate_throw", "draw_throw"),
    "bank_design": ("BankDesign", "plan_bank"),
    "blend": ("calibrate_weights", "calibrated_range", "goal_weights"),
    "emg": ("CausalEnvelope", "envelope", "motion_onset", "mvc_amplitude", "percent_mvc"),
    "estimator": ("EstimatorFileError", "GoalEstimator"),
    "features": ("LatencySelection", "feature_window", "onset_features", "select_latency", "trial_features"),
    "assist": ("assist_controller",),
    "refinement": ("Refinement", "fit_refinement", "movement_features"),
    "recordings": ("Recording", "RecordingFileError", "load_any_trials", "load_recording", "read_xdf"),
    "planning": ("Cost", "MotorNoise", "Policy", "Solution", "Solver", "ThrowWeights", "plan_throw", "solve", "solve_many"),
    "policy_io": ("load_policies", "save_policies"),
    "subject": ("ExoskeletonLinks", "Subject"),
    "throw": ("BallFlight", "ThrowTask", "ball_flight"),
    "trial_plots": ("plot_trial",),
    "trials": ("Trial", "TrialFileError", "TrialSet", "load_trials", "read_c3d", "save_trials"),
}
__all__ = [
    "ArmPam",
    "PRESSURE_MAX",
    "AssistController",
    "BallFlight",
    "BankDesign",
    "BlendedPolicy",
    "CausalEnvelope",
    "Cost",
    "ExoskeletonLinks",
    "OutOfRangeWarning",
    "EstimatorFileError",
    "GoalEstimator",
    "LatencySelection",
    "LinearModel",
    "MotorNoise",
    "MuscleArm",
    "MuscleArmPam",
    "PamParams",
    "Policy",
    "PolicyFileError",
    "Solution",
    "Solver",
    "Subject",
    "ThrowAnimation",
    "ThrowTask",
    "ThrowWeights",
    "Trial",
    "TrialFileError",
    "TrialSet",
    "TwoLinkArm",
    "WeightMap",
    "animate_throw",
    "assist_controller",
    "ball_flight",
    "calibrate_weights",
    "calibrated_range",
    "goal_weights",
    "draw_throw",
    "envelope",
    "feature_window",
    "load_any_trials",
    "load_policies",
    "load_recording",
    "load_trials",
    "motion_onset",
    "mvc_amplitude",
    "onset_features",
    "percent_mvc",
    "plan_bank",
    "plan_throw",
    "plot_trial",
    "read_c3d",
    "read_xdf",
    "Recording",
    "RecordingFileError",
    "Refinement",
    "fit_refinement",
    "movement_features",
    "save_policies",
    "save_trials",
    "select_latency",
    "solve",
    "solve_many",
    "trial_features",
]

__getattr__, __dir__ = lazy_names(__name__, _HOMES, __all__, submodules=True)
