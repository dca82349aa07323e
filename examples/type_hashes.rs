//! Prints, as JSON, every type the crate knows with its RIHS01 hash and the `ros2msg` schema
//! text a bag stores for it. Used by tests/python/test_type_hash.py.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let reg = pta_walker::msgs::type_registry();
    let mut out = serde_json::Map::new();
    for ty in reg.type_names() {
        let mut entry = serde_json::Map::new();
        entry.insert("type_hash".into(), reg.type_hash(ty)?.into());
        entry.insert("ros2msg".into(), reg.ros2msg_text(ty)?.into());
        entry.insert("msg".into(), reg.msg_text(ty)?.into());
        out.insert(ty.to_string(), entry.into());
    }
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
