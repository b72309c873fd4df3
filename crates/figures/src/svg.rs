//! A minimal SVG string builder for the hand-drawn figures (the linkage drawing and the
//! fallback when a chart cannot be drawn). No fonts are needed: text is left to the viewer.

use std::fmt::Write as _;

/// Attribute list: `(name, value)`; values are escaped on output.
pub(crate) type Attrs<'a> = &'a [(&'a str, &'a str)];

/// An SVG document being written, in pixel coordinates with y down.
pub(crate) struct SvgDoc {
    out: String,
    depth: usize,
}

impl SvgDoc {
    /// A document of `width` × `height` pixels whose viewBox is the same rectangle.
    pub(crate) fn new(width: f64, height: f64) -> Self {
        Self::sized(width, height, (&num(width), &num(height)))
    }

    /// A document drawn on `width` × `height` pixels (its viewBox) and printed at the
    /// SVG lengths `size` (`("85mm", "60mm")`), so text keeps its point size in print.
    pub(crate) fn sized(width: f64, height: f64, (size_w, size_h): (&str, &str)) -> Self {
        let mut out = String::new();
        let (w, h) = (num(width), num(height));
        let (sw, sh) = (escape(size_w), escape(size_h));
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{sw}" height="{sh}" viewBox="0 0 {w} {h}" font-family="DejaVu Sans, Helvetica, Arial, sans-serif">"#
        );
        let _ = writeln!(
            out,
            r#"<rect x="0" y="0" width="{w}" height="{h}" fill="white"/>"#
        );
        Self { out, depth: 0 }
    }

    /// Opens a `<g>` group; close it with [`SvgDoc::close_group`].
    pub(crate) fn open_group(&mut self, attrs: Attrs) {
        self.out.push_str("<g");
        push_attrs(&mut self.out, attrs);
        self.out.push_str(">\n");
        self.depth += 1;
    }

    /// Closes the innermost open group (a no-op when none is open).
    pub(crate) fn close_group(&mut self) {
        if self.depth > 0 {
            self.depth -= 1;
            self.out.push_str("</g>\n");
        }
    }

    /// A straight line.
    pub(crate) fn line(&mut self, (x1, y1): (f64, f64), (x2, y2): (f64, f64), attrs: Attrs) {
        let _ = write!(
            self.out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}""#,
            num(x1),
            num(y1),
            num(x2),
            num(y2)
        );
        push_attrs(&mut self.out, attrs);
        self.out.push_str("/>\n");
    }

    /// A circle.
    pub(crate) fn circle(&mut self, (cx, cy): (f64, f64), r: f64, attrs: Attrs) {
        let _ = write!(
            self.out,
            r#"<circle cx="{}" cy="{}" r="{}""#,
            num(cx),
            num(cy),
            num(r)
        );
        push_attrs(&mut self.out, attrs);
        self.out.push_str("/>\n");
    }

    /// An axis-aligned rectangle.
    pub(crate) fn rect(&mut self, (x, y): (f64, f64), (w, h): (f64, f64), attrs: Attrs) {
        let _ = write!(
            self.out,
            r#"<rect x="{}" y="{}" width="{}" height="{}""#,
            num(x),
            num(y),
            num(w.max(0.0)),
            num(h.max(0.0))
        );
        push_attrs(&mut self.out, attrs);
        self.out.push_str("/>\n");
    }

    /// A polyline through `points` (`"x,y x,y"`).
    pub(crate) fn polyline(&mut self, points: &[(f64, f64)], attrs: Attrs) {
        self.out.push_str("<polyline points=\"");
        self.out.push_str(&points_text(points));
        self.out.push('"');
        push_attrs(&mut self.out, attrs);
        self.out.push_str("/>\n");
    }

    /// A closed polygon (`points` as `"x,y x,y"`).
    pub(crate) fn polygon(&mut self, points: &str, attrs: Attrs) {
        let _ = write!(self.out, r#"<polygon points="{}""#, escape(points));
        push_attrs(&mut self.out, attrs);
        self.out.push_str("/>\n");
    }

    /// A path with data `d`.
    pub(crate) fn path(&mut self, d: &str, attrs: Attrs) {
        let _ = write!(self.out, r#"<path d="{}""#, escape(d));
        push_attrs(&mut self.out, attrs);
        self.out.push_str("/>\n");
    }

    /// Markup written as it is (only for constant snippets such as `<defs>`).
    pub(crate) fn raw(&mut self, markup: &str) {
        self.out.push_str(markup);
        self.out.push('\n');
    }

    /// A text element made of runs, each upright or italic (`(text, italic)`).
    pub(crate) fn text_runs(&mut self, (x, y): (f64, f64), runs: &[(&str, bool)], attrs: Attrs) {
        let _ = write!(self.out, r#"<text x="{}" y="{}""#, num(x), num(y));
        push_attrs(&mut self.out, attrs);
        self.out.push('>');
        for (text, italic) in runs {
            if *italic {
                // A leading space inside a tspan is dropped by some renderers (librsvg).
                let body = text.trim_start();
                if body.len() < text.len() {
                    self.out.push(' ');
                }
                let _ = write!(
                    self.out,
                    r#"<tspan font-style="italic">{}</tspan>"#,
                    escape(body)
                );
            } else {
                self.out.push_str(&escape(text));
            }
        }
        self.out.push_str("</text>\n");
    }

    /// A text element at `(x, y)`.
    pub(crate) fn text(&mut self, (x, y): (f64, f64), content: &str, attrs: Attrs) {
        let _ = write!(self.out, r#"<text x="{}" y="{}""#, num(x), num(y));
        push_attrs(&mut self.out, attrs);
        let _ = writeln!(self.out, ">{}</text>", escape(content));
    }

    /// Closes open groups and the document.
    pub(crate) fn finish(mut self) -> String {
        while self.depth > 0 {
            self.close_group();
        }
        self.out.push_str("</svg>\n");
        self.out
    }
}

fn push_attrs(out: &mut String, attrs: Attrs) {
    for (name, value) in attrs {
        let _ = write!(out, r#" {name}="{}""#, escape(value));
    }
}

/// `points` as an SVG points list.
pub(crate) fn points_text(points: &[(f64, f64)]) -> String {
    points
        .iter()
        .map(|(x, y)| format!("{},{}", num(*x), num(*y)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Magnitudes beyond this are treated as absent: ranges built from them overflow `f64`.
const DRAWABLE_LIMIT: f64 = 1e300;

/// Whether `v` can be placed on an axis (finite and not near `f64::MAX`).
pub(crate) fn drawable(v: f64) -> bool {
    v.is_finite() && v.abs() <= DRAWABLE_LIMIT
}

/// `s` without control characters, which XML cannot hold (for names taken from input files
/// before they are measured or compared).
pub(crate) fn plain(s: &str) -> String {
    s.chars().filter(|c| !c.is_control()).collect()
}

/// `s` with the XML special characters escaped.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Control characters are not allowed in XML 1.0.
            c if c.is_control() && c != '\n' && c != '\t' => {}
            c => out.push(c),
        }
    }
    out
}

/// A coordinate with at most two decimals and no trailing zeros (`0` for non-finite input).
pub(crate) fn num(v: f64) -> String {
    if !v.is_finite() {
        return "0".to_owned();
    }
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// A data value for a `data-*` attribute: six significant digits, no trailing zeros, no
/// exponent for magnitudes from 1e-6 to 1e15 (`0` for non-finite input, which is never
/// drawn).
pub(crate) fn value(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return "0".to_owned();
    }
    let decimals = (5 - v.abs().log10().floor() as i32).clamp(0, 11) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if s == "-0" {
        "0".to_owned()
    } else {
        s.to_owned()
    }
}

/// A small SVG that says why a figure could not be drawn, so a writer still has a file.
pub(crate) fn message_svg(title: &str, message: &str) -> String {
    let mut doc = SvgDoc::new(640.0, 120.0);
    doc.text(
        (320.0, 40.0),
        title,
        &[("text-anchor", "middle"), ("font-size", "18")],
    );
    doc.text(
        (320.0, 80.0),
        message,
        &[
            ("text-anchor", "middle"),
            ("font-size", "14"),
            ("fill", "#555"),
        ],
    );
    doc.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_values_keep_six_significant_digits() {
        assert_eq!(value(5.801234567), "5.80123");
        assert_eq!(value(-1234.5678), "-1234.57");
        assert_eq!(value(0.000123456789), "0.000123457");
        assert_eq!(value(2.5), "2.5");
        assert_eq!(value(1.5e9), "1500000000");
        assert_eq!(value(f64::NAN), "0");
        assert_eq!(value(-0.0), "0");
        assert_eq!(value(-1e-300), "0");
    }

    #[test]
    fn escapes_markup_and_drops_control_characters() {
        assert_eq!(escape("a<b & \"c\"\u{1}"), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn huge_values_are_not_drawable() {
        assert!(drawable(-1e12) && !drawable(f64::MAX) && !drawable(f64::NAN));
    }

    #[test]
    fn numbers_are_short_and_finite() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.256), "1.26");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(f64::NAN), "0");
    }

    #[test]
    fn document_is_well_formed_xml() {
        let mut doc = SvgDoc::new(10.0, 10.0);
        doc.open_group(&[("class", "a&b")]);
        doc.circle((1.0, 1.0), 1.0, &[]);
        doc.text((2.0, 2.0), "<x>", &[]);
        let s = doc.finish(); // closes the group itself
        let xml = roxmltree::Document::parse(&s).unwrap();
        assert_eq!(xml.descendants().filter(|n| n.has_tag_name("g")).count(), 1);
        let text = xml.descendants().find(|n| n.has_tag_name("text")).unwrap();
        assert_eq!(text.text(), Some("<x>"));
    }

    #[test]
    fn italic_runs_keep_their_space_outside_the_tspan() {
        let mut doc = SvgDoc::new(10.0, 10.0);
        doc.text_runs((0.0, 0.0), &[("1", false), (" Aus bus", true)], &[]);
        assert!(
            doc.finish()
                .contains(r#">1 <tspan font-style="italic">Aus bus</tspan>"#)
        );
    }

    #[test]
    fn message_svg_parses() {
        let s = message_svg("t", "no data");
        assert!(roxmltree::Document::parse(&s).is_ok());
    }
}
