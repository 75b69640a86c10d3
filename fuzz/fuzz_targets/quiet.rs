//! Shared by the fuzz targets.

/// libfuzzer-sys aborts on any panic, even one rayme catches and reports as an error (a
/// third-party parser bug on hostile input). Keep its hook for every other panic.
pub fn quiet_caught_parser_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let fuzzer_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !rayme::load::is_catching_parser_panic() {
                fuzzer_hook(info);
            }
        }));
    });
}

/// A folder, made once per fuzzing process, holding what a hostile scene may point at besides
/// the devices every machine has (`/dev/zero`, `/dev/urandom`): FIFOs (`pipe.bin`, `pipe.mtl`,
/// `pipe.png`), a directory (`folder.bin`), a link to `/dev/zero` (`zero.bin`), a buffer
/// (`buffer.bin`, 64 bytes) and, one level up, a file outside it (`../outside.bin`). The
/// targets write their inputs into it and load them with and without it as the asset root.
#[allow(dead_code)] // the settings target has no referenced files
pub fn boundary_dir() -> &'static std::path::Path {
    static DIR: std::sync::OnceLock<(tempfile::TempDir, std::path::PathBuf)> = std::sync::OnceLock::new();
    &DIR.get_or_init(|| {
        let top = tempfile::tempdir().expect("temp dir");
        let dir = top.path().join("scene");
        std::fs::create_dir(&dir).expect("scene dir");
        std::fs::write(top.path().join("outside.bin"), [0u8; 64]).expect("outside");
        std::fs::write(dir.join("buffer.bin"), [0u8; 64]).expect("buffer");
        std::fs::create_dir(dir.join("folder.bin")).expect("folder");
        std::os::unix::fs::symlink("/dev/zero", dir.join("zero.bin")).expect("link");
        for fifo in ["pipe.bin", "pipe.mtl", "pipe.png"] {
            let made = std::process::Command::new("mkfifo").arg(dir.join(fifo)).status();
            assert!(made.is_ok_and(|s| s.success()), "mkfifo");
        }
        (top, dir)
    })
    .1
}

/// Loads `path` unrestricted and confined to its folder; returns the unrestricted result.
#[allow(dead_code)] // the settings target loads no scene
pub fn load_both_ways(path: &std::path::Path) -> rayme::Result<rayme::Scene> {
    let mut options = rayme::load::LoadOptions {
        max_memory: Some(1 << 30),
        ..Default::default()
    };
    options.asset_roots.add(path.parent().expect("folder")).expect("root");
    let _ = rayme::load::load_scene_with(path, &options);
    rayme::load_scene(path)
}
