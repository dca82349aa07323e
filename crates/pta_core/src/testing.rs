//! Test support, for the unit tests and (included by path) the property tests: the node's
//! bundled parameter file (`params/dany_walker.yaml`) as a configuration, read with the
//! parameter-file grammar crate (a dev-dependency only), and the bundled URDF as a model.

use pta_core::{ModelError, Params, RobotModel, Value};

/// The bundled Dany Walker parameters, as the node loads them for `/pta_walker`.
pub(crate) fn bundled_params() -> Result<Params, String> {
    let text = include_str!("../../../params/dany_walker.yaml");
    let file =
        ros_args::parse_params_yaml(text, "params/dany_walker.yaml").map_err(|e| e.to_string())?;
    let mut p = Params::built_in();
    for (key, value) in file.for_node("/pta_walker") {
        if key == "record_path" || key.starts_with("realtime.") {
            continue; // the node's settings, not the walker's
        }
        let v = match value {
            ros_args::ParamValue::Bool(b) => Value::Bool(b),
            ros_args::ParamValue::Integer(i) => Value::Integer(i),
            ros_args::ParamValue::Double(d) => Value::Double(d),
            ros_args::ParamValue::String(s) => Value::String(s),
            ros_args::ParamValue::StringArray(a) => Value::StringArray(a),
            other => return Err(format!("{key}: unexpected value {other}")),
        };
        p.set(&key, &v).map_err(|e| e.to_string())?;
    }
    p.validate().map_err(|e| e.to_string())?;
    Ok(p)
}

/// The bundled Dany Walker URDF as a model for `params`.
pub(crate) fn bundled_model(params: &Params) -> Result<RobotModel, ModelError> {
    let urdf = include_str!("../../../urdf/dany_walker.urdf");
    RobotModel::from_urdf_str(urdf, "urdf/dany_walker.urdf", params)
}
