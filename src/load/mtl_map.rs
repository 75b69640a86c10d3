//! MTL texture-map statements as real files write them: options before the file name
//! (`-o`, `-s`, `-clamp`, `-bm`, `-imfchan`, ...), names with spaces or quotes, Windows
//! backslashes, absolute paths from the exporting machine, and names whose case differs from
//! the file's (assets authored on Windows).

use glam::Vec2;
use std::path::{Path, PathBuf};

/// A parsed map statement (`map_Kd -s 2 2 wood grain.png`).
#[derive(Clone, Debug, PartialEq)]
pub struct MapStatement {
    /// The file name as written (quotes removed, backslashes made slashes).
    pub file: String,
    /// `-clamp on`: clamp texture coordinates to the edge instead of repeating.
    pub clamp: bool,
    /// `-o u v`: added to the texture coordinates (after scaling).
    pub offset: Vec2,
    /// `-s u v`: multiplies the texture coordinates.
    pub scale: Vec2,
    /// `-bm m`: the bump multiplier.
    pub bump_multiplier: f32,
    /// `-imfchan r|g|b|m|l|z`: the channel a scalar map reads.
    pub channel: Option<char>,
}

/// How many values each option takes; options of 1–3 numbers take as many as are numbers.
fn option_arity(option: &str) -> Option<(usize, usize)> {
    Some(match option {
        "-blendu" | "-blendv" | "-cc" | "-clamp" | "-bm" | "-boost" | "-texres" | "-imfchan" | "-type" => (1, 1),
        "-mm" => (2, 2),
        "-o" | "-s" | "-t" => (1, 3),
        _ => return None,
    })
}

/// Parses the value of a map statement (what follows `map_Kd`); `None` when no file is named.
pub fn parse(value: &str) -> Option<MapStatement> {
    let mut words: Vec<&str> = value.split_whitespace().collect();
    let mut map = MapStatement {
        file: String::new(),
        clamp: false,
        offset: Vec2::ZERO,
        scale: Vec2::ONE,
        bump_multiplier: 1.0,
        channel: None,
    };
    let mut i = 0;
    while i < words.len() {
        let Some((min, max)) = option_arity(words[i]) else {
            break;
        };
        let option = words[i];
        let mut args = Vec::new();
        let mut j = i + 1;
        while j < words.len() && args.len() < max {
            let is_number = words[j].parse::<f32>().is_ok();
            if args.len() >= min && !is_number {
                break;
            }
            args.push(words[j]);
            j += 1;
        }
        let number = |k: usize, default: f32| args.get(k).and_then(|a| a.parse::<f32>().ok()).unwrap_or(default);
        match option {
            "-clamp" => map.clamp = args.first() == Some(&"on"),
            "-o" => map.offset = Vec2::new(number(0, 0.0), number(1, 0.0)),
            "-s" => map.scale = Vec2::new(number(0, 1.0), number(1, 1.0)),
            "-bm" => map.bump_multiplier = number(0, 1.0),
            "-imfchan" => map.channel = args.first().and_then(|c| c.chars().next()),
            _ => {}
        }
        i = j;
    }
    words.drain(..i);
    let file = words.join(" ");
    let file = file.trim().trim_matches('"').replace('\\', "/");
    if file.is_empty() {
        return None;
    }
    map.file = file;
    Some(map)
}

/// Where the file a map names is: relative to the MTL's folder `dir` (or absolute); when that
/// does not exist, the same path matched without regard to case, component by component; then,
/// for a path from another machine (`C:/Users/artist/Maps/brick.png`), its trailing parts under
/// `dir`, longest first (`Maps/brick.png`, then `brick.png` next to the MTL), also without
/// regard to case. Returns the plain path when nothing matches (reading it then reports it
/// missing).
pub fn locate(dir: &Path, file: &str) -> PathBuf {
    let written = Path::new(file);
    let direct = if written.is_absolute() {
        written.to_path_buf()
    } else {
        dir.join(written)
    };
    if direct.exists() {
        return direct;
    }
    if !written.is_absolute() {
        if let Some(found) = case_insensitive(dir, written) {
            return found;
        }
    }
    let parts: Vec<&std::ffi::OsStr> = written
        .components()
        .filter_map(|c| match c {
            std::path::Component::Normal(name) => Some(name),
            _ => None,
        })
        .collect();
    let relative = !written.is_absolute() && !parts.is_empty() && written.components().count() == parts.len();
    let first = if relative { 0 } else { 1 };
    for start in first..parts.len() {
        let tail: PathBuf = parts[start..].iter().collect();
        let candidate = dir.join(&tail);
        if candidate.exists() {
            return candidate;
        }
        if let Some(found) = case_insensitive(dir, &tail) {
            return found;
        }
    }
    direct
}

/// `relative` under `dir`, each component matched ignoring ASCII case.
fn case_insensitive(dir: &Path, relative: &Path) -> Option<PathBuf> {
    let mut at = dir.to_path_buf();
    for component in relative.components() {
        match component {
            std::path::Component::Normal(name) => {
                let wanted = name.to_string_lossy().to_ascii_lowercase();
                let entry = std::fs::read_dir(&at)
                    .ok()?
                    .filter_map(|e| e.ok())
                    .find(|e| e.file_name().to_string_lossy().to_ascii_lowercase() == wanted)?;
                at = entry.path();
            }
            std::path::Component::ParentDir => at.push(".."),
            _ => {}
        }
    }
    Some(at)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_then_a_name_with_spaces() {
        let m = parse("-s 2 3 1 -o 0.5 -clamp on -bm 0.2 -imfchan r wood grain.png").unwrap();
        assert_eq!(m.file, "wood grain.png");
        assert_eq!(
            (m.scale, m.offset, m.clamp),
            (Vec2::new(2.0, 3.0), Vec2::new(0.5, 0.0), true)
        );
        assert_eq!((m.bump_multiplier, m.channel), (0.2, Some('r')));
        assert_eq!(
            parse(r#""C:\Assets\Tex\Brick.PNG""#).unwrap().file,
            "C:/Assets/Tex/Brick.PNG"
        );
        assert_eq!(parse("-s 1 1").map(|m| m.file), None);
        assert_eq!(parse("plain.jpg").unwrap().scale, Vec2::ONE);
    }

    #[test]
    fn files_are_found_by_case_and_by_base_name() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("Textures")).unwrap();
        std::fs::write(dir.path().join("Textures").join("Brick_Diff.png"), b"x").unwrap();
        let want = dir.path().join("Textures").join("Brick_Diff.png");
        assert_eq!(locate(dir.path(), "textures/brick_diff.PNG"), want);
        assert_eq!(locate(dir.path(), "Textures/Brick_Diff.png"), want);
        std::fs::write(dir.path().join("stone.jpg"), b"x").unwrap();
        assert_eq!(
            locate(dir.path(), "/home/artist/project/stone.jpg"),
            dir.path().join("stone.jpg"),
            "an absolute path from another machine falls back to its base name"
        );
        assert_eq!(
            locate(dir.path(), "C:/work/STONE.JPG"),
            dir.path().join("stone.jpg"),
            "a Windows path, by base name and case"
        );
        assert_eq!(locate(dir.path(), "missing.png"), dir.path().join("missing.png"));
    }
}
