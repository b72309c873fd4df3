//! What every figure shares: the figure size and font ([`FigureStyle`]), the colour-blind-safe
//! palette with its dash patterns, and the wording of axis labels and titles from each
//! quantity's meaning and unit.

use linkage_core::mechanism::Quantity;

/// The Okabe-Ito palette (Okabe & Ito 2008, "Color Universal Design"; Wong 2011, Nature
/// Methods 8:441) without black, ordered for lines on white: the darkest and most distinct
/// first, the yellow (weak on white) last.
pub(crate) const SERIES_COLOURS: &[&str] = &[
    "#0072B2", // blue
    "#D55E00", // vermillion
    "#009E73", // bluish green
    "#CC79A7", // reddish purple
    "#E69F00", // orange
    "#56B4E9", // sky blue
    "#F0E442", // yellow
];
/// Fixed (grounded) links: black and greys, which the palette leaves free.
pub(crate) const FIXED_COLOURS: &[&str] = &["#000000", "#555555", "#999999"];
/// Dash patterns (SVG `stroke-dasharray`, `None` solid), distinct from one another also in
/// greyscale print; every series of a figure takes the next one.
pub(crate) const DASHES: &[Option<&str>] = &[
    None,
    Some("9 3"),
    Some("2 2.5"),
    Some("9 3 2 3"),
    Some("5 5"),
    Some("14 3 3 3 3 3"),
    Some("1 4"),
    Some("14 4"),
    Some("6 2 1 2 1 2"),
    Some("3 6"),
    Some("18 3 6 3"),
    Some("4 2"),
];
/// Marker shapes of the survey's series, in order.
pub(crate) const MARKERS: &[Marker] = &[
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
    Marker::Cross,
    Marker::Plus,
    Marker::TriangleDown,
];

/// A point marker shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    Circle,
    Square,
    Triangle,
    TriangleDown,
    Diamond,
    Cross,
    Plus,
}

impl Marker {
    /// Its name, written into the SVG as `data-marker`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Marker::Circle => "circle",
            Marker::Square => "square",
            Marker::Triangle => "triangle",
            Marker::TriangleDown => "triangle-down",
            Marker::Diamond => "diamond",
            Marker::Cross => "cross",
            Marker::Plus => "plus",
        }
    }
}

/// The `i`-th entry of a palette, cycling (never panics on an empty palette).
pub(crate) fn pick<T: Copy>(palette: &[T], i: usize, fallback: T) -> T {
    if palette.is_empty() {
        fallback
    } else {
        palette[i % palette.len()]
    }
}

/// CSS pixels per millimetre (SVG user units are CSS pixels, 96 per inch).
const PX_PER_MM: f64 = 96.0 / 25.4;
/// CSS pixels per typographic point.
const PX_PER_PT: f64 = 96.0 / 72.0;

/// A printed length: as the user wrote it (`"85mm"`, SVG's `width` attribute) and in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Length {
    /// The SVG length (`85mm`, `3.5in`, `720`), a number and a unit SVG understands.
    pub svg: String,
    /// The same in CSS pixels (1/96 in), the figures' drawing unit.
    pub px: f64,
}

/// Parses a figure length: a positive number with `mm`, `cm`, `in`, `pt` or `px`; a bare
/// number is millimetres (journals give column widths in mm: 85 single, 175 double).
///
/// ```
/// # use figures::parse_length;
/// assert_eq!(parse_length("85").unwrap().svg, "85mm");
/// assert!((parse_length("1in").unwrap().px - 96.0).abs() < 1e-9);
/// assert!(parse_length("-3mm").is_err());
/// ```
pub fn parse_length(text: &str) -> Result<Length, String> {
    let t = text.trim();
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number.trim().parse().map_err(|_| {
        format!("`{text}` is not a length: a number with mm, cm, in, pt or px (such as 85mm)")
    })?;
    let unit = unit.trim().to_ascii_lowercase();
    let per = match unit.as_str() {
        "" | "mm" => PX_PER_MM,
        "cm" => PX_PER_MM * 10.0,
        "in" => 96.0,
        "pt" => PX_PER_PT,
        "px" => 1.0,
        other => {
            return Err(format!(
                "`{text}`: unknown unit `{other}` (mm, cm, in, pt, px)"
            ));
        }
    };
    let px = value * per;
    if !(value.is_finite() && value > 0.0 && (24.0..=20_000.0).contains(&px)) {
        return Err(format!(
            "`{text}`: a figure side must be between 24 px (6.4 mm) and 20000 px"
        ));
    }
    let unit = if unit.is_empty() {
        "mm".to_owned()
    } else {
        unit
    };
    let svg = if unit == "px" {
        number.trim().to_owned()
    } else {
        format!("{}{unit}", number.trim())
    };
    Ok(Length { svg, px })
}

/// Size and type of the figures. The default (no width or height) draws each figure at its
/// natural size; a width, a height or both fit it to that size (printed at exactly that size:
/// the SVG's `width` and `height` carry the unit), with text at `font_pt` at that size.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureStyle {
    /// The figure's width, `None` for each figure's natural width.
    pub width: Option<Length>,
    /// The figure's height, `None` for one that follows from the width.
    pub height: Option<Length>,
    /// Body text size in points at the printed size (titles 1.2×, ticks 0.9×, notes 0.85×).
    pub font_pt: f64,
}

/// The default body text size: 9 pt (12 CSS px), above the 6-8 pt most journals ask as a
/// minimum at the printed size.
pub const DEFAULT_FONT_PT: f64 = 9.0;

impl Default for FigureStyle {
    fn default() -> Self {
        Self {
            width: None,
            height: None,
            font_pt: DEFAULT_FONT_PT,
        }
    }
}

impl FigureStyle {
    /// Body text size in pixels.
    pub(crate) fn font_px(&self) -> f64 {
        let pt = if self.font_pt.is_finite() && self.font_pt > 0.0 {
            self.font_pt.clamp(4.0, 48.0)
        } else {
            DEFAULT_FONT_PT
        };
        pt * PX_PER_PT
    }

    /// The width in pixels: the chosen one, else `natural`.
    pub(crate) fn width_px(&self, natural: f64) -> f64 {
        self.width.as_ref().map_or(natural, |w| w.px)
    }

    /// The height in pixels: the chosen one, else `natural`.
    pub(crate) fn height_px(&self, natural: f64) -> f64 {
        self.height.as_ref().map_or(natural, |h| h.px)
    }

    /// The `width` and `height` attributes of a figure drawn `w` × `h` pixels: the chosen
    /// lengths (so the figure prints at that size) or pixels.
    pub(crate) fn size_attrs(&self, w: f64, h: f64) -> (String, String) {
        let num = super::svg::num;
        match (&self.width, &self.height) {
            (Some(width), Some(height)) => (width.svg.clone(), height.svg.clone()),
            (Some(width), None) => {
                let (value, unit) = split_unit(&width.svg);
                (width.svg.clone(), format!("{}{unit}", num(value * h / w)))
            }
            (None, Some(height)) => {
                let (value, unit) = split_unit(&height.svg);
                (format!("{}{unit}", num(value * w / h)), height.svg.clone())
            }
            (None, None) => (num(w), num(h)),
        }
    }
}

fn split_unit(svg: &str) -> (f64, &str) {
    let split = svg
        .find(|c: char| c.is_ascii_alphabetic())
        .unwrap_or(svg.len());
    (svg[..split].parse().unwrap_or(1.0), &svg[split..])
}

/// Approximate advance of `text` in a sans-serif face at `font_px` pixels, as the figures'
/// layout sizes label boxes (DejaVu/Helvetica average 0.55-0.6 em; the wider figure errs on
/// the safe side).
pub fn text_width(text: &str, font_px: f64) -> f64 {
    text.chars()
        .map(|c| match c {
            'i' | 'l' | 'j' | '.' | ',' | '\'' | '|' | ':' | ';' | '!' | ' ' => 0.32,
            'm' | 'w' | 'M' | 'W' | '—' => 0.9,
            c if c.is_ascii_uppercase() => 0.7,
            _ => 0.6,
        })
        .sum::<f64>()
        * font_px
}

/// The unit shown on an axis: `"length"` is the specimen's unit, `"1"`, `"fraction"` and
/// `""` show none, `deg` is `°` and `percent` is `%`.
pub(crate) fn display_unit(unit: &str, specimen_units: &str) -> Option<String> {
    match unit {
        "" | "1" | "fraction" => None,
        "length" if specimen_units.trim().is_empty() => None,
        "length" => Some(specimen_units.trim().to_owned()),
        "deg" => Some("°".to_owned()),
        "percent" => Some("%".to_owned()),
        other => Some(other.to_owned()),
    }
}

/// `name (unit)`, or `name` alone when there is no unit to show.
pub(crate) fn axis_label(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) => format!("{name} ({u})"),
        None => name.to_owned(),
    }
}

/// Lead-ins of meanings that say what role a quantity plays rather than what it is.
const ROLE_LEAD_INS: &[&str] = &["Driver:", "Companion, not the paper's:", "Companion:"];
/// Names from meanings longer than this are cut at a word.
const NAME_CHARS: usize = 48;

/// A quantity's name in the reader's words, from its meaning: the first clause (up to the
/// first `,`, `:`, `;` or parenthesis), without a role lead-in such as `Driver:`, capitalised
/// ("rotation of the lower jaw (driver)" → "Rotation of the lower jaw").
pub(crate) fn quantity_name(q: &Quantity) -> String {
    let mut text = q.meaning.trim();
    for lead in ROLE_LEAD_INS {
        if let Some(rest) = text.strip_prefix(lead) {
            text = rest.trim_start();
        }
    }
    let end = text.find([',', ':', ';', '(']).unwrap_or(text.len());
    let clause = text[..end].trim();
    let clause = if clause.is_empty() {
        q.key.as_ref()
    } else {
        clause
    };
    let clause = greek(clause);
    let short = shorten_words(&clause, NAME_CHARS);
    let mut chars = short.chars();
    match chars.next() {
        Some(first) => first.to_uppercase().chain(chars).collect(),
        None => q.key.to_string(),
    }
}

/// Greek letters written out in meanings (`beta_OP`, `alpha`) as the letters (`βOP`, `α`).
fn greek(text: &str) -> String {
    const LETTERS: &[(&str, &str)] = &[
        ("alpha", "α"),
        ("beta", "β"),
        ("gamma", "γ"),
        ("delta", "δ"),
        ("theta", "θ"),
    ];
    text.split(' ')
        .map(|word| {
            let (head, tail) = word.split_once('_').unwrap_or((word, ""));
            match LETTERS.iter().find(|(name, _)| *name == head) {
                Some((_, letter)) => format!("{letter}{tail}"),
                None => word.to_owned(),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The axis name of a quantity: the source's label for it (`"KT"`, `"BFTotal"`, `"LP
/// shortening"`) when it has one, else its name from the meaning.
pub(crate) fn quantity_axis_name(q: &Quantity) -> String {
    q.paper_label
        .as_deref()
        .map_or_else(|| quantity_name(q), str::to_owned)
}

/// The axis label of a quantity in the reader's words: its axis name and its unit
/// (`"length"` shown as `units`), never its raw key.
///
/// ```
/// # use linkage_core::mechanism::Quantity;
/// # use figures::quantity_axis_label;
/// let q = Quantity::new("lp_shortening_percent", "%", "Driver: LP shortening", Some("LP shortening"));
/// assert_eq!(quantity_axis_label(&q, "mm"), "LP shortening (%)");
/// ```
pub fn quantity_axis_label(q: &Quantity, units: &str) -> String {
    axis_label(
        &quantity_axis_name(q),
        display_unit(&q.unit, units).as_deref(),
    )
}

/// The title of a quantity: its name from the meaning with the source's label after it when
/// that says something else ("Lever plus linkage bite force (BFTotal)").
pub(crate) fn quantity_title(q: &Quantity) -> String {
    let name = quantity_name(q);
    match q.paper_label.as_deref() {
        Some(label) if !name.to_lowercase().contains(&label.to_lowercase()) => {
            format!("{name} ({label})")
        }
        _ => name,
    }
}

/// `text` with its first letter lower-cased, to stand inside a sentence, unless its first
/// word is an acronym (`KT`, `BFTotal` keep theirs): "Finite KT" → "finite KT".
pub fn lower_first(text: &str) -> String {
    let mut c = text.chars();
    match (c.next(), c.next()) {
        (Some(f), Some(s)) if f.is_uppercase() && s.is_uppercase() => text.to_owned(),
        (Some(f), _) => f.to_lowercase().chain(text.chars().skip(1)).collect(),
        _ => String::new(),
    }
}

/// `text` cut to at most `max` characters at a word, with an ellipsis.
pub(crate) fn shorten_words(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        return text.to_owned();
    }
    let cut: String = text.chars().take(max.saturating_sub(1)).collect();
    let at_word = match cut.rfind(' ') {
        Some(i) if i > max / 2 => &cut[..i],
        _ => cut.as_str(),
    };
    format!("{}…", at_word.trim_end())
}

/// Whether a species label reads as a taxon name (a capitalised genus and a lower-case
/// epithet or `sp.`/`cf.`), so that the figures set it in italics and group it as a species;
/// anything else ("none (test linkage)", "(species not given)") is a group of another kind.
pub(crate) fn is_taxon(name: &str) -> bool {
    let mut words = name.split_whitespace();
    let genus_ok = words.next().is_some_and(|g| {
        let mut c = g.chars();
        c.next().is_some_and(|f| f.is_uppercase())
            && g.chars().count() >= 2
            && c.all(|ch| ch.is_lowercase() && ch.is_alphabetic())
    });
    let epithet_ok = words.next().is_some_and(|e| {
        matches!(e, "sp." | "spp." | "cf." | "aff.")
            || (e
                .chars()
                .all(|ch| (ch.is_lowercase() && ch.is_alphabetic()) || ch == '-')
                && e.chars().count() >= 2)
    });
    genus_ok && epithet_ok
}

/// Wraps runs of upright or italic text (`(text, italic)`) into lines of at most `width_px`
/// at `font_px`, each line again as runs (consecutive words of one style joined).
pub(crate) fn wrap_runs(
    runs: &[(&str, bool)],
    width_px: f64,
    font_px: f64,
) -> Vec<Vec<(String, bool)>> {
    let words: Vec<(&str, bool)> = runs
        .iter()
        .flat_map(|(text, italic)| text.split_whitespace().map(move |w| (w, *italic)))
        .collect();
    let mut lines: Vec<Vec<(String, bool)>> = Vec::new();
    let mut line: Vec<(String, bool)> = Vec::new();
    let plain = |l: &[(String, bool)]| l.iter().map(|(t, _)| t.as_str()).collect::<String>();
    for (word, italic) in words {
        let trial = format!("{} {word}", plain(&line));
        if !line.is_empty() && text_width(trial.trim(), font_px) > width_px {
            lines.push(std::mem::take(&mut line));
        }
        match line.last_mut() {
            None => line.push((word.to_owned(), italic)),
            Some((text, it)) if *it == italic => {
                text.push(' ');
                text.push_str(word);
            }
            Some(_) => line.push((format!(" {word}"), italic)),
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Wraps `text` into lines of at most `width_px` at `font_px`.
pub(crate) fn wrap(text: &str, width_px: f64, font_px: f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_owned()
        } else {
            format!("{line} {word}")
        };
        if text_width(&candidate, font_px) > width_px && !line.is_empty() {
            lines.push(std::mem::replace(&mut line, word.to_owned()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_follow_the_specimen() {
        assert_eq!(display_unit("length", "mm").as_deref(), Some("mm"));
        assert_eq!(display_unit("length", " "), None);
        assert_eq!(display_unit("1", "mm"), None);
        assert_eq!(display_unit("fraction", "mm"), None);
        assert_eq!(display_unit("deg", "mm").as_deref(), Some("°"));
        assert_eq!(display_unit("percent", "mm").as_deref(), Some("%"));
        assert_eq!(axis_label("Gape", Some("mm")), "Gape (mm)");
        assert_eq!(axis_label("KT", None), "KT");
    }

    #[test]
    fn palettes_cycle() {
        assert_eq!(
            pick(SERIES_COLOURS, SERIES_COLOURS.len(), "x"),
            SERIES_COLOURS[0]
        );
        assert_eq!(pick::<&str>(&[], 3, "x"), "x");
    }

    #[test]
    fn patterns_and_colours_are_all_distinct() {
        let mut dashes = DASHES.to_vec();
        dashes.dedup();
        assert_eq!(dashes.len(), DASHES.len());
        let mut all: Vec<&str> = SERIES_COLOURS
            .iter()
            .chain(FIXED_COLOURS)
            .copied()
            .collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), SERIES_COLOURS.len() + FIXED_COLOURS.len());
    }

    #[test]
    fn names_come_from_meanings() {
        let q = |key, unit, meaning, label| Quantity::new(key, unit, meaning, label);
        assert_eq!(
            quantity_name(&q("a", "deg", "rotation of the lower jaw (driver)", None)),
            "Rotation of the lower jaw"
        );
        assert_eq!(
            quantity_name(&q(
                "b",
                "N",
                "Companion: LE's bite force at 7 by virtual work (LE pulling M toward 12)",
                None
            )),
            "LE's bite force at 7 by virtual work"
        );
        let bf = q(
            "bite_force_total",
            "N",
            "Lever plus linkage bite force",
            Some("BFTotal"),
        );
        assert_eq!(quantity_axis_name(&bf), "BFTotal");
        assert_eq!(
            quantity_title(&bf),
            "Lever plus linkage bite force (BFTotal)"
        );
        let kt = q("kt", "1", "KT of the maxilla", Some("KT"));
        assert_eq!(quantity_title(&kt), "KT of the maxilla");
        assert_eq!(
            quantity_name(&q(
                "b",
                "deg",
                "OP-outlever angle beta_OP used by the forces",
                None
            )),
            "OP-outlever angle βOP used by the forces"
        );
        let long: &'static str = "word word word word word word word word word word word word";
        assert!(quantity_name(&q("c", "1", long, None)).ends_with('…'));
    }

    #[test]
    fn lengths_parse_with_units() {
        assert_eq!(parse_length("85mm").unwrap().svg, "85mm");
        assert!((parse_length("8.5cm").unwrap().px - 321.26).abs() < 0.01);
        assert_eq!(parse_length("720px").unwrap().svg, "720");
        assert!(parse_length("abc").is_err() && parse_length("3 furlongs").is_err());
        assert!(parse_length("0").is_err() && parse_length("1px").is_err());
        let s = FigureStyle {
            width: Some(parse_length("80mm").unwrap()),
            ..FigureStyle::default()
        };
        assert_eq!(s.size_attrs(400.0, 200.0), ("80mm".into(), "40mm".into()));
        assert_eq!(FigureStyle::default().size_attrs(400.0, 200.0).0, "400");
        assert!((FigureStyle::default().font_px() - 12.0).abs() < 1e-9);
    }

    #[test]
    fn first_letters_lower_unless_acronyms() {
        assert_eq!(lower_first("Finite KT"), "finite KT");
        assert_eq!(lower_first("KT PB3/LP"), "KT PB3/LP");
        assert_eq!(lower_first("BFTotal (N)"), "BFTotal (N)");
        assert_eq!(lower_first(""), "");
    }

    #[test]
    fn taxa_are_told_from_other_groups() {
        assert!(is_taxon("Sciaenops ocellatus") && is_taxon("Cichla sp. A"));
        assert!(!is_taxon("none (test linkage)") && !is_taxon("(species not given)"));
        assert!(!is_taxon("Sciaenops") && !is_taxon("SET 2"));
    }

    #[test]
    fn runs_wrap_and_keep_their_style() {
        let lines = wrap_runs(
            &[
                ("Aus bus:", true),
                ("specimen 2, set a-long-set-name", false),
            ],
            120.0,
            12.0,
        );
        assert!(lines.len() >= 2, "{lines:?}");
        assert_eq!(lines[0][0], ("Aus bus:".to_owned(), true));
        assert!(lines.iter().flatten().all(|(t, _)| !t.trim().is_empty()));
    }

    #[test]
    fn text_wraps_to_the_width() {
        let lines = wrap("one two three four five six", 60.0, 12.0);
        assert!(lines.len() > 1);
        assert!(
            lines
                .iter()
                .all(|l| text_width(l, 12.0) <= 60.0 || !l.contains(' '))
        );
    }
}
