//! An assist mode chosen by its name, with the settings only some modes take: the name and
//! the settings are checked before the bank's model is known, the mode is made once it is.

use ilqr::models::TwoLinkArm;

use crate::controller::AssistMode;
use crate::error::{invalid, Error};
use crate::myoelectric::EmgProportional;
use crate::transparent::{ExoCompensation, PamJoints};

/// The modes by name, in [`ModeName::ALL`]'s order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeName {
    LbcClock,
    LbcPhase,
    Transparent,
    EmgProportional,
}

impl ModeName {
    pub const ALL: [ModeName; 4] = [ModeName::LbcClock, ModeName::LbcPhase, ModeName::Transparent, ModeName::EmgProportional];

    /// The name [`AssistMode::as_str`] gives the mode.
    pub fn as_str(self) -> &'static str {
        match self {
            ModeName::LbcClock => "lbc-clock",
            ModeName::LbcPhase => "lbc-phase",
            ModeName::Transparent => "transparent",
            ModeName::EmgProportional => "emg-proportional",
        }
    }

    /// The mode called `name`.
    pub fn parse(name: &str) -> Result<Self, Error> {
        Self::ALL.into_iter().find(|m| m.as_str() == name).ok_or_else(|| {
            let names: Vec<_> = Self::ALL.iter().map(|m| m.as_str()).collect();
            Error::Mode(format!("mode must be one of {}, got {name:?}", names.join(", ")))
        })
    }

    /// `Ok` if this mode takes the setting `setting` ("exoskeleton" or "emg_gain"), which only
    /// "transparent" and "emg-proportional" take.
    pub fn takes(self, setting: &str) -> Result<(), Error> {
        let owner = match setting {
            "exoskeleton" => ModeName::Transparent,
            _ => ModeName::EmgProportional,
        };
        if self == owner {
            Ok(())
        } else {
            Err(Error::Mode(format!("{setting} is used only by mode '{}', not {:?}", owner.as_str(), self.as_str())))
        }
    }

    /// The mode for a bank planned on `model`: "transparent" needs `exoskeleton` (the robot's
    /// links alone) and a model with PAM joints (it inverts them), "emg-proportional" a model
    /// with PAM joints (their limits) and uses `emg_gain`.
    pub fn mode<M: PamJoints>(self, model: &M, exoskeleton: Option<TwoLinkArm>, emg_gain: f64) -> Result<AssistMode, Error> {
        match self {
            ModeName::LbcClock => Ok(AssistMode::LbcClock),
            ModeName::LbcPhase => Ok(AssistMode::LbcPhase),
            ModeName::EmgProportional => {
                let Some(pams) = model.pam_joints() else {
                    return invalid("blend", "mode 'emg-proportional' needs a bank planned on ArmPam (its PAMs' limits)");
                };
                Ok(AssistMode::EmgProportional(EmgProportional::new(emg_gain, [pams[0].p_max, pams[1].p_max])?))
            }
            ModeName::Transparent => {
                let Some(links) = exoskeleton else {
                    return invalid("exoskeleton", "mode 'transparent' needs the robot's links alone as a TwoLinkArm");
                };
                let Some(pams) = model.pam_joints() else {
                    return invalid("blend", "mode 'transparent' needs a bank planned on ArmPam (it inverts the PAM joints)");
                };
                Ok(AssistMode::Transparent(ExoCompensation::new(links, pams)?))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::myoelectric::DEFAULT_GAIN;
    use ilqr::models::{ArmPam, PamParams};

    fn links() -> TwoLinkArm {
        ilqr::testing::default_subject_arm()
    }

    #[test]
    fn names_round_trip_and_unknown_names_list_the_known() {
        for m in ModeName::ALL {
            assert_eq!(ModeName::parse(m.as_str()), Ok(m));
        }
        assert_eq!(ModeName::parse(crate::limits::DEFAULT_MODE), Ok(ModeName::LbcClock));
        let e = ModeName::parse("clock").unwrap_err().to_string();
        assert_eq!(e, "mode must be one of lbc-clock, lbc-phase, transparent, emg-proportional, got \"clock\"");
    }

    #[test]
    fn settings_belong_to_their_modes() {
        assert!(ModeName::Transparent.takes("exoskeleton").is_ok() && ModeName::EmgProportional.takes("emg_gain").is_ok());
        assert_eq!(ModeName::LbcPhase.takes("exoskeleton").unwrap_err().to_string(), "exoskeleton is used only by mode 'transparent', not \"lbc-phase\"");
        assert_eq!(ModeName::Transparent.takes("emg_gain").unwrap_err().to_string(), "emg_gain is used only by mode 'emg-proportional', not \"transparent\"");
    }

    #[test]
    fn modes_that_drive_the_pams_need_a_model_with_pams() {
        let plant = ArmPam::new(links(), [PamParams::default(); 2]).unwrap();
        assert_eq!(ModeName::LbcClock.mode(&links(), None, DEFAULT_GAIN), Ok(AssistMode::LbcClock));
        assert_eq!(ModeName::EmgProportional.mode(&plant, None, 0.5).unwrap().as_str(), "emg-proportional");
        assert_eq!(ModeName::Transparent.mode(&plant, Some(links()), DEFAULT_GAIN).unwrap().as_str(), "transparent");
        let e = ModeName::EmgProportional.mode(&links(), None, DEFAULT_GAIN).unwrap_err().to_string();
        assert!(e.starts_with("blend: mode 'emg-proportional' needs a bank planned on ArmPam"), "{e}");
        let e = ModeName::Transparent.mode(&plant, None, DEFAULT_GAIN).unwrap_err().to_string();
        assert!(e.starts_with("exoskeleton: mode 'transparent' needs"), "{e}");
        assert!(ModeName::Transparent.mode(&links(), Some(links()), DEFAULT_GAIN).unwrap_err().to_string().starts_with("blend: mode 'transparent'"));
    }
}
