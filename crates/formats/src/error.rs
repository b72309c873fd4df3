//! Errors about inputs as values: a [`Failure`] names the file, line and column, the
//! specimen and the offending key, and says how bad it is ([`Severity`]). It implements
//! [`miette::Diagnostic`] so that a program can draw it with its span; this crate never prints.

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, SourceCode};

use crate::set::{Loc, SourceFile};

/// How bad a failure is: it decides the exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// One specimen (or one set's specimens) could not run: exit 1.
    Specimen,
    /// A file could not be read or parsed, or names an unknown mechanism: exit 2.
    Fatal,
}

/// One error about an input, pointing at where it is.
#[derive(Debug, Clone)]
pub struct Failure {
    /// The file.
    pub source: Arc<SourceFile>,
    /// Where in the file.
    pub loc: Loc,
    /// The specimen concerned, if any.
    pub specimen: Option<String>,
    /// What is wrong.
    pub message: String,
    /// How to fix it (a suggested name, the accepted values).
    pub help: Option<String>,
    /// Exit-code class.
    pub severity: Severity,
}

impl Failure {
    /// A specimen-level failure.
    pub fn new(source: &Arc<SourceFile>, loc: Loc, message: impl Into<String>) -> Self {
        Self {
            source: Arc::clone(source),
            loc,
            specimen: None,
            message: message.into(),
            help: None,
            severity: Severity::Specimen,
        }
    }

    /// A file-level failure (exit 2).
    pub fn fatal(source: &Arc<SourceFile>, loc: Loc, message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Fatal,
            ..Self::new(source, loc, message)
        }
    }

    /// The same failure about specimen `id`.
    pub fn for_specimen(mut self, id: impl Into<String>) -> Self {
        self.specimen = Some(id.into());
        self
    }

    /// The same failure with a hint.
    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// The 1-based line and column, when known.
    pub fn line_col(&self) -> Option<(usize, Option<usize>)> {
        match &self.loc {
            Loc::Span(r) => self.source.line_col(r.start).map(|(l, c)| (l, Some(c))),
            Loc::Line(l) => Some((*l, None)),
            Loc::Unknown => None,
        }
    }

    /// The message with specimen, without the file position (for JSON `errors`).
    pub fn detail(&self) -> String {
        match &self.specimen {
            Some(id) => format!("specimen `{id}`: {}", self.message),
            None => self.message.clone(),
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source.name)?;
        match self.line_col() {
            Some((l, Some(c))) => write!(f, ":{l}:{c}")?,
            Some((l, None)) => write!(f, ":{l}")?,
            None => {}
        }
        write!(f, ": {}", self.detail())
    }
}

impl std::error::Error for Failure {}

impl Diagnostic for Failure {
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        match (&self.loc, &self.source.text) {
            (Loc::Span(_), Some(text)) => Some(text as &dyn SourceCode),
            _ => None,
        }
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        let Loc::Span(r) = &self.loc else { return None };
        self.source.text.as_ref()?;
        let span = LabeledSpan::new_with_span(Some("here".into()), r.clone());
        Some(Box::new(std::iter::once(span)))
    }
}

/// The known name closest to `unknown`, if close enough to be a plausible misspelling.
pub fn closest<'a>(unknown: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    known
        .into_iter()
        .map(|k| (strsim::jaro_winkler(unknown, k), k))
        .filter(|(score, _)| *score > 0.7)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, k)| k)
}

/// Help text for an unknown key: the closest known one, or the list.
pub fn suggest(unknown: &str, what: &str, known: &[&str]) -> String {
    match closest(unknown, known.iter().copied()) {
        Some(k) => format!("did you mean `{k}`?"),
        None if known.is_empty() => format!("this mechanism has no {what}s"),
        None => format!("known {what}s: {}", known.join(", ")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_finds_misspelling() {
        let known = ["lp_origin", "lp_insertion", "eb4_tip"];
        assert_eq!(closest("lp_orgin", known), Some("lp_origin"));
        assert_eq!(closest("zzz", known), None);
    }

    #[test]
    fn display_names_file_line_and_column() {
        let src = SourceFile::with_text("a.toml", "x = 1\nbad = 2\n");
        let f = Failure::new(&src, Loc::Span(6..9), "unknown key").for_specimen("3");
        assert_eq!(f.to_string(), "a.toml:2:1: specimen `3`: unknown key");
    }
}
