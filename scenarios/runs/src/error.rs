//! The error of a `mog` command (`scene run`, `run`, `report`): one line saying where (the
//! file, line and column when known, the table or key) and what is wrong, and a kind that
//! decides the exit code. Scene files and sweeps report with this one type, under the names
//! `scene_file::SceneError` and `sweep::SweepError`.

use std::ops::Range;

use crate::output::OutputError;

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// the input is wrong (a scene or sweep file, the arguments, the output directory);
    /// nothing was written (exit 2)
    Input,
    /// the output could not be written or read back, or a trial runner failed (exit 1)
    Output,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CommandError {
    pub kind: ErrorKind,
    pub message: String,
}

impl CommandError {
    pub fn input(message: impl Into<String>) -> Self {
        CommandError { kind: ErrorKind::Input, message: message.into() }
    }

    pub fn output(message: impl Into<String>) -> Self {
        CommandError { kind: ErrorKind::Output, message: message.into() }
    }

    /// The process exit code for this error: 2 for bad input, 1 for failed output.
    pub fn exit_code(&self) -> u8 {
        match self.kind {
            ErrorKind::Input => 2,
            ErrorKind::Output => 1,
        }
    }
}

impl std::fmt::Display for CommandError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CommandError {}

impl From<OutputError> for CommandError {
    fn from(e: OutputError) -> Self {
        match e {
            OutputError::Refused(m) => CommandError::input(m),
            OutputError::Io(m) => CommandError::output(m),
        }
    }
}

/// 1-based line and column of byte `offset` in `text`, counted as the toml crate counts them
/// (columns in characters; an offset at the very end stays on the last line).
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    if text.is_empty() {
        return (1, offset + 1);
    }
    let index = offset.min(text.len() - 1);
    let past_end = offset - index;
    let line_start = text[..index].rfind('\n').map_or(0, |nl| nl + 1);
    let line = text[..line_start].matches('\n').count();
    let column = text.get(line_start..index).map_or(index - line_start, |s| s.chars().count());
    (line + 1, column + past_end + 1)
}

/// `source:line:col: ` for a span of the file's text.
pub(crate) fn at_span(source: &str, text: &str, span: Range<usize>) -> String {
    let (line, col) = line_col(text, span.start);
    format!("{source}:{line}:{col}: ")
}

/// A toml error (syntax, unknown key, wrong type) as one input error:
/// `source:line:col: {context}{message}`, the message's lines joined; `context` names the
/// table or key at the error's byte offset (empty when there is nothing to add).
pub(crate) fn from_toml(source: &str, text: &str, e: &toml::de::Error, context: impl Fn(usize) -> String) -> CommandError {
    let message = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join(", ");
    match e.span() {
        Some(span) => CommandError::input(format!("{}{}{message}", at_span(source, text, span.clone()), context(span.start))),
        None => CommandError::input(format!("{source}: {message}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        let text = "ab\ncde\n";
        assert_eq!(line_col(text, 0), (1, 1));
        assert_eq!(line_col(text, 1), (1, 2));
        assert_eq!(line_col(text, 3), (2, 1));
        assert_eq!(line_col(text, 5), (2, 3));
    }

    #[test]
    fn line_col_agrees_with_toml() {
        // inside the text, and at its very end (an unterminated array, an unterminated string)
        for text in ["[world]\ndt = 0.002\n\n[[body]]\nname = \"a\"\nposition = [1.0, 2.0\n", "name = \"x\ntrials = = 3\n", "a = 1\nb = [1,", "a = \"x"] {
            let e = toml::from_str::<toml::Table>(text).unwrap_err();
            let (line, col) = line_col(text, e.span().unwrap().start);
            assert!(e.to_string().contains(&format!("line {line}, column {col}")), "{text:?}: {e} vs {line}:{col}");
        }
    }

    #[test]
    fn kinds_give_the_exit_codes() {
        assert_eq!(CommandError::input("x").exit_code(), 2);
        assert_eq!(CommandError::output("x").exit_code(), 1);
        assert_eq!(CommandError::from(OutputError::Refused("r".into())), CommandError::input("r"));
        assert_eq!(CommandError::from(OutputError::Io("w".into())).kind, ErrorKind::Output);
        assert_eq!(CommandError::input("one line").to_string(), "one line");
    }
}
