//! pta_walker: walking trajectories for small bipeds, after Cuevas et al., "Polynomial
//! Trajectory Algorithm for a Biped Robot".

pub mod ros;
