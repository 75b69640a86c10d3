//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A committed scene.
pub fn scene_path(name: &str) -> PathBuf {
    root().join("scenes").join(name)
}

/// The workplace's shared folder (`../shared`, or `RAYME_SHARED_DIR`).
pub fn shared_dir() -> PathBuf {
    std::env::var_os("RAYME_SHARED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("../shared"))
}

/// Reports that `test` cannot run because `missing` is absent: a visible SKIPPED line, or a
/// failure when the environment variable `required_by` is 1 (CI sets it where the thing must
/// be there: `RAYME_REQUIRE_EMBREE`, `RAYME_REQUIRE_XVFB`, `RAYME_REQUIRE_SHARED`).
pub fn skip(test: &str, missing: &str, required_by: &str) {
    if std::env::var(required_by).is_ok_and(|v| v == "1") {
        panic!("{test}: {missing}, but {required_by}=1 requires it");
    }
    // Straight to stderr, past the test harness's capture of `eprintln!`, so it is seen.
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "SKIPPED {test}: {missing}");
}

/// Skips `test` (see [`skip`]) unless this build has the Embree backend; true when it has.
pub fn embree_or_skip(test: &str) -> bool {
    let available = rayme::accel::Backend::Embree.is_available();
    if !available {
        skip(
            test,
            "this build has no Embree backend (run scripts/install-embree)",
            "RAYME_REQUIRE_EMBREE",
        );
    }
    available
}

/// A file under shared/, or `None` after a skip (see [`skip`]) when it is absent.
pub fn shared_file(relative: &str, test: &str) -> Option<PathBuf> {
    let p = shared_dir().join(relative);
    if p.is_file() {
        Some(p)
    } else {
        let missing = format!("{} is not present (set RAYME_SHARED_DIR)", p.display());
        skip(test, &missing, "RAYME_REQUIRE_SHARED");
        None
    }
}

/// The monastery OBJ, if present.
pub fn monastery(test: &str) -> Option<PathBuf> {
    shared_file("scenes/samurai_monastry.obj", test)
}

/// The monastery benchmark view, if present.
pub fn monastery_view(test: &str) -> Option<PathBuf> {
    shared_file("scenes/monastery-view.json", test)
}

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The `rayme` binary built for these tests.
pub fn rayme_bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_rayme"))
}

/// The command line every CLI test runs: the `rayme` binary, with no asset root inherited from
/// the environment and stdin closed; callers add arguments (and environment, or spawn it).
pub fn rayme_command() -> std::process::Command {
    let mut command = std::process::Command::new(rayme_bin());
    command
        .env_remove("RAYME_ASSET_ROOT")
        .stdin(std::process::Stdio::null());
    command
}

/// Runs `rayme` with `args` and returns what it did.
pub fn rayme(args: &[&dyn AsRef<std::ffi::OsStr>]) -> std::process::Output {
    rayme_command().args(args.iter().map(|a| a.as_ref())).output().unwrap()
}

/// [`rayme`], which must succeed (its stderr is the failure message); returns its stdout.
pub fn rayme_ok(args: &[&dyn AsRef<std::ffi::OsStr>]) -> String {
    let out = rayme(args);
    assert!(
        out.status.success(),
        "rayme failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A minimal glTF document (one mesh, one node) over `positions` and optional `indices`,
/// with its buffer written to `dir/<name>.bin`; returned as JSON so tests can break it.
pub fn gltf_doc(dir: &Path, name: &str, positions: &[[f32; 3]], indices: Option<&[u32]>) -> serde_json::Value {
    let mut bin: Vec<u8> = positions.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
    let pos_len = bin.len();
    let mut views = vec![serde_json::json!({"buffer": 0, "byteOffset": 0, "byteLength": pos_len})];
    let lo: Vec<f32> = (0..3)
        .map(|k| positions.iter().map(|p| p[k]).fold(f32::INFINITY, f32::min))
        .collect();
    let hi: Vec<f32> = (0..3)
        .map(|k| positions.iter().map(|p| p[k]).fold(f32::NEG_INFINITY, f32::max))
        .collect();
    let mut accessors = vec![serde_json::json!({
        "bufferView": 0, "componentType": 5126, "count": positions.len(), "type": "VEC3",
        "min": lo, "max": hi
    })];
    let mut primitive = serde_json::json!({"attributes": {"POSITION": 0}});
    if let Some(idx) = indices {
        bin.extend(idx.iter().flat_map(|i| i.to_le_bytes()));
        views.push(serde_json::json!({"buffer": 0, "byteOffset": pos_len, "byteLength": idx.len() * 4}));
        accessors
            .push(serde_json::json!({"bufferView": 1, "componentType": 5125, "count": idx.len(), "type": "SCALAR"}));
        primitive["indices"] = serde_json::json!(1);
    }
    std::fs::write(dir.join(format!("{name}.bin")), &bin).unwrap();
    serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [primitive]}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"uri": format!("{name}.bin"), "byteLength": bin.len()}]
    })
}

/// Writes a glTF document to `dir/<name>.gltf`.
pub fn write_gltf(dir: &Path, name: &str, doc: &serde_json::Value) -> PathBuf {
    write(dir, &format!("{name}.gltf"), serde_json::to_string_pretty(doc).unwrap())
}

/// One unit right triangle in the z = 0 plane.
pub const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// Scene-building helpers for closed-form render tests.
pub mod build {
    use glam::{Mat4, Vec3};
    use rayme::scene::{Instance, Light, Material, Mesh, Primitive, Scene};

    /// A quad with corners in counter-clockwise order seen from its front.
    pub fn quad(corners: [Vec3; 4], material: u32) -> Primitive {
        Primitive {
            positions: corners.to_vec(),
            uvs: vec![
                glam::Vec2::new(0.0, 1.0),
                glam::Vec2::new(1.0, 1.0),
                glam::Vec2::new(1.0, 0.0),
                glam::Vec2::new(0.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            material,
            ..Default::default()
        }
    }

    /// A closed axis-aligned box, faces wound outwards.
    pub fn cuboid(min: Vec3, max: Vec3, material: u32) -> Primitive {
        let c = |i: u32| {
            Vec3::new(
                if i & 1 == 0 { min.x } else { max.x },
                if i & 2 == 0 { min.y } else { max.y },
                if i & 4 == 0 { min.z } else { max.z },
            )
        };
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        Primitive {
            positions: (0..8).map(c).collect(),
            triangles: quads
                .iter()
                .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
                .collect(),
            material,
            ..Default::default()
        }
    }

    /// A horizontal floor quad at height `y`, facing up, half-size `s`.
    pub fn floor(y: f32, s: f32, material: u32) -> Primitive {
        quad(
            [
                Vec3::new(-s, y, s),
                Vec3::new(s, y, s),
                Vec3::new(s, y, -s),
                Vec3::new(-s, y, -s),
            ],
            material,
        )
    }

    /// A white directional light travelling along `direction`.
    pub fn sun(direction: Vec3) -> Light {
        Light {
            kind: rayme::scene::LightKind::Directional {
                direction: direction.normalize(),
            },
            ..Light::point(Vec3::ZERO, Vec3::ONE)
        }
    }

    /// A black, non-reflective, opaque material (only what a test sets shows).
    pub fn black() -> Material {
        Material {
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            specular: Vec3::ZERO,
            ..Material::default()
        }
    }

    /// A scene of one instance per primitive, no global ambient.
    pub fn scene(primitives: Vec<Primitive>, materials: Vec<Material>, lights: Vec<Light>) -> Scene {
        let mut s = Scene {
            materials,
            lights,
            ambient: Vec3::ZERO,
            ..Scene::default()
        };
        for p in primitives {
            s.instances
                .push(Instance::new("", s.meshes.len() as u32, Mat4::IDENTITY));
            s.meshes.push(Mesh {
                name: String::new(),
                primitives: vec![p],
            });
        }
        s
    }
}

/// The scene with every instance baked into its own world-space copy of the mesh (normals
/// transformed too), each placed by an identity instance, in the same order.
pub fn flatten_instances(scene: &rayme::Scene) -> rayme::Scene {
    let mut flat = scene.clone();
    flat.meshes.clear();
    flat.instances.clear();
    for inst in &scene.instances {
        let mut mesh = scene.meshes[inst.mesh as usize].clone();
        let normal_matrix = inst.normal_matrix();
        for p in &mut mesh.primitives {
            for v in &mut p.positions {
                *v = inst.object_to_world.transform_point3(*v);
            }
            for n in &mut p.normals {
                *n = (normal_matrix * *n).normalize();
            }
        }
        flat.instances.push(rayme::scene::Instance::new(
            inst.name.clone(),
            flat.meshes.len() as u32,
            glam::Mat4::IDENTITY,
        ));
        flat.meshes.push(mesh);
    }
    flat
}

/// Renders `scene` through `accel` from `camera` at `width` × `height` for exact comparisons:
/// black background, nearest texture filtering, no AA.
pub fn render_exact(
    scene: &rayme::Scene,
    accel: &rayme::Accel,
    camera: rayme::CameraSpec,
    (width, height): (u32, u32),
) -> (rayme::Film, rayme::render::RenderStats) {
    let settings = exact_settings();
    rayme::Renderer::new(scene, accel)
        .resolution(width, height)
        .camera(camera)
        .with_settings(settings)
        .anti_aliasing(rayme::render::AntiAliasing::None)
        .render_with_stats()
        .unwrap()
}

/// `scene` seen straight down from height 10 at (`x`, 0, 0), `width` world units across in
/// `pixels` × 1 pixels (image right = +x), without AA, with `settings`: each pixel's linear
/// colour and the statistics.
pub fn render_down(
    scene: &rayme::Scene,
    settings: rayme::render::WhittedSettings,
    (x, width): (f32, f32),
    pixels: u32,
    backend: rayme::Backend,
) -> (Vec<glam::Vec3>, rayme::render::RenderStats) {
    let aa = rayme::render::AntiAliasing::None;
    render_down_with(scene, (settings, aa), (x, width), pixels, backend)
}

/// [`render_down`] with anti-aliasing `aa`.
pub fn render_down_with(
    scene: &rayme::Scene,
    (settings, aa): (rayme::render::WhittedSettings, rayme::render::AntiAliasing),
    (x, width): (f32, f32),
    pixels: u32,
    backend: rayme::Backend,
) -> (Vec<glam::Vec3>, rayme::render::RenderStats) {
    use glam::Vec3;
    let accel = rayme::Accel::build(scene, backend).unwrap();
    // The row spans `width` across, so the (vertical) field spans width / pixels.
    let camera = rayme::CameraSpec {
        eye: Vec3::new(x, 10.0, 0.0),
        target: Vec3::new(x, 0.0, 0.0),
        up: -Vec3::Z,
        vfov_deg: 2.0 * (width / pixels as f32 / 2.0 / 10.0).atan().to_degrees(),
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (film, stats) = rayme::Renderer::new(scene, &accel)
        .resolution(pixels, 1)
        .camera(camera)
        .with_settings(settings)
        .anti_aliasing(aa)
        .render_with_stats()
        .unwrap();
    ((0..pixels).map(|i| film.get(i, 0)).collect(), stats)
}

/// The settings of [`render_exact`]: black background, nearest texture filtering.
pub fn exact_settings() -> rayme::render::WhittedSettings {
    rayme::render::WhittedSettings {
        background: glam::Vec3::ZERO,
        texture_filter: rayme::texture::Filter::Nearest,
        ..rayme::render::WhittedSettings::default()
    }
}

/// [`render_exact`] of `scene` seen head-on along −Z from z = 20 through a narrow field (0.5°:
/// every pixel looks at a quad in z = 0 almost straight on), `width` × 1 pixels across the
/// middle; returns each pixel's linear colour.
pub fn render_row_head_on(scene: &rayme::Scene, width: u32) -> (Vec<glam::Vec3>, rayme::render::RenderStats) {
    use glam::Vec3;
    let accel = rayme::Accel::build(scene, rayme::Backend::default_available()).unwrap();
    let camera = rayme::CameraSpec {
        eye: Vec3::new(0.0, 0.0, 20.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        vfov_deg: 0.5,
        aperture_radius: 0.0,
        focus_distance: None,
    };
    let (film, stats) = render_exact(scene, &accel, camera, (width, 1));
    ((0..width).map(|x| film.get(x, 0)).collect(), stats)
}
