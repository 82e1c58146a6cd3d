//! glissade: should a planetary quadruped walk down a slope or lie on its belly and slide?
//!
//! This root package only gathers the workspace crates under one name, so that the
//! workspace-level acceptance tests (`tests/`) and benchmarks (`benches/`) can reach them:
//! [`model`] (the engine-free core: robot model, kinematics, scenario, observations),
//! [`sim`] (the rapier world and the ROS 2 bag), [`granular`] (the DEM bed and replay), [`regolith`] (the deformable lunar soil),
//! [`control`] (controllers), [`cot`] (energy and Cost of Transport) and [`study`] (the run
//! pipeline: episodes, records, sweeps, analysis). The binary is `glissade-cli`.

pub use glissade_control as control;
pub use glissade_cot as cot;
pub use glissade_granular as granular;
pub use glissade_model as model;
pub use glissade_regolith as regolith;
pub use glissade_sim as sim;
pub use glissade_study as study;
