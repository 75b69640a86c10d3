//! The file boundary: every file rayme reads goes through here, so that a scene from a stranger
//! cannot hang a render node or exhaust its memory.
//!
//! - Only regular files are opened: a device, FIFO, socket or directory is an error naming the
//!   file and its kind (checked before opening, so a FIFO cannot block the open, and again on the
//!   opened handle).
//! - Reads are bounded: each [`FileRole`] has a size limit, checked against the file's metadata
//!   before anything is allocated, and again while reading (a file that grows, or a `/proc` file
//!   that reports no size, cannot run past it).
//! - [`AssetRoots`] confines the files a scene refers to (buffers, images, material libraries)
//!   to folders, after `..` and symbolic links are resolved.

use crate::error::{Error, Result};
use std::io::Read;
use std::path::{Path, PathBuf};

/// One mebibyte.
const MIB: u64 = 1 << 20;

/// Largest scene file (`.obj`, `.gltf`, `.glb`): 4 GiB, the most a `.glb` can hold (its chunk
/// lengths are 32-bit) and about 50 million OBJ triangles.
pub const MAX_SCENE_FILE_BYTES: u64 = 4096 * MIB;

/// Largest encoded image file (a texture or an environment map).
pub const MAX_IMAGE_FILE_BYTES: u64 = 1024 * MIB;

/// Largest text side file: material library, camera, settings, view or viewer script.
pub const MAX_TEXT_FILE_BYTES: u64 = 64 * MIB;

/// Largest partial render (`.rpart`): the largest image's pixel data (three 32-bit floats a
/// pixel) and its header.
pub const MAX_PART_FILE_BYTES: u64 = crate::film::MAX_IMAGE_PIXELS * 12 + 16 * MIB;

/// What a file is to rayme; decides its size limit and how errors call it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileRole {
    /// A scene (`.obj`, `.gltf`, `.glb`).
    Scene,
    /// A glTF buffer (its limit is its declared `byteLength`, see [`read_buffer`]).
    Buffer,
    /// A texture image.
    Image,
    /// An OBJ material library (`.mtl`).
    MaterialLibrary,
    /// A camera or camera-list file.
    Camera,
    /// A scene-settings file (`.rayme.json`).
    Settings,
    /// A benchmark view file.
    View,
    /// A viewer script.
    Script,
    /// A partial render (`.rpart`).
    Part,
    /// An environment map or another image read whole (`rayme compare`'s inputs).
    Environment,
}

impl FileRole {
    /// The most bytes a file in this role may hold.
    pub fn limit(self) -> u64 {
        match self {
            FileRole::Scene | FileRole::Buffer => MAX_SCENE_FILE_BYTES,
            FileRole::Image | FileRole::Environment => MAX_IMAGE_FILE_BYTES,
            FileRole::MaterialLibrary | FileRole::Camera | FileRole::Settings | FileRole::View | FileRole::Script => {
                MAX_TEXT_FILE_BYTES
            }
            FileRole::Part => MAX_PART_FILE_BYTES,
        }
    }

    /// How messages call such a file, with its article.
    pub fn noun(self) -> &'static str {
        match self {
            FileRole::Scene => "a scene file",
            FileRole::Buffer => "a buffer file",
            FileRole::Image => "an image file",
            FileRole::MaterialLibrary => "a material library",
            FileRole::Camera => "a camera file",
            FileRole::Settings => "a settings file",
            FileRole::View => "a view file",
            FileRole::Script => "a script file",
            FileRole::Part => "a partial render",
            FileRole::Environment => "an image file",
        }
    }
}

/// Formats a byte count for messages (`12.0 MiB`).
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

/// The kind of a file that is not a regular file, for messages; `None` for a regular file.
fn irregular_kind(file_type: std::fs::FileType) -> Option<&'static str> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_char_device() {
            return Some("a character device");
        }
        if file_type.is_block_device() {
            return Some("a block device");
        }
        if file_type.is_fifo() {
            return Some("a FIFO (named pipe)");
        }
        if file_type.is_socket() {
            return Some("a socket");
        }
    }
    if file_type.is_dir() {
        Some("a directory")
    } else if file_type.is_file() {
        None
    } else {
        Some("not a regular file")
    }
}

fn not_regular(path: &Path, role: FileRole, kind: &str) -> Error {
    Error::parse(
        path,
        format!("is {kind}, not a regular file; {} must be one", role.noun()),
    )
}

/// Checks that `path` names a regular file (following symbolic links) and returns its size.
pub fn check_regular(path: &Path, role: FileRole) -> Result<u64> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if let Some(kind) = irregular_kind(meta.file_type()) {
        return Err(not_regular(path, role, kind));
    }
    Ok(meta.len())
}

/// Opens a regular file for reading: checked before opening (so a FIFO cannot block the open)
/// and on the opened handle (so the file checked is the file read). Returns it with its size.
fn open_regular(path: &Path, role: FileRole) -> Result<(std::fs::File, u64)> {
    check_regular(path, role)?;
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // A FIFO swapped in after the check must not block the open either.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| Error::io(path, e))?;
    let meta = file.metadata().map_err(|e| Error::io(path, e))?;
    if let Some(kind) = irregular_kind(meta.file_type()) {
        return Err(not_regular(path, role, kind));
    }
    Ok((file, meta.len()))
}

fn too_large(path: &Path, role: FileRole, size: Option<u64>, limit: u64) -> Error {
    let size = size.map_or_else(|| "more than that".to_string(), |s| format!("{s} bytes"));
    Error::parse(
        path,
        format!("is {size}; {} may hold at most {}", role.noun(), format_bytes(limit)),
    )
}

/// Reads at most `limit` bytes of an open file; `None` when it holds more.
fn read_at_most(path: &Path, file: std::fs::File, expected: u64, limit: u64) -> Result<Option<Vec<u8>>> {
    let mut bytes = Vec::with_capacity(expected.min(limit) as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    Ok((bytes.len() as u64 <= limit).then_some(bytes))
}

/// Reads a whole regular file of `role`, refusing one larger than the role's limit.
pub fn read(path: &Path, role: FileRole) -> Result<Vec<u8>> {
    let limit = role.limit();
    let (file, size) = open_regular(path, role)?;
    if size > limit {
        return Err(too_large(path, role, Some(size), limit));
    }
    read_at_most(path, file, size, limit)?.ok_or_else(|| too_large(path, role, None, limit))
}

/// Reads a whole regular text file of `role` (invalid UTF-8 is an error).
pub fn read_text(path: &Path, role: FileRole) -> Result<String> {
    String::from_utf8(read(path, role)?)
        .map_err(|_| Error::parse(path, format!("is not UTF-8 text; {} must be", role.noun())))
}

/// A glTF buffer file read to exactly its declared length.
#[derive(Debug)]
pub struct BufferRead {
    /// The buffer's bytes, exactly `byteLength` of them.
    pub bytes: Vec<u8>,
    /// Set when the file holds more than the buffer declares (the rest is ignored).
    pub extra_bytes: u64,
}

/// Reads exactly `byte_length` bytes of a glTF buffer file. A shorter file is an error, found
/// from its size before anything is allocated.
pub fn read_buffer(path: &Path, byte_length: u64) -> Result<BufferRead> {
    let role = FileRole::Buffer;
    if byte_length > role.limit() {
        return Err(Error::parse(
            path,
            format!(
                "the buffer declares a byteLength of {}, more than the {} accepted",
                format_bytes(byte_length),
                format_bytes(role.limit())
            ),
        ));
    }
    let (file, size) = open_regular(path, role)?;
    if size < byte_length {
        return Err(Error::parse(
            path,
            format!("is {size} bytes, shorter than the buffer's byteLength of {byte_length}"),
        ));
    }
    let mut bytes = Vec::with_capacity(byte_length as usize);
    file.take(byte_length)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    if (bytes.len() as u64) < byte_length {
        return Err(Error::parse(
            path,
            format!(
                "ended after {} bytes, short of the buffer's byteLength of {byte_length}",
                bytes.len()
            ),
        ));
    }
    Ok(BufferRead {
        bytes,
        extra_bytes: size - byte_length,
    })
}

/// Folders that the files a scene refers to must lie in. Empty: no restriction (the default,
/// as in Blender and Mitsuba, so asset packs that reach `../textures/` keep working). With
/// several roots a file must lie inside every one of them, so a root named by a scene's own
/// settings file can narrow, never widen, one set by the command line or the environment.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct AssetRoots {
    /// Canonical paths of the roots.
    roots: Vec<PathBuf>,
}

impl AssetRoots {
    /// No restriction.
    pub fn unrestricted() -> AssetRoots {
        AssetRoots::default()
    }

    /// True when no root is set.
    pub fn is_unrestricted(&self) -> bool {
        self.roots.is_empty()
    }

    /// The canonical roots in force.
    pub fn roots(&self) -> &[PathBuf] {
        &self.roots
    }

    /// Adds a root folder; it must exist and be a directory.
    pub fn add(&mut self, dir: &Path) -> Result<()> {
        let canonical = std::fs::canonicalize(dir).map_err(|e| Error::io(dir, e))?;
        if !canonical.is_dir() {
            return Err(Error::parse(dir, "an asset root must be a directory"));
        }
        if !self.roots.contains(&canonical) {
            self.roots.push(canonical);
        }
        Ok(())
    }

    /// Checks that `path` (after `..` and symbolic links) lies inside every root. A file that
    /// does not exist passes: reading it reports that it is missing.
    pub fn check(&self, path: &Path) -> Result<()> {
        if self.roots.is_empty() {
            return Ok(());
        }
        let Ok(resolved) = std::fs::canonicalize(path) else {
            return Ok(());
        };
        for root in &self.roots {
            if !resolved.starts_with(root) {
                return Err(Error::parse(
                    path,
                    format!(
                        "resolves to {}, outside the asset root {}",
                        resolved.display(),
                        root.display()
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Decodes `%XX` escapes in a URI path (glTF URIs are URI-encoded); malformed escapes stay as
/// they are.
pub fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok();
            if let Some(v) = hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b.png"), "a b.png");
        assert_eq!(percent_decode("%41%42"), "AB");
        assert_eq!(percent_decode("50%"), "50%");
        assert_eq!(percent_decode("bad%zz"), "bad%zz");
        assert_eq!(percent_decode("end%2"), "end%2");
    }

    #[test]
    fn byte_formatting() {
        assert_eq!(format_bytes(12), "12 bytes");
        assert_eq!(format_bytes(64 << 20), "64.0 MiB");
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
    }

    #[test]
    fn regular_files_only_and_bounded() {
        let dir = tempfile::tempdir().unwrap();
        let err = read(dir.path(), FileRole::Settings).unwrap_err().to_string();
        assert!(err.contains("is a directory, not a regular file"), "{err}");
        let err = read(Path::new("/dev/zero"), FileRole::Camera).unwrap_err().to_string();
        assert!(err.contains("/dev/zero: is a character device"), "{err}");
        let small = dir.path().join("small.json");
        std::fs::write(&small, b"{}").unwrap();
        assert_eq!(read_text(&small, FileRole::Settings).unwrap(), "{}");
        let buffer = read_buffer(&small, 1).unwrap();
        assert_eq!((buffer.bytes.as_slice(), buffer.extra_bytes), (&b"{"[..], 1));
        let err = read_buffer(&small, 3).unwrap_err().to_string();
        assert!(err.contains("shorter than the buffer's byteLength of 3"), "{err}");
        let err = read_buffer(&small, 1 << 40).unwrap_err().to_string();
        assert!(err.contains("more than the 4.0 GiB accepted"), "{err}");
        // A sparse file one byte past the text limit: refused from its size, nothing read.
        let big = dir.path().join("big.json");
        std::fs::File::create(&big)
            .unwrap()
            .set_len(MAX_TEXT_FILE_BYTES + 1)
            .unwrap();
        let err = read(&big, FileRole::Settings).unwrap_err().to_string();
        assert!(
            err.contains("is 67108865 bytes; a settings file may hold at most 64.0 MiB"),
            "{err}"
        );
        assert!(read_text(&small, FileRole::Camera).is_ok());
    }

    #[test]
    fn asset_roots_confine_after_dots_and_links() {
        let dir = tempfile::tempdir().unwrap();
        let inside = dir.path().join("scene");
        std::fs::create_dir(&inside).unwrap();
        std::fs::write(inside.join("a.bin"), b"x").unwrap();
        std::fs::write(dir.path().join("secret"), b"x").unwrap();
        let mut roots = AssetRoots::unrestricted();
        roots.check(&dir.path().join("secret")).unwrap();
        roots.add(&inside).unwrap();
        roots.check(&inside.join("a.bin")).unwrap();
        let err = roots.check(&inside.join("../secret")).unwrap_err().to_string();
        assert!(err.contains("outside the asset root"), "{err}");
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(dir.path().join("secret"), inside.join("link")).unwrap();
            assert!(roots.check(&inside.join("link")).is_err(), "a link out is refused");
        }
        assert!(roots.add(&inside.join("a.bin")).is_err(), "a root is a directory");
    }
}
