//! Reading a file a study names (`track.irregularities.file`) on the command line: a relative
//! path is resolved against the directory of the study file (an absolute path is taken as it
//! is), anything that is not a regular file (directory, device such as `/dev/zero`, FIFO,
//! socket) is refused from its metadata before it is opened, a file over [`MAX_FILE_BYTES`] is
//! refused, and the read itself stops at that limit (`take`) so a file that grows or is swapped
//! between the check and the read cannot exhaust memory. Errors never echo the content: at
//! most [`excerpt`] of it, short and with control characters escaped.

use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest file a study may name, bytes (64 MiB: a measured record of 1 000 km sampled every
/// 0.25 m at 60 bytes a line is 240 MB, a realistic 100 km one 24 MB).
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Longest excerpt of file content quoted in an error, characters.
pub const EXCERPT_CHARS: usize = 60;

/// At most [`EXCERPT_CHARS`] characters of `text`, control and non-ASCII-printable characters
/// escaped (`\n`, `\u{0}`), `…` when cut.
pub fn excerpt(text: &str) -> String {
    excerpt_of(text, EXCERPT_CHARS)
}

/// At most `max_chars` characters of `text`, escaped as [`excerpt`] does.
pub fn excerpt_of(text: &str, max_chars: usize) -> String {
    let mut out = String::new();
    for (count, c) in text.chars().enumerate() {
        if count == max_chars {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Where `name` (as written in the study) lies for a study file at `study_path`.
pub fn resolve(study_path: &Path, name: &str) -> PathBuf {
    let path = Path::new(name);
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        study_path
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(path)
    }
}

/// Reads the file `name` of the study at `study_path` as text (module docs for the checks).
pub fn read_study_file(study_path: &Path, name: &str) -> Result<String, String> {
    read_limited(&resolve(study_path, name), MAX_FILE_BYTES)
}

/// Reads the file `name` relative to the directory `dir` of the study (an absolute `name` is
/// taken as it is), with the checks of [`read_limited`].
pub fn read_relative_to(dir: &Path, name: &str) -> Result<String, String> {
    read_limited(&dir.join(name), MAX_FILE_BYTES)
}

/// Reads `path` as UTF-8 text if it is a regular file of at most `limit` bytes.
pub fn read_limited(path: &Path, limit: u64) -> Result<String, String> {
    let shown = excerpt(&path.display().to_string());
    let metadata = std::fs::metadata(path).map_err(|e| format!("{shown}: {e}"))?;
    if !metadata.is_file() {
        let what = if metadata.is_dir() {
            "a directory"
        } else {
            "not a regular file (a device, FIFO or socket)"
        };
        return Err(format!("{shown}: is {what}; name a regular file"));
    }
    if metadata.len() > limit {
        return Err(format!(
            "{shown}: {} bytes, more than the limit of {limit} bytes",
            metadata.len()
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("{shown}: {e}"))?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("{shown}: {e}"))?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "{shown}: more than the limit of {limit} bytes (the file grew while read)"
        ));
    }
    String::from_utf8(bytes).map_err(|error| {
        let at = error.utf8_error().valid_up_to();
        let before = String::from_utf8_lossy(&error.as_bytes()[at.saturating_sub(20)..at]).into_owned();
        format!(
            "{shown}: not UTF-8 text (byte {at}, after \"{}\")",
            excerpt(&before)
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_excerpt_is_short_and_escapes_control_characters() {
        let text = format!("root:x:0:0\n\u{0}\u{1b}[2J{}", "y".repeat(100));
        let shown = excerpt(&text);
        assert!(shown.starts_with("root:x:0:0\\n\\u{0}\\u{1b}[2J"), "{shown}");
        assert!(!shown.chars().any(char::is_control), "{shown}");
        assert_eq!(shown.chars().filter(|c| *c == 'y').count(), EXCERPT_CHARS - 16);
        assert!(shown.ends_with('…'));
    }

    #[test]
    fn a_relative_path_is_resolved_against_the_study_directory() {
        assert_eq!(
            resolve(Path::new("/data/studies/s.json"), "rec/m.csv"),
            PathBuf::from("/data/studies/rec/m.csv")
        );
        assert_eq!(resolve(Path::new("s.json"), "m.csv"), PathBuf::from("m.csv"));
        assert_eq!(resolve(Path::new("/a/s.json"), "/b/m.csv"), PathBuf::from("/b/m.csv"));
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_directories_are_refused_before_they_are_read() {
        let error = read_limited(Path::new("/dev/zero"), MAX_FILE_BYTES).unwrap_err();
        assert!(error.contains("not a regular file"), "{error}");
        let error = read_limited(Path::new("/tmp"), MAX_FILE_BYTES).unwrap_err();
        assert!(error.contains("a directory"), "{error}");
    }

    #[test]
    fn a_file_over_the_limit_is_refused() {
        let dir = std::env::temp_dir().join(format!("railopt-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("big.csv");
        std::fs::write(&path, vec![b'1'; 2000]).expect("write");
        let error = read_limited(&path, 1000).unwrap_err();
        assert!(error.contains("2000 bytes, more than the limit of 1000"), "{error}");
        assert_eq!(read_limited(&path, 2000).expect("at the limit").len(), 2000);
        std::fs::remove_dir_all(&dir).ok();
    }
}
