//! Draws input errors ([`formats::Failure`]) for stderr as miette reports that point at the
//! file span.

use std::io::IsTerminal;

use formats::Failure;
use miette::{GraphicalReportHandler, GraphicalTheme};

/// Renders failures for stderr: colours and Unicode only on a terminal without `NO_COLOR`;
/// a fixed width so that output is reproducible.
#[derive(Debug)]
pub struct Renderer {
    handler: GraphicalReportHandler,
}

impl Renderer {
    /// A renderer suited to the current stderr.
    pub fn for_stderr() -> Self {
        let fancy = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
        Self::new(fancy)
    }

    /// A renderer with or without colours and Unicode.
    pub fn new(fancy: bool) -> Self {
        let theme = if fancy {
            GraphicalTheme::unicode()
        } else {
            GraphicalTheme::none()
        };
        let handler = GraphicalReportHandler::new_themed(theme)
            .with_width(100)
            .with_links(false);
        Self { handler }
    }

    /// The failure as text.
    pub fn render(&self, failure: &Failure) -> String {
        let mut out = String::new();
        if self.handler.render_report(&mut out, failure).is_err() {
            out = format!("error: {failure}\n");
        }
        out
    }

    /// Prints the failure on stderr.
    pub fn eprint(&self, failure: &Failure) {
        // A closed stderr stops the messages, never the run.
        let _ = std::io::Write::write_all(&mut std::io::stderr(), self.render(failure).as_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formats::set::{Loc, SourceFile};

    #[test]
    fn rendering_names_file_line_and_column() {
        let src = SourceFile::with_text("a.toml", "x = 1\nbad = 2\n");
        let f = Failure::new(&src, Loc::Span(6..9), "unknown key").for_specimen("3");
        let text = Renderer::new(false).render(&f);
        assert!(text.contains("a.toml:2:1"), "{text}");
    }
}
