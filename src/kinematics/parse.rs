//! Reading URDF text with urdf-rs, and errors that say where the problem is.

use std::path::Path;

use super::error::KinematicsError;

/// The origin shown for a model loaded from a string.
pub const TEXT_ORIGIN: &str = "URDF text";

/// Reads and parses a URDF file.
pub(crate) fn read_file(path: &Path) -> Result<(urdf_rs::Robot, String), KinematicsError> {
    let text = std::fs::read_to_string(path).map_err(|error| KinematicsError::Read {
        path: path.to_path_buf(),
        error,
    })?;
    let origin = path.display().to_string();
    parse(&text, &origin).map(|robot| (robot, origin))
}

/// Parses URDF text; `origin` names it in errors.
pub(crate) fn parse(text: &str, origin: &str) -> Result<urdf_rs::Robot, KinematicsError> {
    urdf_rs::read_from_string(text).map_err(|err| {
        let message = err.to_string();
        let (line, message) = match xml_position(&message) {
            Some((line, reason)) => (Some(line), reason),
            None if message == "No elements found" => (
                None,
                "no complete XML element: the file is empty, cut short, or not XML".to_string(),
            ),
            None => (find_line(text, &message), message),
        };
        KinematicsError::Parse {
            origin: origin.to_string(),
            line,
            message,
        }
    })
}

/// The XML parser's `Parse error; Line: L, Column: C, Reason: R` as `(L, "column C: R")`.
fn xml_position(message: &str) -> Option<(usize, String)> {
    let rest = message.split_once("Line: ")?.1;
    let (line, rest) = rest.split_once(',')?;
    let line = line.trim().parse().ok()?;
    let (column, reason) = rest.split_once(", Reason: ")?;
    let column = column.trim().trim_start_matches("Column:").trim();
    Some((line, format!("column {column}: {reason}")))
}

/// The line of the value a URDF-level error quotes (`` `value` `` or `[value]`), when the
/// text has it exactly once as an attribute value.
fn find_line(text: &str, message: &str) -> Option<usize> {
    let quoted = |open: char, close: char| {
        let start = message.find(open)? + open.len_utf8();
        let len = message[start..].find(close)?;
        Some(message[start..start + len].to_string())
    };
    let value = quoted('`', '`').or_else(|| quoted('[', ']'))?;
    let hits: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains(&format!("\"{value}\"")) || l.contains(&format!("'{value}'")))
        .map(|(i, _)| i + 1)
        .collect();
    match hits.as_slice() {
        [line] => Some(*line),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_of(text: &str) -> (Option<usize>, String) {
        match parse(text, "t.urdf") {
            Err(KinematicsError::Parse { line, message, .. }) => (line, message),
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    #[test]
    fn xml_syntax_error_has_its_line() {
        let (line, message) = line_of(
            "<robot name='r'>
<link name='a'/>
<joint name='j' type='fixed'>
</joint
</robot>",
        );
        assert_eq!(line, Some(5), "{message}");
        assert!(message.starts_with("column"), "{message}");
    }

    #[test]
    fn urdf_value_error_finds_its_line() {
        let text = "<robot name='r'>\n<link name='a'/>\n<link name='b'/>\n\
                    <joint name='j' type='revolut'>\n<parent link='a'/>\n<child link='b'/>\n</joint>\n</robot>";
        let (line, message) = line_of(text);
        assert_eq!(line, Some(4), "{message}");
        let text = "<robot name='r'>\n<link name='a'/>\n<link name='b'/>\n\
                    <joint name='j' type='fixed'>\n<origin xyz='0 0'/>\n<parent link='a'/>\n<child link='b'/>\n</joint>\n</robot>";
        assert_eq!(line_of(text).0, Some(5));
    }

    #[test]
    fn not_xml() {
        let (line, message) = line_of("this is not a URDF");
        assert_eq!(line, None);
        assert!(message.contains("not XML"), "{message}");
    }
}
