//! Greedy placement of point labels: each label takes the first spot around its point that
//! overlaps no marker and no label placed before it (landmarks of a jaw sit close together).

/// An axis-aligned box in pixels: `(left, top, right, bottom)`.
pub(crate) type Rect = (f64, f64, f64, f64);

/// Where a label goes: its text position and SVG `text-anchor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Placement {
    pub x: f64,
    pub y: f64,
    pub anchor: &'static str,
}

/// Candidate spots as (dx, dy of the baseline, anchor), nearest and most usual first.
const SPOTS: &[(f64, f64, &str)] = &[
    (6.0, -6.0, "start"),
    (6.0, 14.0, "start"),
    (-6.0, -6.0, "end"),
    (-6.0, 14.0, "end"),
    (8.0, 4.0, "start"),
    (-8.0, 4.0, "end"),
    (0.0, -10.0, "middle"),
    (0.0, 19.0, "middle"),
    (6.0, -19.0, "start"),
    (6.0, 27.0, "start"),
    (-6.0, -19.0, "end"),
    (-6.0, 27.0, "end"),
    (10.0, -32.0, "start"),
    (10.0, 40.0, "start"),
    (-10.0, -32.0, "end"),
    (-10.0, 40.0, "end"),
];

fn text_box(x: f64, y: f64, anchor: &str, width: f64, height: f64) -> Rect {
    let left = match anchor {
        "end" => x - width,
        "middle" => x - width / 2.0,
        _ => x,
    };
    // The baseline is near the bottom; descenders add a little.
    (left, y - height, left + width, y + height * 0.25)
}

fn overlap(a: Rect, b: Rect) -> f64 {
    let w = a.2.min(b.2) - a.0.max(b.0);
    let h = a.3.min(b.3) - a.1.max(b.1);
    if w > 0.0 && h > 0.0 { w * h } else { 0.0 }
}

fn outside(a: Rect, bounds: Rect) -> f64 {
    let area = (a.2 - a.0) * (a.3 - a.1);
    area - overlap(a, bounds)
}

/// Places a label of `width` × `height` pixels at the point `(px, py)`, avoiding `taken`
/// (which it then joins) and staying inside `bounds` when it can; when every spot collides the
/// least-covered one wins.
pub(crate) fn place(
    (px, py): (f64, f64),
    (width, height): (f64, f64),
    bounds: Rect,
    taken: &mut Vec<Rect>,
) -> Placement {
    let mut best: Option<(f64, Placement, Rect)> = None;
    for &(dx, dy, anchor) in SPOTS {
        let (x, y) = (px + dx, py + dy);
        let b = text_box(x, y, anchor, width, height);
        // Leaving the frame is worse than touching a neighbour.
        let cost = taken.iter().map(|t| overlap(b, *t)).sum::<f64>() + 4.0 * outside(b, bounds);
        if best.as_ref().is_none_or(|(c, _, _)| cost < *c) {
            best = Some((cost, Placement { x, y, anchor }, b));
        }
        if cost <= 0.0 {
            break;
        }
    }
    let (_, placement, b) = best.unwrap_or((
        0.0,
        Placement {
            x: px,
            y: py,
            anchor: "start",
        },
        text_box(px, py, "start", width, height),
    ));
    taken.push(b);
    placement
}

/// The box a label occupies once placed (the tests check it against the viewBox).
#[cfg(test)]
pub(crate) fn placed_box(p: &Placement, (width, height): (f64, f64)) -> Rect {
    text_box(p.x, p.y, p.anchor, width, height)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOUNDS: Rect = (0.0, 0.0, 500.0, 500.0);

    #[test]
    fn free_labels_go_to_the_upper_right() {
        let mut taken = Vec::new();
        let p = place((100.0, 100.0), (40.0, 11.0), BOUNDS, &mut taken);
        assert_eq!((p.x, p.y, p.anchor), (106.0, 94.0, "start"));
        assert_eq!(taken.len(), 1);
    }

    #[test]
    fn crowded_labels_do_not_overlap() {
        let mut taken = Vec::new();
        let size = (60.0, 11.0);
        let placed: Vec<Placement> = (0..4)
            .map(|i| place((100.0 + i as f64 * 3.0, 100.0), size, BOUNDS, &mut taken))
            .collect();
        for (i, a) in placed.iter().enumerate() {
            for b in &placed[i + 1..] {
                assert_eq!(overlap(placed_box(a, size), placed_box(b, size)), 0.0);
            }
        }
    }

    #[test]
    fn labels_stay_inside_the_frame_when_they_can() {
        let mut taken = Vec::new();
        let p = place((495.0, 100.0), (60.0, 11.0), BOUNDS, &mut taken);
        assert_eq!(p.anchor, "end");
    }
}
