//! glissade: should a planetary quadruped walk down a slope or lie on its belly and slide?
//!
//! This root package only gathers the workspace crates under one name, so that the
//! workspace-level acceptance tests (`tests/`) and benchmarks (`benches/`) can reach them:
//! [`sim`] (robot model, kinematics, rapier world), [`control`] (controllers),
//! [`cot`] (energy and Cost of Transport) and [`cli`] (episodes and the `glissade` binary).

pub use glissade_cli as cli;
pub use glissade_control as control;
pub use glissade_cot as cot;
pub use glissade_sim as sim;
