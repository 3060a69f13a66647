//! Splitting CSV lines into fields. rca never quotes a field (none can hold a comma), but a
//! file that went through a spreadsheet may have `"…"` fields, so double quotes are honoured.

/// The fields of one line (without its line terminator). `"a,b"` is one field `a,b`, and `""`
/// inside quotes is one `"`; surrounding spaces are kept.
pub(crate) fn split_line(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut in_quotes = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, in_quotes) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', true) => in_quotes = false,
            ('"', false) if field.is_empty() => in_quotes = true,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// Non-blank lines of `text` with their 1-based line numbers, `\r\n` or `\n` terminated.
pub(crate) fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !l.trim().is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_and_quoted_fields() {
        assert_eq!(split_line("a,,b"), ["a", "", "b"]);
        assert_eq!(split_line(""), [""]);
        assert_eq!(
            split_line("\"x,y\",\"say \"\"hi\"\"\",z"),
            ["x,y", "say \"hi\"", "z"]
        );
    }

    #[test]
    fn blank_lines_skipped_and_numbered() {
        let v: Vec<_> = numbered_lines("h\r\n\n1,2\n").collect();
        assert_eq!(v, [(1, "h"), (3, "1,2")]);
    }
}
