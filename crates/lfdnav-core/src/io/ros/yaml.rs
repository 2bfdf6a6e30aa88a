//! The flat YAML of a `map_server` map: `key: value` lines, `#` comments, quoted scalars, and
//! `origin` as a flow or block sequence; errors name the file and the line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::ros::{RosMapInfo, RosMode, DEFAULT_FREE_THRESH, DEFAULT_OCCUPIED_THRESH};

/// Keys of a flat YAML file with the line each was on.
pub(super) type YamlKeys = BTreeMap<String, (usize, Value)>;

#[derive(Debug)]
pub(super) enum Value {
    Scalar(String),
    List(Vec<String>),
}

/// Parses the YAML text of a `map_server` map; `path` names the file in errors. Does not read
/// the image.
///
/// ```
/// use lfdnav_core::io::ros::{parse_ros_yaml, RosMode};
/// let info = parse_ros_yaml(b"image: a.png\nresolution: 0.1\norigin: [1, 2, 0]\nmode: raw\n", "a.yaml").unwrap();
/// assert_eq!((info.resolution, info.origin, info.mode), (0.1, [1.0, 2.0, 0.0], RosMode::Raw));
/// let err = parse_ros_yaml(b"resolution: 0.1\n", "b.yaml").unwrap_err();
/// assert_eq!(err.to_string(), "b.yaml:1: missing key `image`");
/// ```
pub fn parse_ros_yaml(text: &[u8], path: impl AsRef<Path>) -> Result<RosMapInfo> {
    let path = path.as_ref();
    let (keys, last_line) = parse_flat_yaml(text, path)?;
    let err = |line: usize, msg: String| Error::parse(path, line, msg);
    let scalar = |key: &str| -> Result<Option<(usize, &str)>> {
        match keys.get(key) {
            None => Ok(None),
            Some((line, Value::Scalar(s))) => Ok(Some((*line, s.as_str()))),
            Some((line, Value::List(_))) => Err(err(*line, format!("`{key}` must be a single value"))),
        }
    };
    let number = |key: &str| -> Result<Option<(usize, f64)>> {
        match scalar(key)? {
            None => Ok(None),
            Some((line, s)) => match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some((line, v))),
                _ => Err(err(line, format!("`{key}` must be a finite number, got {s:?}"))),
            },
        }
    };

    let (_, image) = scalar("image")?.ok_or_else(|| err(last_line, "missing key `image`".to_string()))?;
    if image.is_empty() {
        return Err(err(keys["image"].0, "`image` is empty".into()));
    }
    let (res_line, resolution) =
        number("resolution")?.ok_or_else(|| err(last_line, "missing key `resolution`".to_string()))?;
    if resolution <= 0.0 {
        return Err(err(res_line, format!("`resolution` must be positive, got {resolution}")));
    }
    let origin = match keys.get("origin") {
        None => [0.0; 3],
        Some((line, Value::Scalar(_))) => {
            return Err(err(*line, "`origin` must be a list [x, y, yaw]".into()))
        }
        Some((line, Value::List(items))) => {
            if items.len() != 3 {
                return Err(err(
                    *line,
                    format!("`origin` must have 3 numbers [x, y, yaw], got {}", items.len()),
                ));
            }
            let mut o = [0.0; 3];
            for (slot, item) in o.iter_mut().zip(items) {
                *slot = match item.parse::<f64>() {
                    Ok(v) if v.is_finite() => v,
                    _ => return Err(err(*line, format!("`origin` entry {item:?} is not a finite number"))),
                };
            }
            o
        }
    };
    let negate = match scalar("negate")? {
        None => false,
        Some((_, "0" | "false" | "False" | "FALSE")) => false,
        Some((_, "1" | "true" | "True" | "TRUE")) => true,
        Some((line, other)) => return Err(err(line, format!("`negate` must be 0 or 1, got {other:?}"))),
    };
    let thresh = |key: &str, default: f64| -> Result<(usize, f64)> {
        let (line, v) = number(key)?.unwrap_or((last_line, default));
        if !(0.0..=1.0).contains(&v) {
            return Err(err(line, format!("`{key}` must be in [0, 1], got {v}")));
        }
        Ok((line, v))
    };
    let (_, occupied_thresh) = thresh("occupied_thresh", DEFAULT_OCCUPIED_THRESH)?;
    let (free_line, free_thresh) = thresh("free_thresh", DEFAULT_FREE_THRESH)?;
    if free_thresh >= occupied_thresh {
        return Err(err(
            free_line,
            format!("`free_thresh` ({free_thresh}) must be below `occupied_thresh` ({occupied_thresh})"),
        ));
    }
    let mode = match scalar("mode")? {
        None => RosMode::Trinary,
        Some((_, "trinary")) => RosMode::Trinary,
        Some((_, "scale")) => RosMode::Scale,
        Some((_, "raw")) => RosMode::Raw,
        Some((line, other)) => {
            return Err(err(line, format!("`mode` must be trinary, scale or raw, got {other:?}")))
        }
    };
    Ok(RosMapInfo {
        image: PathBuf::from(image),
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
        mode,
    })
}

/// Splits the flat YAML into keys with their line numbers; also returns the last line number
/// (at least 1), used for "missing key" errors.
pub(super) fn parse_flat_yaml(text: &[u8], path: &Path) -> Result<(YamlKeys, usize)> {
    let text = std::str::from_utf8(text).map_err(|e| {
        let line = 1 + text[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        Error::parse(path, line, "not valid UTF-8")
    })?;
    let mut keys = YamlKeys::new();
    let mut open_block: Option<String> = None; // a key whose value is an indented `- item` list
    let mut last_line = 1;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        last_line = line_no;
        let line = strip_comment(raw);
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed == "---" || trimmed == "..." {
            continue;
        }
        if let Some(item) = trimmed.strip_prefix("- ").or(if trimmed == "-" { Some("") } else { None }) {
            let Some(key) = &open_block else {
                return Err(Error::parse(path, line_no, "list item outside a list"));
            };
            if let Some((_, Value::List(items))) = keys.get_mut(key) {
                items.push(unquote(item.trim()).to_string());
            }
            continue;
        }
        if line.starts_with([' ', '\t']) {
            return Err(Error::parse(path, line_no, "nested mappings are not supported in a map YAML"));
        }
        open_block = None;
        let Some((key, value)) = split_key(trimmed) else {
            return Err(Error::parse(path, line_no, format!("expected `key: value`, got {trimmed:?}")));
        };
        let key = unquote(key.trim()).to_string();
        let value = value.trim();
        let parsed = if value.is_empty() {
            open_block = Some(key.clone());
            Value::List(Vec::new())
        } else if let Some(inner) = value.strip_prefix('[') {
            let Some(inner) = inner.strip_suffix(']') else {
                return Err(Error::parse(
                    path,
                    line_no,
                    "unterminated `[` list (lists must fit on one line)",
                ));
            };
            let items: Vec<String> = if inner.trim().is_empty() {
                Vec::new()
            } else {
                inner.split(',').map(|s| unquote(s.trim()).to_string()).collect()
            };
            Value::List(items)
        } else {
            Value::Scalar(unquote(value).to_string())
        };
        if keys.contains_key(&key) {
            return Err(Error::parse(path, line_no, format!("duplicate key `{key}`")));
        }
        keys.insert(key, (line_no, parsed));
    }
    Ok((keys, last_line))
}

/// Removes a `#` comment (a `#` at the start or after whitespace, outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    let mut prev_space = true;
    for (i, ch) in line.char_indices() {
        match quote {
            Some(q) if ch == q => quote = None,
            Some(_) => {}
            None if ch == '"' || ch == '\'' => quote = Some(ch),
            None if ch == '#' && prev_space => return &line[..i],
            None => {}
        }
        prev_space = ch.is_whitespace();
    }
    line
}

/// Splits at the first `:` followed by a space or the end of the line, outside quotes.
fn split_key(line: &str) -> Option<(&str, &str)> {
    let bytes = line.as_bytes();
    let mut quote: Option<u8> = None;
    for (i, &b) in bytes.iter().enumerate() {
        match quote {
            Some(q) if b == q => quote = None,
            Some(_) => {}
            None if b == b'"' || b == b'\'' => quote = Some(b),
            None if b == b':' && (i + 1 == bytes.len() || bytes[i + 1] == b' ' || bytes[i + 1] == b'\t') => {
                return Some((&line[..i], &line[i + 1..]));
            }
            None => {}
        }
    }
    None
}

fn unquote(s: &str) -> &str {
    for q in ['"', '\''] {
        if s.len() >= 2 && s.starts_with(q) && s.ends_with(q) {
            return &s[1..s.len() - 1];
        }
    }
    s
}
