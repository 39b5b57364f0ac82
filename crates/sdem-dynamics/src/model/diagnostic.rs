//! Diagnostics: front-end errors and warnings as data, and their rustc-style rendering.
//!
//! A front end never prints. It returns [`Diagnostics`]: the source text it read and a
//! list of [`Diagnostic`]s, each with a severity, a message, an optional primary label
//! on a byte span, secondary labels and a help line. [`Diagnostics::render`] turns
//! them into text (through miette's graphical handler), with or without colour and at a
//! fixed width, so tests can compare the output byte for byte.

use std::fmt;
use std::ops::Range;

/// A byte range in the source text.
pub type Span = Range<usize>;

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    /// The model is rejected.
    Error,
    /// The model is accepted, but something looks suspicious; `strict` loading
    /// rejects it.
    Warning,
    /// The model is accepted and a value was changed as the user asked (e.g. an
    /// angle snapped) or carried exactly elsewhere; never an error, even when strict.
    Note,
}

/// A span with a short text shown under it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    /// The byte range the label points at.
    pub span: Span,
    /// The text written at the span.
    pub text: String,
}

/// One error or warning.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// The headline, e.g. "unknown field `mas` in link".
    pub message: String,
    /// The offending field, if it has a place in the source.
    pub primary: Option<Label>,
    /// Related places (e.g. where a duplicate name was first defined).
    pub secondary: Vec<Label>,
    /// What to do about it.
    pub help: Option<String>,
}

impl Diagnostic {
    /// An error with a message and nothing else.
    pub fn error(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            primary: None,
            secondary: Vec::new(),
            help: None,
        }
    }

    /// A warning with a message and nothing else.
    pub fn warning(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(message)
        }
    }

    /// Attaches the primary label (ignored when `span` is `None`, i.e. unknown).
    pub fn at(mut self, span: Option<Span>, text: impl Into<String>) -> Self {
        if let Some(span) = span {
            self.primary = Some(Label {
                span,
                text: text.into(),
            });
        }
        self
    }

    /// Adds a secondary label (ignored when `span` is `None`).
    pub fn also(mut self, span: Option<Span>, text: impl Into<String>) -> Self {
        if let Some(span) = span {
            self.secondary.push(Label {
                span,
                text: text.into(),
            });
        }
        self
    }

    /// Sets the help line.
    pub fn help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    /// A note with a message and nothing else.
    pub fn note(message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Note,
            ..Diagnostic::error(message)
        }
    }

    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// Whether this is a warning.
    pub fn is_warning(&self) -> bool {
        self.severity == Severity::Warning
    }

    fn position(&self) -> usize {
        self.primary.as_ref().map_or(0, |l| l.span.start)
    }
}

/// The text a front end read, named for messages.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct SourceFile {
    /// The file's name as shown in messages (usually the path as given).
    pub name: String,
    /// The file's contents.
    pub text: String,
}

/// All diagnostics of one front-end run, with the source they point into.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Diagnostics {
    /// The source text the spans refer to.
    pub source: SourceFile,
    /// The diagnostics, in source order (errors and warnings mixed).
    pub items: Vec<Diagnostic>,
}

/// How to render diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Use ANSI colours.
    pub color: bool,
    /// Line width used for wrapping.
    pub width: usize,
}

impl Default for RenderOptions {
    /// No colour, 100 columns: the form the snapshot tests use.
    fn default() -> Self {
        RenderOptions {
            color: false,
            width: 100,
        }
    }
}

impl Diagnostics {
    /// Diagnostics about `source`, initially none.
    pub fn new(source: SourceFile) -> Self {
        Diagnostics {
            source,
            items: Vec::new(),
        }
    }

    /// Appends diagnostics and keeps the list in source order (stable for equal positions).
    pub fn extend(&mut self, items: impl IntoIterator<Item = Diagnostic>) {
        self.items.extend(items);
        self.items.sort_by_key(Diagnostic::position);
    }

    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(Diagnostic::is_error)
    }

    /// Number of errors.
    pub fn error_count(&self) -> usize {
        self.items.iter().filter(|d| d.is_error()).count()
    }

    /// Number of warnings.
    pub fn warning_count(&self) -> usize {
        self.items.iter().filter(|d| d.is_warning()).count()
    }

    /// Turns every warning into an error (strict loading), adding to its help that
    /// strict mode made it one. Notes stay notes.
    pub fn make_warnings_errors(&mut self) {
        for item in self.items.iter_mut().filter(|d| d.is_warning()) {
            item.severity = Severity::Error;
            let strict = "rejected because loading is strict (`--strict`)";
            item.help = Some(match item.help.take() {
                Some(help) => format!("{help}; {strict}"),
                None => strict.to_string(),
            });
        }
    }

    /// Renders every diagnostic like rustc does, followed by a one-line summary when
    /// there are errors.
    pub fn render(&self, options: RenderOptions) -> String {
        let theme = if options.color {
            miette::GraphicalTheme::unicode()
        } else {
            miette::GraphicalTheme::unicode_nocolor()
        };
        let handler = miette::GraphicalReportHandler::new_themed(theme)
            .with_width(options.width)
            .with_links(false)
            .without_syntax_highlighting();
        let source = miette::NamedSource::new(&self.source.name, self.source.text.clone());
        let mut out = String::new();
        for item in &self.items {
            let report = Report {
                item,
                source: &source,
            };
            // Writing into a String cannot fail; a failing handler leaves the message bare.
            if handler.render_report(&mut out, &report).is_err() {
                out.push_str(&item.message);
                out.push('\n');
            }
            out.push('\n');
        }
        let errors = self.error_count();
        if errors > 0 {
            let warnings = self.warning_count();
            let plural =
                |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
            out.push_str(&format!(
                "`{}` is not a valid robot: {}",
                self.source.name,
                plural(errors, "error")
            ));
            if warnings > 0 {
                out.push_str(&format!(", {}", plural(warnings, "warning")));
            }
            out.push('\n');
        }
        out
    }
}

impl fmt::Display for Diagnostics {
    /// The uncoloured rendering at the default width.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.render(RenderOptions::default()))
    }
}

impl std::error::Error for Diagnostics {}

/// One diagnostic seen through miette's protocol.
struct Report<'a> {
    item: &'a Diagnostic,
    source: &'a miette::NamedSource<String>,
}

impl fmt::Debug for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.item, f)
    }
}

impl fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.item.message)
    }
}

impl std::error::Error for Report<'_> {}

impl miette::Diagnostic for Report<'_> {
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.item.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
            Severity::Note => miette::Severity::Advice,
        })
    }

    fn help<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.item
            .help
            .as_ref()
            .map(|h| Box::new(h.as_str()) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        if self.item.primary.is_some() || !self.item.secondary.is_empty() {
            Some(self.source)
        } else {
            None
        }
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let len = self.source.inner().len();
        let clamp = |s: &Span| {
            let start = s.start.min(len);
            let end = s.end.clamp(start, len);
            (start, end - start)
        };
        let primary = self.item.primary.iter().map(move |l| {
            miette::LabeledSpan::new_primary_with_span(Some(l.text.clone()), clamp(&l.span))
        });
        let secondary =
            self.item.secondary.iter().map(move |l| {
                miette::LabeledSpan::new_with_span(Some(l.text.clone()), clamp(&l.span))
            });
        let labels: Vec<_> = primary.chain(secondary).collect();
        if labels.is_empty() {
            None
        } else {
            Some(Box::new(labels.into_iter()))
        }
    }
}

/// The closest candidate to `word`, if one is close enough to be a plausible typo.
pub fn did_you_mean<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(&word.to_lowercase(), &c.to_lowercase()), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Levenshtein distance in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != *cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("mas", "mass"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(did_you_mean("mas", ["mass", "com", "name"]), Some("mass"));
        assert_eq!(did_you_mean("zzz", ["mass", "com"]), None);
    }

    #[test]
    fn renders_file_line_column_and_help() {
        let mut diags = Diagnostics::new(SourceFile {
            name: "r.toml".into(),
            text: "a = 1\nmas = 2\n".into(),
        });
        diags.extend([Diagnostic::error("unknown field `mas`")
            .at(Some(6..9), "not a field")
            .help("did you mean `mass`?")]);
        let text = diags.render(RenderOptions::default());
        assert!(text.contains("r.toml:2:1"), "{text}");
        assert!(text.contains("unknown field `mas`"), "{text}");
        assert!(text.contains("help: did you mean `mass`?"), "{text}");
        assert!(text.contains("1 error"), "{text}");
    }
}
