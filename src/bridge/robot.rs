//! The robot model a node loads: the URDF its parameters name, or the bundled Dany Walker.

use pta_core::{ModelError, Params, RobotModel};
use std::path::Path;

/// The bundled Dany Walker URDF, compiled in.
pub const BUNDLED_URDF: &str = include_str!("../../urdf/dany_walker.urdf");

/// Loads the URDF named by `robot.urdf_path` (the bundled Dany Walker when empty).
pub fn load_model(params: &Params) -> Result<RobotModel, ModelError> {
    if params.robot.urdf_path.is_empty() {
        RobotModel::from_urdf_str(BUNDLED_URDF, "urdf/dany_walker.urdf (bundled)", params)
    } else {
        RobotModel::from_urdf_file(Path::new(&params.robot.urdf_path), params)
    }
}
