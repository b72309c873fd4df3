//! Helpers for the figures' structural tests: parse an SVG and look at its elements.

use roxmltree::{Document, Node};

/// Parses `svg`, failing the test with the parser's message when it is not XML.
pub(crate) fn parse(svg: &str) -> Document<'_> {
    Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}\n{svg}"))
}

/// Elements named `tag` for which `keep` holds.
pub(crate) fn elements<'a, 'i>(
    doc: &'a Document<'i>,
    tag: &str,
    keep: impl Fn(&Node<'a, 'i>) -> bool,
) -> Vec<Node<'a, 'i>> {
    doc.descendants()
        .filter(|n| n.has_tag_name(tag) && keep(n))
        .collect()
}

/// The text content of every `<text>` element (its `<tspan>` runs joined), trimmed.
pub(crate) fn texts(doc: &Document) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| {
            n.descendants()
                .filter(|d| d.is_text())
                .filter_map(|d| d.text())
                .collect::<String>()
                .trim()
                .to_owned()
        })
        .collect()
}

/// A numeric attribute (panics in the test when absent or not a number).
pub(crate) fn attr(n: &Node, name: &str) -> f64 {
    n.attribute(name)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{name} missing on {n:?}"))
}

/// `(x, y, width, height)` of the root's viewBox.
pub(crate) fn view_box(doc: &Document) -> (f64, f64, f64, f64) {
    let v: Vec<f64> = doc
        .root_element()
        .attribute("viewBox")
        .expect("viewBox")
        .split_whitespace()
        .map(|s| s.parse().expect("viewBox number"))
        .collect();
    (v[0], v[1], v[2], v[3])
}

/// Points of a `<polyline>` or `<polygon>`.
pub(crate) fn points(n: &Node) -> Vec<(f64, f64)> {
    n.attribute("points")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}

/// The boxes of the point labels (`<text data-name>`), sized as the layout sizes them: the
/// font size of the enclosing group and the same width estimate.
pub(crate) fn label_boxes(doc: &Document) -> Vec<super::labels::Rect> {
    elements(doc, "text", |n| n.attribute("data-name").is_some())
        .iter()
        .map(|n| {
            let font: f64 = n
                .ancestors()
                .find_map(|a| a.attribute("font-size"))
                .and_then(|v| v.parse().ok())
                .expect("font-size");
            let text = n.text().unwrap_or("");
            let anchor = match n.attribute("text-anchor") {
                Some("end") => "end",
                Some("middle") => "middle",
                _ => "start",
            };
            super::labels::text_box(
                attr(n, "x"),
                attr(n, "y"),
                anchor,
                super::style::text_width(text, font),
                font,
            )
        })
        .collect()
}

/// Every `<text>` with its text and box, sized as the layout sizes text: the font size of
/// the element or its nearest ancestor (SVG's 16 px when none), [`super::style::text_width`]
/// for the width, the anchor; a `rotate(-90 …)` text stands on its end.
pub(crate) fn text_boxes(doc: &Document) -> Vec<(String, super::labels::Rect)> {
    elements(doc, "text", |n| n.attribute("x").is_some())
        .iter()
        .map(|n| {
            let font: f64 = n
                .ancestors()
                .find_map(|a| a.attribute("font-size"))
                .and_then(|v| v.parse().ok())
                .unwrap_or(16.0);
            let text: String = n
                .descendants()
                .filter(|d| d.is_text())
                .filter_map(|d| d.text())
                .collect();
            let anchor = n.attribute("text-anchor").unwrap_or("start");
            let w = super::style::text_width(&text, font);
            let (dx, dy) = translation(n);
            let (x, y) = (attr(n, "x") + dx, attr(n, "y") + dy);
            let b = if n
                .attribute("transform")
                .is_some_and(|t| t.contains("rotate(-90"))
            {
                let (lo, hi) = match anchor {
                    "end" => (y, y + w),
                    "middle" => (y - w / 2.0, y + w / 2.0),
                    _ => (y - w, y),
                };
                (x - font, lo, x + font * 0.25, hi)
            } else {
                super::labels::text_box(x, y, anchor, w, font)
            };
            (text, b)
        })
        .collect()
}

/// The sum of the `translate(x y)` transforms of a node's ancestor groups (the stacked
/// panels of a faceted figure).
pub(crate) fn translation(n: &Node) -> (f64, f64) {
    n.ancestors()
        .skip(1)
        .filter_map(|a| a.attribute("transform"))
        .filter_map(|t| {
            t.strip_prefix("translate(")?
                .strip_suffix(')')
                .map(str::to_owned)
        })
        .map(|t| {
            let v: Vec<f64> = t.split([' ', ',']).filter_map(|x| x.parse().ok()).collect();
            (
                v.first().copied().unwrap_or(0.0),
                v.get(1).copied().unwrap_or(0.0),
            )
        })
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y))
}

/// Texts whose box leaves the canvas (the viewBox), with their boxes.
pub(crate) fn outside_canvas(doc: &Document) -> Vec<(String, super::labels::Rect)> {
    let (x0, y0, w, h) = view_box(doc);
    text_boxes(doc)
        .into_iter()
        .filter(|(_, b)| {
            b.0 < x0 - 0.5 || b.1 < y0 - 0.5 || b.2 > x0 + w + 0.5 || b.3 > y0 + h + 0.5
        })
        .collect()
}
