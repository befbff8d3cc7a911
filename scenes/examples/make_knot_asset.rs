//! Writes `scenes/assets/knot.{obj,mtl,png}` from `scenes::knot_asset`.
//!
//! `cargo run -p scenes --example make_knot_asset`

use std::path::Path;

fn main() -> std::io::Result<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("knot.obj"), scenes::knot_asset::knot_obj())?;
    std::fs::write(dir.join("knot.mtl"), scenes::knot_asset::knot_mtl())?;
    std::fs::write(dir.join("knot.png"), scenes::knot_asset::knot_png())?;
    println!("wrote {}", dir.display());
    Ok(())
}
