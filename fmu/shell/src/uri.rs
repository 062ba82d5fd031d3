//! `fmuResourceLocation` URIs to paths.

use std::path::PathBuf;

/// The local path of a `file:` URI: `file:///abs/path`, `file://localhost/abs/path` and
/// `file:/abs/path` are accepted, with percent-encoding (`%20`, UTF-8 bytes as `%C3%A9`, …).
pub fn resource_path(uri: &str) -> Result<PathBuf, String> {
    let rest = if uri.len() >= 5 && uri[..5].eq_ignore_ascii_case("file:") {
        &uri[5..]
    } else {
        return Err("only file: URIs are supported".to_string());
    };
    let path = if let Some(p) = rest.strip_prefix("//") {
        // authority: empty or localhost
        if p.starts_with('/') {
            p
        } else if p.len() >= 9 && p[..9].eq_ignore_ascii_case("localhost") && p[9..].starts_with('/') {
            &p[9..]
        } else {
            return Err("file URIs with a remote host are not supported".to_string());
        }
    } else if rest.starts_with('/') {
        rest
    } else {
        return Err("the path of a file URI must be absolute".to_string());
    };
    // drop a query or fragment
    let path = path.split(['?', '#']).next().unwrap_or(path);
    let bytes = percent_decode(path)?;
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStringExt;
        Ok(PathBuf::from(std::ffi::OsString::from_vec(bytes)))
    }
    #[cfg(not(unix))]
    {
        let s = String::from_utf8(bytes).map_err(|_| "the decoded path is not UTF-8".to_string())?;
        // file:///C:/dir → C:/dir
        let s = if s.len() > 2 && s.as_bytes()[2] == b':' {
            s[1..].to_string()
        } else {
            s
        };
        Ok(PathBuf::from(s))
    }
}

fn percent_decode(s: &str) -> Result<Vec<u8>, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = |c: u8| (c as char).to_digit(16);
            match (b.get(i + 1).copied().and_then(hex), b.get(i + 2).copied().and_then(hex)) {
                (Some(h), Some(l)) => {
                    out.push((h * 16 + l) as u8);
                    i += 3;
                }
                _ => return Err(format!("invalid percent-encoding at byte {i}")),
            }
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forms_masters_use() {
        assert_eq!(
            resource_path("file:///models/a%20b/resources").unwrap(),
            PathBuf::from("/models/a b/resources")
        );
        assert_eq!(
            resource_path("file:/models/x/resources/").unwrap(),
            PathBuf::from("/models/x/resources/")
        );
        assert_eq!(
            resource_path("FILE://localhost/models/x").unwrap(),
            PathBuf::from("/models/x")
        );
        assert_eq!(
            resource_path("file:///models/%C3%A9t%C3%A9").unwrap(),
            PathBuf::from("/models/été")
        );
        assert!(resource_path("http://example.org/r").is_err());
        assert!(resource_path("file://server/share").is_err());
        assert!(resource_path("file:relative/path").is_err());
        assert!(resource_path("file:///models/%zz").is_err());
    }
}
