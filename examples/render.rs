//! The library API in a few lines: load, build, render, save.
//!
//! Run: cargo run --release --example render -- scenes/cornell-box.gltf cornell.png
use rayme::{load_scene_lit, save_film, Accel, Backend, Renderer};
use std::path::Path;

fn main() -> rayme::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let scene_path = args.get(1).map_or("scenes/cornell-box.gltf", String::as_str);
    let out = args.get(2).map_or("cornell.png", String::as_str);

    // With its settings file (SCENE.rayme.json), as `rayme render` loads it.
    let scene = load_scene_lit(Path::new(scene_path), None, Default::default())?.scene;
    let accel = Accel::build(&scene, Backend::default_available())?;
    let film = Renderer::new(&scene, &accel).resolution(640, 480).render()?;
    save_film(&film, Path::new(out))?;
    println!("wrote {out} with the {} backend", accel.backend());
    Ok(())
}
