//! Species labels of the decoupling figures, for 6 to 1,000 species and more: which species
//! are named ([`choose`]: all of a few; of many, the extremes, the largest residuals and the
//! ones asked for) and where each name goes (beside its point at the nearest clear spot, else
//! further off with a leader; a name that finds no clear spot is left out and the figure's
//! note says so). Placement looks only at nearby obstacles ([`Obstacles`]' grid), so a
//! figure of n species costs O(n log n) (the sort of the residuals), not O(n²).

use super::labels::{Line, Obstacles, Placement, Rect, crosses, is_clear, place_clear, text_box};
use super::style::{is_taxon, text_width};
use super::svg::{SvgDoc, num, plain};

/// At most this many species are named without being asked for; a figure of this many
/// species or fewer names them all (when there is room).
pub(crate) const MAX_NAMED: usize = 12;
/// Of many species, this many are tried (extremes first, then by residual) for the
/// [`MAX_NAMED`] names, so that a name with no clear spot gives way to the next.
const CANDIDATES: usize = 3 * MAX_NAMED;

/// Why a species is named.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Why {
    /// Asked for by the caller (`jawlink decouple --label`).
    Asked,
    /// A figure of at most [`MAX_NAMED`] species names every one.
    All,
    /// The smallest or largest value on an axis.
    Extreme,
    /// One of the largest residuals (distances from the figure's reference line).
    Residual,
}

impl Why {
    fn as_str(self) -> &'static str {
        match self {
            Why::Asked => "asked",
            Why::All => "all",
            Why::Extreme => "extreme",
            Why::Residual => "residual",
        }
    }
}

/// The species to name, most wanted first, as (index into `points`, why): the `asked` ones
/// (by name, in the order of the points), then every other species when there are at most
/// [`MAX_NAMED`], else the smallest and largest x and y, then the largest |`residuals`|, up
/// to [`CANDIDATES`] not asked for ([`place_labels`] names at most [`MAX_NAMED`] of them).
/// Non-finite residuals never count.
pub(crate) fn choose(
    points: &[(f64, f64)],
    names: &[&str],
    residuals: &[f64],
    asked: &[String],
) -> Vec<(usize, Why)> {
    let n = points.len();
    let mut taken = vec![false; n];
    let mut out: Vec<(usize, Why)> = Vec::new();
    let asked: std::collections::HashSet<&str> = asked.iter().map(String::as_str).collect();
    for (i, name) in names.iter().enumerate().take(n) {
        if asked.contains(name) {
            taken[i] = true;
            out.push((i, Why::Asked));
        }
    }
    let mut auto = 0;
    let mut take = |i: usize, why: Why, out: &mut Vec<(usize, Why)>| {
        if !taken[i] && auto < CANDIDATES {
            taken[i] = true;
            auto += 1;
            out.push((i, why));
        }
    };
    if n <= MAX_NAMED {
        for i in 0..n {
            take(i, Why::All, &mut out);
        }
        return out;
    }
    let by = |key: fn(&(f64, f64)) -> f64, largest: bool| {
        (0..n).reduce(|a, b| {
            let (va, vb) = (key(&points[a]), key(&points[b]));
            if (largest && vb > va) || (!largest && vb < va) {
                b
            } else {
                a
            }
        })
    };
    for (key, largest) in [
        ((|p: &(f64, f64)| p.0) as fn(&(f64, f64)) -> f64, false),
        (|p: &(f64, f64)| p.0, true),
        (|p: &(f64, f64)| p.1, false),
        (|p: &(f64, f64)| p.1, true),
    ] {
        if let Some(i) = by(key, largest) {
            take(i, Why::Extreme, &mut out);
        }
    }
    let mut order: Vec<usize> = (0..n.min(residuals.len()))
        .filter(|&i| residuals[i].is_finite())
        .collect();
    order.sort_by(|&a, &b| residuals[b].abs().total_cmp(&residuals[a].abs()));
    for i in order {
        take(i, Why::Residual, &mut out);
    }
    out
}

/// A species label: the name, why it is named, its point and where it goes.
pub(crate) struct Label {
    species: String,
    why: Why,
    /// The point (pixels), ringed so that a reader finds it among many.
    point: (f64, f64),
    at: Placement,
    /// A thin line from the point to a name set further off.
    leader: Option<Line>,
}

impl Named {
    /// Why each placed name is named.
    pub fn whys(&self) -> Vec<Why> {
        self.labels.iter().map(|l| l.why).collect()
    }
}

/// What the placement did: the labels placed and the asked-for species that found no clear
/// spot (left unlabelled).
pub(crate) struct Named {
    /// The labels, in the order they were placed.
    pub labels: Vec<Label>,
    /// Asked for but unlabelled (no clear spot), by name.
    pub no_room: Vec<String>,
}

/// Leaders keep at least this angle (20°) from horizontal and vertical.
const LEADER_MIN_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Whether two segments cross (touching ends do not count).
fn segments_cross((p, q): Line, (a, b): Line) -> bool {
    let side = |o: (f64, f64), u: (f64, f64), v: (f64, f64)| {
        (u.0 - o.0) * (v.1 - o.1) - (u.1 - o.1) * (v.0 - o.0)
    };
    let (d1, d2) = (side(a, b, p), side(a, b, q));
    let (d3, d4) = (side(p, q, a), side(p, q, b));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Distances (px, scaled with the font) of the spots further off, reached by a leader.
const LEADER_RINGS: &[f64] = &[30.0, 42.0, 56.0, 72.0, 90.0, 112.0, 140.0];
/// Rings further out still, for names that find no spot nearer (in a cloud of points).
const FAR_RINGS: &[f64] = &[
    30.0, 42.0, 56.0, 72.0, 90.0, 112.0, 140.0, 175.0, 215.0, 260.0, 310.0,
];

/// How far a leader may go: its rings, the number of leading boxes (the markers) it may
/// cross (0: none) and in how many directions it looks.
struct Reach {
    rings: &'static [f64],
    markers: usize,
    /// Directions round the point.
    directions: usize,
}

/// A clear spot further from point `i` at `at` than [`place`] looks, in the directions of `how`, with
/// a leader from the marker's edge (radius `r`) to the box, on the rings of `how`. The
/// leader crosses no marker (unless `how` lets it pass over the markers) or label, keeps off
/// the horizontal and vertical (the point's own bars) and runs along no drawn line; of the
/// spots left the nearest with the fewest crossed lines wins.
fn place_far(
    i: usize,
    at: (f64, f64),
    (w, h): (f64, f64),
    r: f64,
    bounds: Rect,
    obstacles: &Obstacles,
    how: &Reach,
) -> Option<(Placement, Rect, Line)> {
    let scale = h / 11.0;
    let mut best: Option<(f64, Placement, Rect, Line)> = None;
    for (ring_no, ring) in how.rings.iter().enumerate() {
        // A score is at least its ring's number: no further ring can beat the best.
        if best.as_ref().is_some_and(|(s, ..)| *s <= ring_no as f64) {
            break;
        }
        for k in 0..how.directions {
            let a = k as f64 * std::f64::consts::TAU / how.directions as f64
                + std::f64::consts::PI / 4.0;
            let (dx, dy) = (a.cos(), -a.sin());
            let cx = at.0 + dx * (ring * scale + w / 2.0);
            let cy = at.1 + dy * (ring * scale + h / 2.0);
            let (x, y) = (cx, cy + 0.375 * h);
            let b = text_box(x, y, "middle", w, h);
            if !is_clear(b, bounds, obstacles) {
                continue;
            }
            // The leader points at the box's centre and ends on its edge.
            let centre = ((b.0 + b.2) / 2.0, (b.1 + b.3) / 2.0);
            let (gx, gy) = (centre.0 - at.0, centre.1 - at.1);
            let s = ((b.2 - b.0) / 2.0 / gx.abs()).min((b.3 - b.1) / 2.0 / gy.abs());
            let end = (centre.0 - gx * s, centre.1 - gy * s);
            let (ex, ey) = (end.0 - at.0, end.1 - at.1);
            let len = ex.hypot(ey);
            if len <= r + 2.0 {
                continue;
            }
            let off_axis = ey.atan2(ex).abs() % std::f64::consts::FRAC_PI_2;
            if !(LEADER_MIN_ANGLE..=std::f64::consts::FRAC_PI_2 - LEADER_MIN_ANGLE)
                .contains(&off_axis)
            {
                continue;
            }
            let leader = (
                (at.0 + ex / len * (r + 1.0), at.1 + ey / len * (r + 1.0)),
                end,
            );
            // Its own marker (box i) is where it starts.
            let on_box = obstacles.boxes_along(leader, 3.0).any(|(j, o)| {
                j != i
                    && j >= how.markers
                    && crosses(leader, (o.0 + 0.5, o.1 + 0.5, o.2 - 0.5, o.3 - 0.5))
            });
            if on_box
                || obstacles
                    .lines_along(leader, 3.0)
                    .any(|l| runs_along(leader, l))
            {
                continue;
            }
            let crossed = obstacles
                .lines_along(leader, 3.0)
                .filter(|l| segments_cross(leader, *l))
                .count();
            let score = ring_no as f64 + 3.0 * crossed as f64;
            if best.as_ref().is_none_or(|(s, ..)| score < *s) {
                let placement = Placement {
                    x,
                    y,
                    anchor: "middle",
                };
                best = Some((score, placement, b, leader));
            }
        }
    }
    best.map(|(_, p, b, l)| (p, b, l))
}

/// Whether leader `a` runs along line `b`: within 15° of parallel and within 3 px of it.
fn runs_along(a: Line, b: Line) -> bool {
    let dir = |((x0, y0), (x1, y1)): Line| (y1 - y0).atan2(x1 - x0);
    let mut angle = (dir(a) - dir(b)).abs() % std::f64::consts::PI;
    angle = angle.min(std::f64::consts::PI - angle);
    angle < 15f64.to_radians() && segment_distance(a, b) < 3.0
}

/// The shortest distance between two segments.
fn segment_distance(a: Line, b: Line) -> f64 {
    if segments_cross(a, b) {
        return 0.0;
    }
    let to_segment = |p: (f64, f64), ((x0, y0), (x1, y1)): Line| {
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((p.0 - x0) * dx + (p.1 - y0) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p.0 - x0 - t * dx).hypot(p.1 - y0 - t * dy)
    };
    [
        to_segment(a.0, b),
        to_segment(a.1, b),
        to_segment(b.0, a),
        to_segment(b.1, a),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

/// The lines a figure draws, which names keep clear of.
pub(crate) struct Drawn {
    /// Error bars and intervals (a name may cross them, on its halo, where there is no
    /// room elsewhere).
    pub bars: Vec<Line>,
    /// Fitted and reference lines (never crossed).
    pub lines: Vec<Line>,
}

/// Label font relative to the body text.
pub(crate) const LABEL_EM: f64 = 0.9;

/// Places the names of the `chosen` points (`points` are every point's species and pixel
/// position), in order, clear of every marker (radius `r`), the `drawn` lines and each
/// other, naming at most [`MAX_NAMED`] not asked for. A name with no clear spot beside its
/// point gets one further off with a leader (first near, then further, passing over other
/// points), else it is left out; a species asked for may then cross bars (never a marker, a
/// fitted or reference line, a leader or a name) and last any line, else it is listed in
/// [`Named::no_room`].
///
/// When a name not asked for found no spot, the names are placed once more with the ones
/// that failed first (after those asked for), and the try naming more wins.
pub(crate) fn place_labels(
    frame: Rect,
    points: &[(&str, (f64, f64))],
    chosen: &[(usize, Why)],
    r: f64,
    drawn: &Drawn,
    font: f64,
) -> Named {
    let (first, failed) = place_in_order(frame, points, chosen, r, drawn, font);
    if failed.is_empty() {
        return first;
    }
    let asked = chosen.iter().filter(|(_, w)| *w == Why::Asked);
    let rest = chosen.iter().filter(|(_, w)| *w != Why::Asked);
    let again: Vec<(usize, Why)> = asked
        .chain(rest.clone().filter(|c| failed.contains(&c.0)))
        .chain(rest.filter(|c| !failed.contains(&c.0)))
        .copied()
        .collect();
    let (second, _) = place_in_order(frame, points, &again, r, drawn, font);
    if second.labels.len() > first.labels.len() {
        second
    } else {
        first
    }
}

/// [`place_labels`] in the order given; also returns the points not asked for whose names
/// found no spot.
fn place_in_order(
    frame: Rect,
    points: &[(&str, (f64, f64))],
    chosen: &[(usize, Why)],
    r: f64,
    drawn: &Drawn,
    font: f64,
) -> (Named, Vec<usize>) {
    let mut failed = Vec::new();
    let pad = r + 1.5;
    let boxes: Vec<Rect> = points
        .iter()
        .map(|(_, (x, y))| (x - pad, y - pad, x + pad, y + pad))
        .collect();
    // Names keep off every drawn line when they can; in a cloud of bars (hundreds of species)
    // they may lie across bars, on their white halo.
    let mut bare = Obstacles::new(boxes.clone(), Vec::new());
    let mut loose = Obstacles::new(boxes.clone(), drawn.lines.clone());
    let mut strict = Obstacles::new(boxes, [&drawn.lines[..], &drawn.bars[..]].concat());
    let mut named = Named {
        labels: Vec::new(),
        no_room: Vec::new(),
    };
    let mut placed = 0;
    for &(i, why) in chosen {
        let Some(&(species, at)) = points.get(i) else {
            continue;
        };
        let text = plain(species);
        let size = (text_width(&text, font), font);
        let near = Reach {
            rings: LEADER_RINGS,
            markers: 0,
            directions: 16,
        };
        let far = Reach {
            rings: FAR_RINGS,
            markers: points.len(),
            directions: 32,
        };
        if why != Why::Asked && placed >= MAX_NAMED {
            continue;
        }
        // Where nothing is clear, a species asked for may lie across bars (on its halo), then
        // across any line; one of a dozen or fewer (all of which are named) across bars only.
        let tiers = [
            (&strict, &near),
            (&strict, &far),
            (&loose, &near),
            (&loose, &far),
            (&bare, &far),
        ];
        let tiers = match why {
            Why::Asked => &tiers[..],
            Why::All => &tiers[..4],
            _ => &tiers[..2],
        };
        let spot = tiers.iter().find_map(|&(o, how)| {
            if let Some((placement, b)) = place_clear(at, size, frame, o) {
                return Some((placement, b, None));
            }
            place_far(i, at, size, r, frame, o, how).map(|(p, b, l)| (p, b, Some(l)))
        });
        let Some((placement, b, leader)) = spot else {
            if why == Why::Asked {
                named.no_room.push(text);
            } else {
                failed.push(i);
            }
            continue;
        };
        for o in [&mut strict, &mut loose, &mut bare] {
            o.push_box(b);
            if let Some(line) = leader {
                o.push_line(line);
            }
        }
        placed += usize::from(why != Why::Asked);
        named.labels.push(Label {
            species: text,
            why,
            point: at,
            at: placement,
            leader,
        });
    }
    (named, failed)
}

/// The note saying which species are named, or `None` when every one of the `n` is:
/// "Named: 12 of 150 species (the smallest and largest on each axis, the largest
/// {residuals}, those asked for); the others unlabelled." and the asked-for ones that found
/// no room (the first few, then how many more). `whys` are the reasons of the names placed.
pub(crate) fn naming_note(
    whys: &[Why],
    no_room: &[String],
    n: usize,
    asked: bool,
    residuals: &str,
) -> Option<String> {
    let k = whys.len();
    if k == n && no_room.is_empty() {
        return None;
    }
    let mut why: Vec<String> = Vec::new();
    if n > MAX_NAMED {
        why.push("the smallest and largest on each axis".to_owned());
        why.push(format!("the largest {residuals}"));
    }
    if asked {
        why.push("those asked for".to_owned());
    }
    let why = if why.is_empty() || whys.iter().all(|w| *w == Why::All) {
        "as many as have room".to_owned()
    } else {
        format!("{}, where there is room", why.join(", "))
    };
    let mut note = format!("Named: {k} of {n} species ({why}); the others unlabelled.");
    if !no_room.is_empty() {
        const SHOWN: usize = 3;
        let shown: Vec<&str> = no_room.iter().take(SHOWN).map(String::as_str).collect();
        let more = no_room.len().saturating_sub(SHOWN);
        let more = if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        };
        note.push_str(&format!(" No clear spot for {}{more}.", shown.join(", ")));
    }
    Some(note)
}

/// Draws a ring (radius `r`) round every named point, the leaders, then the names (taxa in
/// italics) with a white halo.
pub(crate) fn draw_labels(doc: &mut SvgDoc, labels: &[Label], font: f64, r: f64) {
    doc.open_group(&[
        ("class", "named-points"),
        ("fill", "none"),
        ("stroke", "#111"),
        ("stroke-width", "1.4"),
    ]);
    for l in labels {
        doc.circle(
            l.point,
            r,
            &[("class", "named-point"), ("data-name", &l.species)],
        );
    }
    doc.close_group();
    doc.open_group(&[
        ("class", "leaders"),
        ("stroke", "#888"),
        ("stroke-width", "0.8"),
    ]);
    for l in labels {
        if let Some((from, to)) = l.leader {
            doc.line(from, to, &[("class", "leader"), ("data-name", &l.species)]);
        }
    }
    doc.close_group();
    // A white halo keeps names readable over grid and bars.
    doc.open_group(&[
        ("class", "species-labels"),
        ("font-size", &num(font)),
        ("fill", "#111"),
        ("stroke", "white"),
        ("stroke-width", "3"),
        ("stroke-linejoin", "round"),
        ("paint-order", "stroke"),
    ]);
    for l in labels {
        let mut attrs = vec![
            ("data-name", l.species.as_str()),
            ("text-anchor", l.at.anchor),
            ("class", "species-label"),
            ("data-why", l.why.as_str()),
        ];
        if is_taxon(&l.species) {
            attrs.push(("font-style", "italic"));
        }
        doc.text((l.at.x, l.at.y), &l.species, &attrs);
    }
    doc.close_group();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_cross_only_when_they_do() {
        assert!(runs_along(
            ((0.0, 0.0), (10.0, 1.0)),
            ((0.0, 1.0), (10.0, 1.0))
        ));
        assert!(!runs_along(
            ((0.0, 0.0), (10.0, 10.0)),
            ((0.0, 5.0), (10.0, 5.0))
        ));
        assert!(!runs_along(
            ((0.0, 0.0), (10.0, 0.0)),
            ((0.0, 9.0), (10.0, 9.0))
        ));
        assert!(segments_cross(
            ((0.0, 0.0), (2.0, 2.0)),
            ((0.0, 2.0), (2.0, 0.0))
        ));
        assert!(!segments_cross(
            ((0.0, 0.0), (1.0, 1.0)),
            ((2.0, 0.0), (2.0, 2.0))
        ));
        assert!(!segments_cross(
            ((0.0, 0.0), (1.0, 0.0)),
            ((1.0, 0.0), (1.0, 1.0))
        ));
    }

    #[test]
    fn a_few_species_are_all_named_and_many_by_extremes_and_residuals() {
        let pts: Vec<(f64, f64)> = (0..6).map(|i| (i as f64, 0.0)).collect();
        let names = ["a", "b", "c", "d", "e", "f"];
        let all = choose(&pts, &names, &[0.0; 6], &[]);
        assert_eq!(all.len(), 6);
        assert!(all.iter().all(|(_, w)| *w == Why::All));
        // 100 points on a line, one far off it and one asked for.
        let n = 100;
        let mut pts: Vec<(f64, f64)> = (0..n).map(|i| (i as f64, i as f64 * 0.5)).collect();
        pts[40].1 += 5.0;
        let names: Vec<String> = (0..n).map(|i| format!("s{i}")).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let residuals: Vec<f64> = pts.iter().map(|(x, y)| y - 0.5 * x).collect();
        let chosen = choose(
            &pts,
            &names,
            &residuals,
            &["s7".to_owned(), "nobody".to_owned()],
        );
        assert_eq!(chosen[0], (7, Why::Asked));
        assert!(chosen.contains(&(0, Why::Extreme)) && chosen.contains(&(99, Why::Extreme)));
        assert!(chosen.contains(&(40, Why::Residual)));
        assert_eq!(chosen.len(), 1 + CANDIDATES);
        let mut ids: Vec<usize> = chosen.iter().map(|(i, _)| *i).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), chosen.len(), "each species once");
        // NaN residuals never count; nothing panics on empty input.
        let nan = choose(&pts, &names, &vec![f64::NAN; n], &[]);
        assert!(nan.iter().all(|(_, w)| *w == Why::Extreme));
        assert!(choose(&[], &[], &[], &["x".to_owned()]).is_empty());
    }
}
