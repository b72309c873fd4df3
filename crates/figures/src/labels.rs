//! Placement of point labels: each label takes the nearest spot around its point that
//! overlaps no marker, no label placed before it and no drawn line (landmarks of a jaw sit
//! close together); the caller learns whether a clear spot existed, so it can fall back to
//! shorter labels.

/// An axis-aligned box in pixels: `(left, top, right, bottom)`.
pub(crate) type Rect = (f64, f64, f64, f64);
/// A line segment in pixels.
pub(crate) type Line = ((f64, f64), (f64, f64));

/// Where a label goes: its text position and SVG `text-anchor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placement {
    pub x: f64,
    pub y: f64,
    pub anchor: &'static str,
}

/// What labels must keep clear of.
#[derive(Debug, Default, Clone)]
pub(crate) struct Obstacles {
    /// Markers and labels already placed.
    pub boxes: Vec<Rect>,
    /// Drawn lines (bones, muscles, links).
    pub lines: Vec<Line>,
}

/// Candidate spots as (dx, dy of the baseline, anchor) for a label of height 11 px, nearest
/// and most usual first; further rings come from [`ring`].
const SPOTS: &[(f64, f64, &str)] = &[
    (6.0, -6.0, "start"),
    (6.0, 14.0, "start"),
    (-6.0, -6.0, "end"),
    (-6.0, 14.0, "end"),
    (8.0, 4.0, "start"),
    (-8.0, 4.0, "end"),
    (0.0, -10.0, "middle"),
    (0.0, 19.0, "middle"),
];

/// Spots on a ring of radius `r` around the point, in 16 directions, as centred labels.
fn ring(r: f64, (w, h): (f64, f64)) -> impl Iterator<Item = (f64, f64, &'static str)> {
    (0..16).map(move |i| {
        let a = i as f64 * std::f64::consts::PI / 8.0 + std::f64::consts::PI / 4.0;
        let cx = a.cos() * (r + w / 2.0);
        let cy = -a.sin() * (r + h / 2.0);
        (cx, cy + 0.375 * h, "middle")
    })
}

pub(crate) fn text_box(x: f64, y: f64, anchor: &str, width: f64, height: f64) -> Rect {
    let left = match anchor {
        "end" => x - width,
        "middle" => x - width / 2.0,
        _ => x,
    };
    // The baseline is near the bottom; descenders add a little.
    (left, y - height, left + width, y + height * 0.25)
}

/// The overlap area of two boxes (0 when they only touch).
pub(crate) fn overlap(a: Rect, b: Rect) -> f64 {
    let w = a.2.min(b.2) - a.0.max(b.0);
    let h = a.3.min(b.3) - a.1.max(b.1);
    if w > 0.0 && h > 0.0 { w * h } else { 0.0 }
}

fn outside(a: Rect, bounds: Rect) -> f64 {
    let area = (a.2 - a.0) * (a.3 - a.1);
    area - overlap(a, bounds)
}

/// Whether the segment crosses the inside of the box (Liang-Barsky clipping).
pub(crate) fn crosses(((x0, y0), (x1, y1)): Line, (l, t, r, b): Rect) -> bool {
    let (dx, dy) = (x1 - x0, y1 - y0);
    let mut lo = 0.0_f64;
    let mut hi = 1.0_f64;
    for (p, q) in [(-dx, x0 - l), (dx, r - x0), (-dy, y0 - t), (dy, b - y0)] {
        if p == 0.0 {
            if q <= 0.0 {
                return false;
            }
        } else {
            let u = q / p;
            if p < 0.0 {
                lo = lo.max(u);
            } else {
                hi = hi.min(u);
            }
        }
    }
    lo < hi
}

/// Cost of a label box: overlaps, crossed lines (heavily) and what leaves the frame.
pub(crate) fn cost(b: Rect, bounds: Rect, obstacles: &Obstacles) -> f64 {
    // A hair of slack so a line grazing a corner does not count.
    let inner = (b.0 + 0.5, b.1 + 0.5, b.2 - 0.5, b.3 - 0.5);
    let boxes: f64 = obstacles.boxes.iter().map(|t| overlap(b, *t)).sum();
    let lines = obstacles
        .lines
        .iter()
        .filter(|l| crosses(**l, inner))
        .count() as f64;
    boxes + 400.0 * lines + 4.0 * outside(b, bounds)
}

/// Places a label of `width` × `height` pixels at the point `(px, py)`, keeping clear of
/// `obstacles` and inside `bounds` when it can; returns the placement, its box and whether
/// it is clear (cost 0). When every spot collides the least-covered one wins.
pub(crate) fn place(
    (px, py): (f64, f64),
    (width, height): (f64, f64),
    bounds: Rect,
    obstacles: &Obstacles,
) -> (Placement, Rect, bool) {
    let scale = height / 11.0;
    let near = SPOTS.iter().map(|&(dx, dy, a)| (dx * scale, dy * scale, a));
    let far = [4.0, 9.0, 15.0, 22.0]
        .into_iter()
        .flat_map(|r| ring(r * scale, (width, height)));
    let mut best: Option<(f64, Placement, Rect)> = None;
    for (dx, dy, anchor) in near.chain(far) {
        let (x, y) = (px + dx, py + dy);
        let b = text_box(x, y, anchor, width, height);
        let c = cost(b, bounds, obstacles);
        if best.as_ref().is_none_or(|(bc, _, _)| c < *bc) {
            best = Some((c, Placement { x, y, anchor }, b));
        }
        if c <= 0.0 {
            break;
        }
    }
    let (c, placement, b) = best.unwrap_or((
        f64::INFINITY,
        Placement {
            x: px,
            y: py,
            anchor: "start",
        },
        text_box(px, py, "start", width, height),
    ));
    (placement, b, c <= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUNDS: Rect = (0.0, 0.0, 500.0, 500.0);

    #[test]
    fn free_labels_go_to_the_upper_right() {
        let (p, _, clear) = place((100.0, 100.0), (40.0, 11.0), BOUNDS, &Obstacles::default());
        assert_eq!((p.x, p.y, p.anchor), (106.0, 94.0, "start"));
        assert!(clear);
    }

    #[test]
    fn crowded_labels_do_not_overlap() {
        let mut obstacles = Obstacles::default();
        let size = (60.0, 11.0);
        let mut boxes = Vec::new();
        for i in 0..6 {
            let (_, b, clear) = place((100.0 + i as f64 * 3.0, 100.0), size, BOUNDS, &obstacles);
            assert!(clear, "label {i}");
            obstacles.boxes.push(b);
            boxes.push(b);
        }
        for (i, a) in boxes.iter().enumerate() {
            for b in &boxes[i + 1..] {
                assert_eq!(overlap(*a, *b), 0.0);
            }
        }
    }

    #[test]
    fn labels_keep_off_lines() {
        // A line through the usual upper-right spot pushes the label elsewhere.
        let obstacles = Obstacles {
            boxes: Vec::new(),
            lines: vec![((100.0, 100.0), (200.0, 50.0))],
        };
        let (_, b, clear) = place((100.0, 100.0), (40.0, 11.0), BOUNDS, &obstacles);
        assert!(clear && !crosses(obstacles.lines[0], b));
        assert!(crosses(((0.0, 0.0), (10.0, 10.0)), (2.0, 2.0, 4.0, 4.0)));
        assert!(!crosses(((0.0, 0.0), (10.0, 0.0)), (2.0, 2.0, 4.0, 4.0)));
    }

    #[test]
    fn labels_stay_inside_the_frame_when_they_can() {
        let (p, _, _) = place((495.0, 100.0), (60.0, 11.0), BOUNDS, &Obstacles::default());
        assert_eq!(p.anchor, "end");
    }
}
