//! Plant models: the rigid arm, the pneumatic muscle, their composition, and a linear model.

pub mod arm_pam;
pub mod linear;
pub mod pam;
pub mod two_link_arm;

pub use arm_pam::ArmPam;
pub use linear::LinearModel;
pub use pam::PamParams;
pub use two_link_arm::{TwoLinkArm, TwoLinkArmParams};
