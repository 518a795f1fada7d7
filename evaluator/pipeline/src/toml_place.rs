//! Locating a place in a TOML text, for error messages that name the file,
//! the line and the field: the 1-based line and column of a byte offset, and
//! the dotted key written there (`kick.motion`, `keyframe[2].swing.r_m`).
//! Shared by the motion files, the group files and the run configuration.

/// Where a byte offset lies in a TOML text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Place {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
    /// The dotted key whose value holds the offset, if the line assigns one.
    pub key: Option<String>,
}

/// The place of byte offset `at` (clamped to the text) in `text`.
pub fn place(text: &str, at: usize) -> Place {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    let line_end = text[at..].find('\n').map_or(text.len(), |i| at + i);
    let keys = keys_before(&text[line_start..line_end], at - line_start);
    let key = (!keys.is_empty()).then(|| {
        let mut path = table_of(&text[..line_start]);
        path.extend(keys);
        path.join(".")
    });
    Place { line, column, key }
}

/// Pulls a field name out of a toml/serde message (`missing field `x``,
/// `unknown field `x``, `unknown variant `x``).
pub fn field_from_toml_message(message: &str) -> Option<String> {
    for marker in ["missing field `", "unknown field `", "unknown variant `"] {
        if let Some(i) = message.find(marker) {
            let rest = &message[i + marker.len()..];
            if let Some(j) = rest.find('`') {
                return Some(rest[..j].to_string());
            }
        }
    }
    None
}

/// The keys assigned on a line up to column `upto`, outermost first:
/// `swing = { r_m = 1, h_m = "x" }` at the `"x"` gives [swing, h_m].
fn keys_before(line: &str, upto: usize) -> Vec<String> {
    let mut keys: Vec<String> = Vec::new();
    let mut depth_keys: Vec<usize> = Vec::new(); // keys.len() at each `{`
    let mut token = String::new();
    let mut in_string = false;
    for c in line[..upto].chars() {
        if in_string {
            if c == '"' {
                in_string = false;
            }
            continue;
        }
        match c {
            '"' => in_string = true,
            '#' => break,
            '{' => depth_keys.push(keys.len()),
            '}' => keys.truncate(depth_keys.pop().unwrap_or(0)),
            ',' => keys.truncate(depth_keys.last().copied().unwrap_or(0)),
            '=' => {
                let depth = depth_keys.last().copied().unwrap_or(0);
                keys.truncate(depth);
                keys.push(token.trim().to_string());
                token.clear();
                continue;
            }
            _ => {}
        }
        if c.is_alphanumeric() || c == '_' || c == '-' || c == '.' {
            token.push(c);
        } else if !c.is_whitespace() {
            token.clear();
        } else if !token.trim().is_empty() && !token.ends_with(' ') {
            token.push(' ');
        }
    }
    keys.retain(|k| !k.is_empty());
    keys
}

/// The table path in force after `text`: `[kick]` gives [kick], the third
/// `[[keyframe]]` gives [keyframe[2]].
fn table_of(text: &str) -> Vec<String> {
    let mut path = Vec::new();
    let mut array_counts: Vec<(String, usize)> = Vec::new();
    for raw in text.lines() {
        let line = raw.trim();
        if let Some(name) = line.strip_prefix("[[").and_then(|l| l.split("]]").next()) {
            let name = name.trim().to_string();
            let n = match array_counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    array_counts.push((name.clone(), 0));
                    0
                }
            };
            path = vec![format!("{name}[{n}]")];
        } else if let Some(name) = line.strip_prefix('[').and_then(|l| l.split(']').next()) {
            path = vec![name.trim().to_string()];
        }
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(text: &str, needle: &str) -> Place {
        place(text, text.find(needle).expect("needle in text"))
    }

    #[test]
    fn top_level_key() {
        let text = "seed = 1\npopulation = \"x\"\n";
        assert_eq!(
            at(text, "\"x\""),
            Place {
                line: 2,
                column: 14,
                key: Some("population".into())
            }
        );
    }

    #[test]
    fn table_and_array_of_tables() {
        let text = "[kick]\nmotion = 3\n";
        assert_eq!(at(text, "3").key.as_deref(), Some("kick.motion"));
        let text = "[[keyframe]]\ntime_s = 0\n[[keyframe]]\ntime_s = \"a\"\n";
        let p = at(text, "\"a\"");
        assert_eq!((p.line, p.key.as_deref()), (4, Some("keyframe[1].time_s")));
    }

    #[test]
    fn inline_tables_nest() {
        let text = "[[keyframe]]\nswing = { r_m = 0.1, h_m = \"x\" }\n";
        assert_eq!(
            at(text, "\"x\"").key.as_deref(),
            Some("keyframe[0].swing.h_m")
        );
        let text = "a = { b = { c = 1 }, d = \"y\" }\n";
        assert_eq!(at(text, "\"y\"").key.as_deref(), Some("a.d"));
    }

    #[test]
    fn no_key_on_a_header_or_past_the_end() {
        let text = "[kick\n";
        assert_eq!(at(text, "kick").key, None);
        assert_eq!(place(text, 999).line, 2);
    }
}
