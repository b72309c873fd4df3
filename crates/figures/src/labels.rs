//! Placement of point labels: each label takes the nearest spot around its point that
//! overlaps no marker, no label placed before it and no drawn line (landmarks of a jaw sit
//! close together); the caller learns whether a clear spot existed, so it can fall back to
//! shorter labels.

use std::collections::HashMap;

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

/// What labels must keep clear of: markers, labels already placed and drawn lines, kept in
/// a uniform grid of [`CELL`]-pixel cells so that a candidate box looks only at what lies
/// near it. Placing k labels among n obstacles costs O(n + k · near) instead of O(k · n):
/// a decoupling figure of 1,000 species has some 7,000 bars and markers.
#[derive(Debug, Default, Clone)]
pub(crate) struct Obstacles {
    boxes: Vec<Rect>,
    lines: Vec<Line>,
    /// Cell → indices into `boxes`.
    box_cells: HashMap<(i64, i64), Vec<usize>>,
    /// Cell → indices into `lines`.
    line_cells: HashMap<(i64, i64), Vec<usize>>,
    /// Boxes and lines too large (or too far out) for the grid: checked every time.
    wide_boxes: Vec<usize>,
    wide_lines: Vec<usize>,
}

/// Grid cell size in pixels (about two lines of label text).
const CELL: f64 = 24.0;
/// An obstacle covering more cells than this is kept out of the grid.
const MAX_CELLS: i64 = 256;

/// The cells a box covers, or `None` when it covers too many (or is not finite).
fn cells_of((l, t, r, b): Rect) -> Option<(i64, i64, i64, i64)> {
    let c = |v: f64| (v / CELL).floor();
    let (x0, y0, x1, y1) = (c(l.min(r)), c(t.min(b)), c(l.max(r)), c(t.max(b)));
    let fits = [x0, y0, x1, y1].iter().all(|v| v.abs() < 1e9)
        && (x1 - x0 + 1.0) * (y1 - y0 + 1.0) <= MAX_CELLS as f64;
    fits.then_some((x0 as i64, y0 as i64, x1 as i64, y1 as i64))
}

fn line_box(((x0, y0), (x1, y1)): Line) -> Rect {
    (x0.min(x1), y0.min(y1), x0.max(x1), y0.max(y1))
}

fn insert(
    cells: &mut HashMap<(i64, i64), Vec<usize>>,
    wide: &mut Vec<usize>,
    bounds: Rect,
    id: usize,
) {
    match cells_of(bounds) {
        Some((x0, y0, x1, y1)) => {
            for cx in x0..=x1 {
                for cy in y0..=y1 {
                    cells.entry((cx, cy)).or_default().push(id);
                }
            }
        }
        None => wide.push(id),
    }
}

/// Whether any item in the cells `area` covers (or a wide one, or any at all when `area`
/// is as large as the grid) passes `hit`: [`near`] without collecting, sorting and
/// deduplicating, as a clear spot is tested thousands of times a figure (an item in several
/// cells may be tested twice, which changes no answer).
fn any_near(
    cells: &HashMap<(i64, i64), Vec<usize>>,
    wide: &[usize],
    all: usize,
    area: Rect,
    mut hit: impl FnMut(usize) -> bool,
) -> bool {
    match cells_of(area) {
        Some((x0, y0, x1, y1)) => {
            wide.iter().any(|&i| hit(i))
                || (x0..=x1).any(|cx| {
                    (y0..=y1).any(|cy| {
                        cells
                            .get(&(cx, cy))
                            .is_some_and(|ids| ids.iter().any(|&i| hit(i)))
                    })
                })
        }
        None => (0..all).any(hit),
    }
}

/// Indices of the items in the cells `area` covers and the wide ones, each once, in order.
fn near(
    cells: &HashMap<(i64, i64), Vec<usize>>,
    wide: &[usize],
    all: usize,
    area: Rect,
) -> Vec<usize> {
    let mut out: Vec<usize> = match cells_of(area) {
        Some((x0, y0, x1, y1)) => (x0..=x1)
            .flat_map(|cx| (y0..=y1).map(move |cy| (cx, cy)))
            .filter_map(|c| cells.get(&c))
            .flatten()
            .chain(wide)
            .copied()
            .collect(),
        // A query as large as the grid looks at everything.
        None => (0..all).collect(),
    };
    out.sort_unstable();
    out.dedup();
    out
}

/// Indices of the items in the cells within `pad` of the segment, sampled every half cell,
/// and the wide ones, each once, in order.
fn along(
    cells: &HashMap<(i64, i64), Vec<usize>>,
    wide: &[usize],
    all: usize,
    ((x0, y0), (x1, y1)): Line,
    pad: f64,
) -> Vec<usize> {
    let len = (x1 - x0).hypot(y1 - y0);
    if !len.is_finite() || len / CELL > 1e4 {
        return (0..all).collect();
    }
    let steps = (2.0 * len / CELL).ceil().max(1.0) as usize;
    let mut out: Vec<usize> = wide.to_vec();
    let mut seen: Vec<(i64, i64)> = Vec::new();
    for k in 0..=steps {
        let t = k as f64 / steps as f64;
        let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
        // Half a cell each way covers the stretch between samples.
        let grow = pad + CELL / 2.0;
        let Some((cx0, cy0, cx1, cy1)) = cells_of((x - grow, y - grow, x + grow, y + grow)) else {
            return (0..all).collect();
        };
        for cx in cx0..=cx1 {
            for cy in cy0..=cy1 {
                if !seen.contains(&(cx, cy)) {
                    seen.push((cx, cy));
                    out.extend(cells.get(&(cx, cy)).into_iter().flatten());
                }
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

impl Obstacles {
    /// Obstacles from markers (or other boxes) and drawn lines.
    pub(crate) fn new(boxes: Vec<Rect>, lines: Vec<Line>) -> Self {
        let mut o = Obstacles::default();
        for b in boxes {
            o.push_box(b);
        }
        for l in lines {
            o.push_line(l);
        }
        o
    }

    /// Adds a box (a placed label); its index is the number of boxes before it.
    pub(crate) fn push_box(&mut self, b: Rect) {
        let id = self.boxes.len();
        self.boxes.push(b);
        insert(&mut self.box_cells, &mut self.wide_boxes, b, id);
    }

    /// Adds a drawn line (a leader).
    pub(crate) fn push_line(&mut self, l: Line) {
        let id = self.lines.len();
        self.lines.push(l);
        insert(&mut self.line_cells, &mut self.wide_lines, line_box(l), id);
    }

    /// The boxes that may touch `area`, with their indices, in the order they were added.
    pub(crate) fn boxes_near(&self, area: Rect) -> impl Iterator<Item = (usize, Rect)> + '_ {
        near(&self.box_cells, &self.wide_boxes, self.boxes.len(), area)
            .into_iter()
            .map(|i| (i, self.boxes[i]))
    }

    /// The boxes that may touch the segment grown by `pad` pixels, with their indices: the
    /// cells along the segment only, not its whole bounding box (a long diagonal leader).
    pub(crate) fn boxes_along(
        &self,
        segment: Line,
        pad: f64,
    ) -> impl Iterator<Item = (usize, Rect)> + '_ {
        along(
            &self.box_cells,
            &self.wide_boxes,
            self.boxes.len(),
            segment,
            pad,
        )
        .into_iter()
        .map(|i| (i, self.boxes[i]))
    }

    /// The lines that may touch the segment grown by `pad` pixels (see
    /// [`Obstacles::boxes_along`]).
    pub(crate) fn lines_along(&self, segment: Line, pad: f64) -> impl Iterator<Item = Line> + '_ {
        along(
            &self.line_cells,
            &self.wide_lines,
            self.lines.len(),
            segment,
            pad,
        )
        .into_iter()
        .map(|i| self.lines[i])
    }

    /// Whether a box that may touch `area` passes `hit` (see [`Obstacles::boxes_near`]).
    pub(crate) fn any_box_near(&self, area: Rect, hit: impl Fn(Rect) -> bool) -> bool {
        any_near(
            &self.box_cells,
            &self.wide_boxes,
            self.boxes.len(),
            area,
            |i| hit(self.boxes[i]),
        )
    }

    /// Whether a line that may touch `area` passes `hit` (see [`Obstacles::lines_near`]).
    pub(crate) fn any_line_near(&self, area: Rect, hit: impl Fn(Line) -> bool) -> bool {
        any_near(
            &self.line_cells,
            &self.wide_lines,
            self.lines.len(),
            area,
            |i| hit(self.lines[i]),
        )
    }

    /// The lines that may touch `area`, in the order they were added.
    pub(crate) fn lines_near(&self, area: Rect) -> impl Iterator<Item = Line> + '_ {
        near(&self.line_cells, &self.wide_lines, self.lines.len(), area)
            .into_iter()
            .map(|i| self.lines[i])
    }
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
    let boxes: f64 = obstacles.boxes_near(b).map(|(_, t)| overlap(b, t)).sum();
    let lines = obstacles
        .lines_near(b)
        .filter(|l| crosses(*l, inner))
        .count() as f64;
    boxes + 400.0 * lines + 4.0 * outside(b, bounds)
}

/// Whether a label box is clear: no overlap, no crossed line, nothing outside `bounds` (the
/// zero of [`cost`], stopping at the first collision).
pub(crate) fn is_clear(b: Rect, bounds: Rect, obstacles: &Obstacles) -> bool {
    let inner = (b.0 + 0.5, b.1 + 0.5, b.2 - 0.5, b.3 - 0.5);
    outside(b, bounds) <= 0.0
        && !obstacles.any_box_near(b, |t| overlap(b, t) > 0.0)
        && !obstacles.any_line_near(b, |l| crosses(l, inner))
}

/// The nearest clear spot of [`place`] (the same spots in the same order), or `None`.
pub(crate) fn place_clear(
    (px, py): (f64, f64),
    (width, height): (f64, f64),
    bounds: Rect,
    obstacles: &Obstacles,
) -> Option<(Placement, Rect)> {
    spots((width, height)).find_map(|(dx, dy, anchor)| {
        let (x, y) = (px + dx, py + dy);
        let b = text_box(x, y, anchor, width, height);
        is_clear(b, bounds, obstacles).then_some((Placement { x, y, anchor }, b))
    })
}

/// The candidate spots of a label of `width` × `height`, nearest first.
fn spots((width, height): (f64, f64)) -> impl Iterator<Item = (f64, f64, &'static str)> {
    let scale = height / 11.0;
    let near = SPOTS
        .iter()
        .map(move |&(dx, dy, a)| (dx * scale, dy * scale, a));
    let far = [4.0, 9.0, 15.0, 22.0]
        .into_iter()
        .flat_map(move |r| ring(r * scale, (width, height)));
    near.chain(far)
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
    let mut best: Option<(f64, Placement, Rect)> = None;
    for (dx, dy, anchor) in spots((width, height)) {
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
            obstacles.push_box(b);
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
        let line = ((100.0, 100.0), (200.0, 50.0));
        let obstacles = Obstacles::new(Vec::new(), vec![line]);
        let (_, b, clear) = place((100.0, 100.0), (40.0, 11.0), BOUNDS, &obstacles);
        assert!(clear && !crosses(line, b));
        assert!(crosses(((0.0, 0.0), (10.0, 10.0)), (2.0, 2.0, 4.0, 4.0)));
        assert!(!crosses(((0.0, 0.0), (10.0, 0.0)), (2.0, 2.0, 4.0, 4.0)));
    }

    #[test]
    fn labels_stay_inside_the_frame_when_they_can() {
        let (p, _, _) = place((495.0, 100.0), (60.0, 11.0), BOUNDS, &Obstacles::default());
        assert_eq!(p.anchor, "end");
    }

    #[test]
    fn the_grid_finds_what_a_full_scan_finds() {
        // Small and long boxes and lines, some far out or not finite: every query returns
        // exactly the obstacles that overlap it (a superset filtered by overlap).
        let mut boxes = Vec::new();
        let mut lines = Vec::new();
        for i in 0..200 {
            let (x, y) = ((i * 37 % 500) as f64, (i * 91 % 500) as f64);
            boxes.push((x, y, x + 8.0 + (i % 7) as f64 * 30.0, y + 6.0));
            lines.push(((x, y), (500.0 - y, x * 0.5)));
        }
        boxes.push((-1e12, -1e12, 1e12, 1e12));
        boxes.push((f64::NAN, 0.0, 1.0, 1.0));
        lines.push(((0.0, 0.0), (f64::INFINITY, 3.0)));
        let o = Obstacles::new(boxes.clone(), lines.clone());
        for q in 0..60 {
            let (x, y) = ((q * 53 % 520) as f64 - 10.0, (q * 29 % 520) as f64 - 10.0);
            let area = (x, y, x + 45.0, y + 13.0);
            let grid: Vec<usize> = o
                .boxes_near(area)
                .filter(|(_, b)| overlap(area, *b) > 0.0)
                .map(|(i, _)| i)
                .collect();
            let scan: Vec<usize> = (0..boxes.len())
                .filter(|&i| overlap(area, boxes[i]) > 0.0)
                .collect();
            assert_eq!(grid, scan, "{area:?}");
            let grid_lines = o.lines_near(area).filter(|l| crosses(*l, area)).count();
            let scan_lines = lines.iter().filter(|l| crosses(**l, area)).count();
            assert_eq!(grid_lines, scan_lines, "{area:?}");
        }
    }
}
