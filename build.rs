//! Finds Embree 4, generates its FFI bindings with bindgen and links it.
//!
//! Search order: `EMBREE_DIR` (a prefix with `include/embree4` and `lib`), pkg-config
//! `embree4`, then the project-local prefix `.embree/` made by `scripts/install-embree`.
//! Without Embree the crate still builds (pure-Rust BVH backend only) unless
//! `RAYME_REQUIRE_EMBREE=1`, which makes a missing Embree a hard error. `RAYME_NO_EMBREE=1`
//! builds without Embree even when it is installed (to test the fallback).

use std::env;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Where the headers and the library of one Embree 4 installation live.
struct EmbreeInstall {
    include_dir: PathBuf,
    lib_dir: PathBuf,
    origin: String,
}

fn from_prefix(prefix: &Path, origin: &str) -> Option<EmbreeInstall> {
    let include_dir = prefix.join("include");
    if !include_dir.join("embree4/rtcore.h").is_file() {
        return None;
    }
    let lib_dir = ["lib", "lib64", "lib/x86_64-linux-gnu"]
        .iter()
        .map(|d| prefix.join(d))
        .find(|d| d.join("libembree4.so").exists() || d.join("libembree4.dylib").exists())?;
    Some(EmbreeInstall {
        include_dir,
        lib_dir,
        origin: format!("{origin} ({})", prefix.display()),
    })
}

fn from_pkg_config() -> Option<EmbreeInstall> {
    let query = |flag: &str| -> Option<String> {
        let out = Command::new("pkg-config").args([flag, "embree4"]).output().ok()?;
        out.status
            .success()
            .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
    };
    let include = query("--variable=includedir")?;
    let lib = query("--variable=libdir")?;
    let include_dir = PathBuf::from(include);
    if !include_dir.join("embree4/rtcore.h").is_file() {
        return None;
    }
    Some(EmbreeInstall {
        include_dir,
        lib_dir: PathBuf::from(lib),
        origin: "pkg-config embree4".to_string(),
    })
}

fn find_embree(manifest_dir: &Path) -> Result<EmbreeInstall, String> {
    if let Some(dir) = env::var_os("EMBREE_DIR") {
        let prefix = PathBuf::from(dir);
        return from_prefix(&prefix, "EMBREE_DIR").ok_or_else(|| {
            format!(
                "EMBREE_DIR={} has no include/embree4/rtcore.h and lib/libembree4.so",
                prefix.display()
            )
        });
    }
    if let Some(found) = from_pkg_config() {
        return Ok(found);
    }
    let local = manifest_dir.join(".embree");
    from_prefix(&local, "local prefix").ok_or_else(|| {
        "Embree 4 not found (EMBREE_DIR, pkg-config embree4, .embree/); \
         run scripts/install-embree to get it"
            .to_string()
    })
}

/// With the `denoise` feature, an rpath to Open Image Denoise's libraries (the `oidn` crate links
/// them from `OIDN_DIR`, which `.cargo/config.toml` points at `scripts/install-oidn`'s prefix),
/// so the binaries find them without LD_LIBRARY_PATH.
fn link_oidn() {
    println!("cargo::rerun-if-env-changed=OIDN_DIR");
    if env::var_os("CARGO_FEATURE_DENOISE").is_none() {
        return;
    }
    match env::var_os("OIDN_DIR") {
        Some(dir) => {
            let lib = PathBuf::from(dir).join("lib");
            if !lib.join("libOpenImageDenoise.so").exists() {
                println!(
                    "cargo::warning=feature denoise: no libOpenImageDenoise.so in {}; run scripts/install-oidn",
                    lib.display()
                );
            }
            println!("cargo::rustc-link-arg=-Wl,-rpath,{}", lib.display());
        }
        None => println!("cargo::warning=feature denoise: OIDN_DIR is not set; relying on the system's OIDN"),
    }
}

fn main() {
    link_oidn();
    println!("cargo::rustc-check-cfg=cfg(rayme_embree)");
    println!("cargo::rerun-if-env-changed=EMBREE_DIR");
    println!("cargo::rerun-if-env-changed=RAYME_REQUIRE_EMBREE");
    println!("cargo::rerun-if-env-changed=RAYME_NO_EMBREE");
    println!("cargo::rerun-if-env-changed=PKG_CONFIG_PATH");
    println!("cargo::rerun-if-changed=wrapper/embree.h");
    let manifest_dir = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("set by cargo"));
    // A new or removed local prefix must re-trigger discovery.
    println!(
        "cargo::rerun-if-changed={}",
        manifest_dir.join(".embree/SOURCE").display()
    );
    let required = env::var("RAYME_REQUIRE_EMBREE").is_ok_and(|v| v == "1");

    if env::var("RAYME_NO_EMBREE").is_ok_and(|v| v == "1") {
        if required {
            panic!("RAYME_NO_EMBREE=1 and RAYME_REQUIRE_EMBREE=1 contradict each other");
        }
        println!("cargo::warning=building without the Embree backend (RAYME_NO_EMBREE=1)");
        return;
    }
    let install = match find_embree(&manifest_dir) {
        Ok(install) => install,
        Err(why) if required => panic!("RAYME_REQUIRE_EMBREE=1 but {why}"),
        Err(why) => {
            println!("cargo::warning=building without the Embree backend (pure-Rust BVH only): {why}");
            return;
        }
    };

    let bindings = bindgen::Builder::default()
        .header(manifest_dir.join("wrapper/embree.h").to_string_lossy())
        .clang_arg(format!("-I{}", install.include_dir.display()))
        .allowlist_function("rtc.*")
        .allowlist_type("RTC.*")
        .allowlist_var("RTC_.*")
        .default_enum_style(bindgen::EnumVariation::Consts)
        .prepend_enum_name(false)
        .derive_default(true)
        .layout_tests(false)
        .generate();
    let bindings = match bindings {
        Ok(b) => b,
        Err(e) if required => panic!("bindgen failed on Embree headers: {e}"),
        Err(e) => {
            println!("cargo::warning=building without Embree: bindgen failed ({e}); is libclang-dev installed?");
            return;
        }
    };
    let out = PathBuf::from(env::var("OUT_DIR").expect("set by cargo")).join("embree_bindings.rs");
    bindings
        .write_to_file(&out)
        .expect("write Embree bindings into OUT_DIR");

    println!("cargo::rustc-link-search=native={}", install.lib_dir.display());
    println!("cargo::rustc-link-lib=dylib=embree4");
    // rpath so `cargo run`/`cargo test` find the library without LD_LIBRARY_PATH.
    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", install.lib_dir.display());
    println!("cargo::rustc-cfg=rayme_embree");
    println!(
        "cargo::rustc-env=RAYME_EMBREE_ORIGIN={}",
        install.origin.replace('\n', " ")
    );
}
