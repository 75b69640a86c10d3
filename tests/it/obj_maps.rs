//! MTL maps and PBR keys against closed forms, through the OBJ loader: a 2 × 2 quad in z = 0
//! facing +Z (texture coordinates 0–1 over it, u along +x, v along +y), seen head-on through a
//! narrow field of view (u ∈ [0.33, 0.67] across the row), lit by one directional light, with
//! no ambient light and nearest texture filtering (texel-exact).
use crate::common;

use glam::Vec3;
use rayme::accel::{Accel, Backend};
use rayme::camera::CameraSpec;
use rayme::render::RenderStats;
use std::path::Path;

const QUAD_OBJ: &str = "mtllib m.mtl
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
usemtl q
f 1/1/1 2/2/1 3/3/1
f 1/1/1 3/3/1 4/4/1
";

/// Writes RGBA8 texels (`width` × `height`, row-major) as a PNG file.
fn png(dir: &Path, name: &str, width: u32, height: u32, texels: &[[u8; 4]]) {
    image::RgbaImage::from_raw(width, height, texels.concat())
        .unwrap()
        .save(dir.join(name))
        .unwrap();
}

/// Writes greyscale texels as a PNG without alpha.
fn grey_png(dir: &Path, name: &str, width: u32, height: u32, texels: &[u8]) {
    image::GrayImage::from_raw(width, height, texels.to_vec())
        .unwrap()
        .save(dir.join(name))
        .unwrap();
}

/// Loads `obj` with the material library `mtl` (both written to `dir`), lights it by `light`
/// (none: unlit), and renders `width` × 1 pixels across the quad's middle.
fn render(dir: &Path, obj: &str, mtl: &str, light: Option<Vec3>, width: u32) -> (Vec<Vec3>, RenderStats) {
    common::write(dir, "m.mtl", mtl);
    let path = common::write(dir, "q.obj", obj);
    let mut scene = rayme::load_scene(&path).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    scene.ambient = Vec3::ZERO;
    scene.lights = light.map(|towards| common::build::sun(-towards)).into_iter().collect();
    common::render_row_head_on(&scene, width)
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

const TOL: f32 = 2e-3;

#[test]
fn map_kd_is_upright_and_its_options_move_it() {
    // The image's top row is at the top of the quad (OBJ's v runs up the image). Seen through
    // a column of pixels: a 1 × 2 image, red over blue; `-o 0 0.5` moves it by half a tile.
    let dir = tempfile::tempdir().unwrap();
    png(dir.path(), "rb.png", 1, 2, &[[255, 0, 0, 255], [0, 0, 255, 255]]);
    common::write(dir.path(), "q.obj", QUAD_OBJ);
    for (statement, top) in [("map_Kd rb.png", Vec3::X), ("map_Kd -o 0 0.5 rb.png", Vec3::Z)] {
        let mtl = format!("newmtl q\nKa 0 0 0\nKd 1 1 1\n{statement}\n");
        common::write(dir.path(), "m.mtl", &mtl);
        let mut scene = rayme::load_scene(&dir.path().join("q.obj")).unwrap();
        scene.ambient = Vec3::ZERO;
        scene.lights = vec![common::build::sun(-Vec3::Z)];
        let accel = Accel::build(&scene, Backend::default_available()).unwrap();
        let camera = CameraSpec {
            eye: Vec3::new(0.0, 0.0, 4.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            vfov_deg: 2.0 * (0.5f32 / 4.0).atan().to_degrees(),
            aperture_radius: 0.0,
            focus_distance: None,
        };
        let (film, _) = common::render_exact(&scene, &accel, camera, (1, 4));
        let bottom = Vec3::ONE - top - Vec3::Y;
        assert!(close(film.get(0, 0), top, TOL), "{statement}: top {}", film.get(0, 0));
        assert!(
            close(film.get(0, 3), bottom, TOL),
            "{statement}: bottom {}",
            film.get(0, 3)
        );
    }
}

#[test]
fn bump_map_tilts_the_normal_by_the_height_gradient() {
    // Heights 0, 1/3, 2/3, 1 along u: a forward difference of one texel (1/4 in u) gives
    // ∂h/∂u = bm × 4/3. The quad's ∂p/∂u is 2 world units, so the normal tilts towards −x by
    // θ with tan θ = bm × (4/3) / 2; at bm = 0.75, tan θ = 1/2. Lit from that direction, the
    // bumped surface gets N·L = 1 where the flat one gets cos θ.
    let dir = tempfile::tempdir().unwrap();
    grey_png(dir.path(), "h.png", 4, 1, &[0, 85, 170, 255]);
    let theta = 0.5f32.atan();
    let towards = Vec3::new(-theta.sin(), 0.0, theta.cos());
    let kd = 0.6;
    for (statement, expected) in [
        ("bump -bm 0.75 h.png", kd),
        ("map_Bump -bm 0.75 h.png", kd),
        ("map_Bump -bm 0 h.png", kd * theta.cos()),
        ("", kd * theta.cos()),
    ] {
        let mtl = format!("newmtl q\nKa 0 0 0\nKd {kd} {kd} {kd}\nKs 0 0 0\n{statement}\n");
        let (row, stats) = render(dir.path(), QUAD_OBJ, &mtl, Some(towards), 4);
        for px in &row {
            assert!(
                close(*px, Vec3::splat(expected), TOL),
                "{statement:?}: {px} vs {expected}"
            );
        }
        if statement.contains("0.75") {
            assert_eq!(stats.normal_map_lookups, 4, "{statement}");
        }
    }
}

/// A normal-map texel (linear) encoding the tangent-space unit normal `n`.
fn normal_texel(n: Vec3) -> [u8; 4] {
    let c = (n * 0.5 + Vec3::splat(0.5)) * 255.0;
    [c.x.round() as u8, c.y.round() as u8, c.z.round() as u8, 255]
}

#[test]
fn norm_and_a_normal_map_written_as_map_bump_tilt_the_normal() {
    // Two texels tilted by ±φ about the tangent (green = +Y = up the image = +y here); lit from
    // (0, sin φ, cos φ), the first half gets N·L = 1 and the second cos 2φ. Blender's exporter
    // writes normal maps as map_Bump: the mean colour (0.5, 0.5, 0.88) says it is one.
    let dir = tempfile::tempdir().unwrap();
    let phi = 25f32.to_radians();
    let up = Vec3::new(0.0, phi.sin(), phi.cos());
    let down = Vec3::new(0.0, -phi.sin(), phi.cos());
    png(dir.path(), "n.png", 2, 1, &[normal_texel(up), normal_texel(down)]);
    let kd = 0.7;
    for statement in ["norm n.png", "map_Bump n.png"] {
        let mtl = format!("newmtl q\nKa 0 0 0\nKd {kd} {kd} {kd}\n{statement}\n");
        let (row, _) = render(dir.path(), QUAD_OBJ, &mtl, Some(up), 4);
        let quantised = 2e-2;
        for px in &row[..2] {
            assert!(close(*px, Vec3::splat(kd), quantised), "{statement}: {px}");
        }
        let far = kd * (2.0 * phi).cos();
        for px in &row[2..] {
            assert!(close(*px, Vec3::splat(far), quantised), "{statement}: {px} vs {far}");
        }
    }
}

#[test]
fn map_d_cuts_out_by_alpha_or_by_luminance() {
    // Left texel kept, right texel cut out (below ½): through the cut the camera sees the
    // black background. An RGBA image is read by its alpha, a grey one by its luminance.
    let dir = tempfile::tempdir().unwrap();
    png(dir.path(), "a.png", 2, 1, &[[255, 255, 255, 255], [255, 255, 255, 0]]);
    grey_png(dir.path(), "l.png", 2, 1, &[255, 0]);
    png(dir.path(), "r.png", 2, 1, &[[255, 0, 0, 255], [0, 255, 255, 255]]);
    let kd = 0.5;
    for statement in ["map_d a.png", "map_d l.png", "map_d -imfchan r r.png"] {
        let mtl = format!("newmtl q\nKa 0 0 0\nKd {kd} {kd} {kd}\n{statement}\n");
        let (row, stats) = render(dir.path(), QUAD_OBJ, &mtl, Some(Vec3::Z), 4);
        for px in &row[..2] {
            assert!(close(*px, Vec3::splat(kd), TOL), "{statement}: {px}");
        }
        for px in &row[2..] {
            assert!(close(*px, Vec3::ZERO, TOL), "{statement}: cut out, {px}");
        }
        assert!(stats.alpha_tests >= 4, "{statement}");
    }
}

#[test]
fn map_ks_and_map_ke_multiply_their_colours() {
    // Head-on light: N·L = N·H = 1, so a pixel is Kd + Ks × map_Ks + Ke × map_Ke.
    let dir = tempfile::tempdir().unwrap();
    png(dir.path(), "s.png", 2, 1, &[[255, 0, 0, 255], [0, 0, 255, 255]]);
    png(dir.path(), "e.png", 2, 1, &[[0, 255, 0, 255], [0, 0, 0, 255]]);
    let mtl =
        "newmtl q\nKa 0 0 0\nKd 0.1 0.1 0.1\nKs 0.5 0.5 0.5\nNs 100\nKe 0.2 0.2 0.2\nmap_Ks s.png\nmap_Ke e.png\n";
    let (row, _) = render(dir.path(), QUAD_OBJ, mtl, Some(Vec3::Z), 4);
    let left = Vec3::new(0.1 + 0.5, 0.1 + 0.2, 0.1);
    let right = Vec3::new(0.1, 0.1, 0.1 + 0.5);
    assert!(close(row[0], left, TOL), "{} vs {left}", row[0]);
    assert!(close(row[3], right, TOL), "{} vs {right}", row[3]);
}

#[test]
fn pbr_mtl_keys_map_like_gltf() {
    // Rough metal (Pm 1, Pr 1) reflects its base colour; a rough dielectric is Lambert with
    // albedo 0.96 × base + 0.04; map_Pm per texel picks between them.
    let dir = tempfile::tempdir().unwrap();
    grey_png(dir.path(), "m.png", 2, 1, &[255, 0]);
    let base = Vec3::new(0.8, 0.3, 0.1);
    let kd = format!("Kd {} {} {}", base.x, base.y, base.z);
    let metal = base;
    let dielectric = base * 0.96 + Vec3::splat(0.04);
    for (keys, left, right) in [
        ("Pm 1\nPr 1", metal, metal),
        ("Pm 0\nPr 1", dielectric, dielectric),
        ("Pm 1\nPr 1\nmap_Pm m.png", metal, dielectric),
    ] {
        let mtl = format!("newmtl q\n{kd}\n{keys}\n");
        let (row, _) = render(dir.path(), QUAD_OBJ, &mtl, Some(Vec3::Z), 4);
        assert!(close(row[0], left, TOL), "{keys:?}: {} vs {left}", row[0]);
        assert!(close(row[3], right, TOL), "{keys:?}: {} vs {right}", row[3]);
    }
}

#[test]
fn texture_names_are_relative_to_their_mtl_file() {
    // `mtllib materials/m.mtl` whose `map_Kd red.png` lies next to it, not next to the OBJ.
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("materials");
    std::fs::create_dir(&sub).unwrap();
    png(&sub, "red.png", 1, 1, &[[255, 0, 0, 255]]);
    common::write(&sub, "m.mtl", "newmtl q\nKa 0 0 0\nKd 1 1 1\nmap_Kd red.png\n");
    let obj = QUAD_OBJ.replace("mtllib m.mtl", "mtllib materials/m.mtl");
    let path = common::write(dir.path(), "q.obj", obj);
    let scene = rayme::load_scene(&path).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let texture = scene.materials[0].diffuse_texture.expect("map_Kd found beside the MTL");
    assert!(close(
        scene.textures[texture as usize].average().truncate(),
        Vec3::X,
        1e-6
    ));
}
