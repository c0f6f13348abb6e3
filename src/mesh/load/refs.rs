//! References from a model file to other files (a glTF buffer's `uri`, an OBJ's
//! `mtllib`), resolved so that a model from a stranger reads only files beside it.
//!
//! In: the model's path, the reference as written (a glTF URI already percent-decoded)
//! and whether the user trusts the file. Out: the path to read, or why the reference is
//! refused: an absolute path, a URL (`file:`, `http:`, any scheme but `data:`, which the
//! readers decode themselves), or a path that leaves the model's folder through `..` or
//! a symbolic link. Trusted (`--allow-outside-refs`), absolute paths, `..` and links are
//! followed, and `file:` URLs read as paths; other schemes are never fetched.

use std::path::{Component, Path, PathBuf};

/// Why a reference is refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refused {
    /// An absolute path.
    Absolute,
    /// A `file:` URL.
    FileUrl,
    /// A URL of another scheme (`http:`, `s3:`, …): linework fetches nothing.
    Url,
    /// A path that climbs out of the model's folder with `..`.
    Climbs,
    /// A path that leads out of the model's folder through a symbolic link.
    Link,
}

impl Refused {
    /// The reason, as the end of a sentence whose subject is the reference.
    pub fn reason(self) -> &'static str {
        match self {
            Refused::Absolute => "is an absolute path",
            Refused::FileUrl => "is a file: URL",
            Refused::Url => "is a URL (linework reads only files)",
            Refused::Climbs => "climbs out of the model's folder",
            Refused::Link => "leads out of the model's folder through a symbolic link",
        }
    }

    /// What the user can do about it, for the end of the message.
    pub fn remedy(self) -> &'static str {
        match self {
            Refused::Url => "download it beside the model",
            _ => "--allow-outside-refs reads it, if you trust the file",
        }
    }
}

/// Where the file named by `reference` in the model `model` lies, or why it may not be
/// read.
pub fn resolve_reference(
    model: &Path,
    reference: &str,
    allow_outside: bool,
) -> Result<PathBuf, Refused> {
    let dir = model.parent().unwrap_or(Path::new(""));
    let reference = match url_scheme(reference) {
        Some(scheme) if scheme.eq_ignore_ascii_case("file") => {
            if !allow_outside {
                return Err(Refused::FileUrl);
            }
            file_url_path(reference)
        }
        Some(_) => return Err(Refused::Url),
        None => reference,
    };
    let path = Path::new(reference);
    if allow_outside {
        return Ok(dir.join(path));
    }
    if path.has_root() || path.components().any(|c| matches!(c, Component::Prefix(_))) {
        return Err(Refused::Absolute);
    }
    let mut inside = PathBuf::new();
    for c in path.components() {
        match c {
            Component::Normal(part) => inside.push(part),
            Component::CurDir => {}
            Component::ParentDir => {
                if !inside.pop() {
                    return Err(Refused::Climbs);
                }
            }
            Component::RootDir | Component::Prefix(_) => return Err(Refused::Absolute),
        }
    }
    let file = dir.join(&inside);
    // Through a symbolic link (the file or a folder on the way), the real file may lie
    // elsewhere: compare the real paths. (A file that does not exist is read as missing.)
    if let (Ok(real_dir), Ok(real_file)) = (real_folder(dir), file.canonicalize()) {
        if !real_file.starts_with(&real_dir) {
            return Err(Refused::Link);
        }
    }
    Ok(file)
}

/// The folder `dir` with every link resolved (`""` is the current folder).
fn real_folder(dir: &Path) -> std::io::Result<PathBuf> {
    if dir.as_os_str().is_empty() {
        std::env::current_dir()?.canonicalize()
    } else {
        dir.canonicalize()
    }
}

/// The scheme of `reference` when it is a URL (`scheme:` with a scheme of two or more
/// letters, digits, `+`, `-` or `.`, starting with a letter; one letter is a drive).
fn url_scheme(reference: &str) -> Option<&str> {
    let (scheme, _) = reference.split_once(':')?;
    let mut chars = scheme.chars();
    let first = chars.next()?;
    (scheme.len() > 1
        && first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)))
    .then_some(scheme)
}

/// The path of a `file:` URL: `file:///a/b` and `file:/a/b` are `/a/b`,
/// `file://localhost/a/b` too.
fn file_url_path(url: &str) -> &str {
    let rest = &url[5..];
    match rest.strip_prefix("//") {
        Some(authority_and_path) => {
            let at = authority_and_path
                .find('/')
                .unwrap_or(authority_and_path.len());
            &authority_and_path[at..]
        }
        None => rest,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_stay_in_the_model_folder() {
        let model = Path::new("models/car/car.gltf");
        let ok = |r: &str| resolve_reference(model, r, false);
        assert_eq!(ok("car.bin"), Ok(PathBuf::from("models/car/car.bin")));
        assert_eq!(
            ok("./parts/../car.bin"),
            Ok(PathBuf::from("models/car/car.bin"))
        );
        assert_eq!(
            ok("parts/wheel.bin"),
            Ok(PathBuf::from("models/car/parts/wheel.bin"))
        );
        assert_eq!(ok("/etc/passwd"), Err(Refused::Absolute));
        assert_eq!(ok("../../../../etc/passwd"), Err(Refused::Climbs));
        assert_eq!(ok("parts/../../x.bin"), Err(Refused::Climbs));
        assert_eq!(ok("file:///etc/passwd"), Err(Refused::FileUrl));
        assert_eq!(ok("FILE:car.bin"), Err(Refused::FileUrl));
        for url in [
            "http://example.com/a.bin",
            "https://x/y",
            "ftp://x",
            "s3://b/k",
        ] {
            assert_eq!(ok(url), Err(Refused::Url), "{url}");
        }
        // A colon in a file name is no scheme when a letter alone stands before it,
        // nor when what stands before it cannot be one.
        assert_eq!(ok("a:b.bin"), Ok(PathBuf::from("models/car/a:b.bin")));
        assert_eq!(
            ok("my part:2.bin"),
            Ok(PathBuf::from("models/car/my part:2.bin"))
        );
    }

    #[test]
    fn trusted_files_may_refer_anywhere() {
        let model = Path::new("m/car.gltf");
        let trusted = |r: &str| resolve_reference(model, r, true);
        assert_eq!(trusted("/etc/passwd"), Ok(PathBuf::from("/etc/passwd")));
        assert_eq!(trusted("../x.bin"), Ok(PathBuf::from("m/../x.bin")));
        assert_eq!(
            trusted("file:///data/x.bin"),
            Ok(PathBuf::from("/data/x.bin"))
        );
        assert_eq!(
            trusted("file://localhost/data/x.bin"),
            Ok(PathBuf::from("/data/x.bin"))
        );
        assert!(trusted("http://example.com/x.bin").is_err());
    }
}
