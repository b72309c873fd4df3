//! What a mechanism returns for one specimen: a summary, per-step rows and a drawing.
//!
//! Every writer (table, CSV, JSON, SVG) reads only this, so a new mechanism gets every output
//! format for free. Non-finite numbers never enter a report: they are stored as absent.

use crate::geometry::Point;
use crate::mechanism::Key;

/// The column keys of a report's steps: borrowed from a mechanism's constant table, or owned
/// when built at run time.
pub type StepKeys = std::borrow::Cow<'static, [Key]>;

/// The result of simulating one specimen.
///
/// ```
/// use linkage_core::report::Report;
/// let mut r = Report::with_step_keys(["lp_shortening_percent", "gape"]);
/// r.push_summary("kt", 0.54);
/// r.push_summary("broken", f64::NAN); // dropped: absent, never NaN
/// r.push_step([0.0, 0.72]);
/// assert_eq!(r.summary_value("kt"), Some(0.54));
/// assert_eq!(r.summary_value("broken"), None);
/// assert_eq!(r.step_value(0, "gape"), Some(0.72));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Report {
    /// Summary values in the mechanism's order (all finite).
    pub summary: Vec<(Key, f64)>,
    /// Categorical results (such as `grashof_type`), never numbers in disguise.
    pub labels: Vec<(Key, Key)>,
    /// Column keys of [`Report::steps`]; the first is the driver (the x axis of profiles).
    /// Borrowed when a mechanism's columns are a constant table (no copy per report).
    pub step_keys: StepKeys,
    /// One row per step, aligned with `step_keys`; `None` where a value cannot be computed.
    pub steps: StepTable,
    /// The linkage at the start and the end of the motion, for drawings.
    pub drawing: Option<Drawing>,
}

impl Report {
    /// An empty report whose steps have these columns.
    pub fn with_step_keys<K: Into<Key>>(keys: impl IntoIterator<Item = K>) -> Self {
        let step_keys: StepKeys = keys.into_iter().map(Into::into).collect();
        Self {
            steps: StepTable::with_width(step_keys.len()),
            step_keys,
            ..Self::default()
        }
    }

    /// Empties the report, keeping the storage of its summary and labels for the next one
    /// (a loop over many simulations, [`crate::mechanism::Mechanism::summarize_into`]).
    ///
    /// ```
    /// use linkage_core::report::Report;
    /// let mut r = Report::with_step_keys(["gape"]);
    /// r.push_summary("kt", 0.54);
    /// r.push_step([1.0]);
    /// r.clear();
    /// assert_eq!(r, Report::default());
    /// ```
    pub fn clear(&mut self) {
        self.summary.clear();
        self.labels.clear();
        if !self.step_keys.is_empty() || !self.steps.is_empty() {
            self.step_keys = StepKeys::Borrowed(&[]);
            self.steps = StepTable::default();
        }
        self.drawing = None;
    }

    /// Adds a summary value; a non-finite value is left out (absent).
    pub fn push_summary(&mut self, key: impl Into<Key>, value: f64) {
        if value.is_finite() {
            self.summary.push((key.into(), value));
        }
    }

    /// Adds a categorical label.
    pub fn push_label(&mut self, key: impl Into<Key>, value: impl Into<Key>) {
        self.labels.push((key.into(), value.into()));
    }

    /// Adds one step row in the order of `step_keys`; non-finite cells become `None`.
    ///
    /// A row of the wrong length is padded with `None` or cut, so that rows always align.
    pub fn push_step(&mut self, row: impl IntoIterator<Item = f64>) {
        self.steps.width = self.step_keys.len();
        self.steps.push_row(row);
    }

    /// [`Report::push_step`] for a row given as a slice: the same cells, written in one
    /// tight loop (a mechanism's rows are usually fixed-size arrays).
    ///
    /// ```
    /// use linkage_core::report::Report;
    /// let mut r = Report::with_step_keys(["a", "b"]);
    /// r.push_step_slice(&[1.0, f64::INFINITY]);
    /// assert_eq!(r.steps.row(0), [Some(1.0), None]);
    /// ```
    pub fn push_step_slice(&mut self, row: &[f64]) {
        self.steps.width = self.step_keys.len();
        self.steps.push_slice(row);
    }

    /// [`Report::push_step_slice`] for a fixed-size row (see [`StepTable::push_array`]).
    ///
    /// ```
    /// use linkage_core::report::Report;
    /// let mut r = Report::with_step_keys(["a", "b"]);
    /// r.push_step_array([1.0, f64::NAN]);
    /// r.push_step_array([2.0]); // padded
    /// assert_eq!(r.steps.row(0), [Some(1.0), None]);
    /// assert_eq!(r.steps.row(1), [Some(2.0), None]);
    /// ```
    #[inline]
    pub fn push_step_array<const N: usize>(&mut self, row: [f64; N]) {
        self.steps.width = self.step_keys.len();
        self.steps.push_array(row);
    }

    /// A summary value by key.
    pub fn summary_value(&self, key: &str) -> Option<f64> {
        self.summary.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
    }

    /// A label by key.
    pub fn label(&self, key: &str) -> Option<&str> {
        self.labels
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_ref())
    }

    /// The value of column `key` at step `step`.
    pub fn step_value(&self, step: usize, key: &str) -> Option<f64> {
        let col = self.step_keys.iter().position(|k| k == key)?;
        self.steps.get(step)?.get(col)
    }

    /// The column `key` over all steps.
    pub fn step_column(&self, key: &str) -> Option<Vec<Option<f64>>> {
        let col = self.step_keys.iter().position(|k| k == key)?;
        Some(self.steps.iter().map(|row| row.get(col)).collect())
    }
}

/// Per-step rows stored in one flat buffer of `f64` (one allocation per report, not per
/// step), read as rows of `width` cells. An absent cell is stored as NaN and read back as
/// `None`: the buffer holds finite numbers and NaN only, and no NaN ever leaves it (every
/// read goes through [`StepRow`]).
///
/// ```
/// use linkage_core::report::StepTable;
/// let mut t = StepTable::with_width(2);
/// t.push_row([1.0, f64::NAN]);
/// t.push_row([2.0]); // padded
/// assert_eq!(t.len(), 2);
/// assert_eq!(t.row(0), [Some(1.0), None]);
/// assert_eq!(t.iter().last().unwrap().get(0), Some(2.0));
/// ```
#[derive(Debug, Clone, Default)]
pub struct StepTable {
    width: usize,
    /// Finite values and NaN (absent).
    cells: Vec<f64>,
    rows: usize,
}

/// The cell as stored: itself when finite, NaN (absent) otherwise.
#[inline]
fn stored(v: f64) -> f64 {
    // v − v is +0 when v is finite and NaN otherwise (∞ − ∞, NaN − NaN), and v − (+0) is
    // v, −0 included: two subtractions, no branch, so a row converts in a few vector
    // instructions.
    #[allow(clippy::eq_op)]
    let zero_or_nan = v - v;
    v - zero_or_nan
}

impl StepTable {
    /// An empty table of rows with `width` cells.
    pub fn with_width(width: usize) -> Self {
        Self {
            width,
            ..Self::default()
        }
    }

    /// Number of cells in a row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Room for `additional` more rows.
    pub fn reserve(&mut self, additional: usize) {
        self.cells.reserve(additional * self.width);
    }

    /// Room for exactly `additional` more rows.
    pub fn reserve_exact(&mut self, additional: usize) {
        self.cells.reserve_exact(additional * self.width);
    }

    /// Appends a row; non-finite cells become absent, a short row is padded with absent
    /// cells and a long one cut.
    pub fn push_row(&mut self, row: impl IntoIterator<Item = f64>) {
        let start = self.cells.len();
        self.cells
            .extend(row.into_iter().take(self.width).map(stored));
        self.cells.resize(start + self.width, f64::NAN);
        self.rows += 1;
    }

    /// [`StepTable::push_row`] for a slice: one block copy and one branch-free pass over
    /// the row (no per-cell iterator bookkeeping), padded or cut alike.
    pub fn push_slice(&mut self, row: &[f64]) {
        let start = self.cells.len();
        let cut = &row[..row.len().min(self.width)];
        self.cells.extend_from_slice(cut);
        for v in &mut self.cells[start..] {
            *v = stored(*v);
        }
        self.cells.resize(start + self.width, f64::NAN);
        self.rows += 1;
    }

    /// [`StepTable::push_slice`] for a row of a length known at compile time (a
    /// mechanism's fixed row type): converted and copied without a loop or a call.
    #[inline]
    pub fn push_array<const N: usize>(&mut self, row: [f64; N]) {
        if N == self.width {
            self.cells.extend(row.iter().map(|&v| stored(v)));
            self.rows += 1;
        } else {
            self.push_slice(&row);
        }
    }

    /// Row `i`, if there is one.
    pub fn get(&self, i: usize) -> Option<StepRow<'_>> {
        (i < self.rows).then(|| self.row(i))
    }

    /// Row `i`.
    ///
    /// # Panics
    /// When `i` is not below [`StepTable::len`].
    pub fn row(&self, i: usize) -> StepRow<'_> {
        assert!(i < self.rows, "step {i} out of range ({} steps)", self.rows);
        StepRow(&self.cells[i * self.width..(i + 1) * self.width])
    }

    /// The rows in order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = StepRow<'_>> + ExactSizeIterator {
        (0..self.rows).map(move |i| StepRow(&self.cells[i * self.width..(i + 1) * self.width]))
    }
}

/// Tables are equal when their rows are: same width and count, and every cell equal or
/// absent in both.
impl PartialEq for StepTable {
    fn eq(&self, other: &Self) -> bool {
        self.width == other.width
            && self.rows == other.rows
            && self
                .cells
                .iter()
                .zip(&other.cells)
                .all(|(a, b)| a == b || (a.is_nan() && b.is_nan()))
    }
}

impl<'a> IntoIterator for &'a StepTable {
    type Item = StepRow<'a>;
    type IntoIter = Box<dyn Iterator<Item = StepRow<'a>> + 'a>;

    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

/// One row of a [`StepTable`]: its cells as `Option<f64>`, `None` where a value is absent.
///
/// ```
/// use linkage_core::report::StepTable;
/// let mut t = StepTable::with_width(2);
/// t.push_row([0.5, f64::NAN]);
/// let row = t.row(0);
/// assert_eq!(row.len(), 2);
/// assert_eq!(row.get(0), Some(0.5));
/// assert_eq!(row.get(1), None);
/// assert_eq!(row.get(7), None);
/// assert_eq!(row.iter().flatten().sum::<f64>(), 0.5);
/// ```
#[derive(Debug, Clone, Copy)]
pub struct StepRow<'a>(&'a [f64]);

impl<'a> StepRow<'a> {
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether the row has no cells.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Cell `col`; `None` when it is absent or there is no such column.
    #[inline]
    pub fn get(&self, col: usize) -> Option<f64> {
        self.0.get(col).copied().filter(|v| !v.is_nan())
    }

    /// The cells in order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = Option<f64>> + ExactSizeIterator + 'a {
        self.0.iter().map(|&v| (!v.is_nan()).then_some(v))
    }

    /// The cells as a vector.
    pub fn to_vec(&self) -> Vec<Option<f64>> {
        self.iter().collect()
    }
}

impl<'a> IntoIterator for StepRow<'a> {
    type Item = Option<f64>;
    type IntoIter = Box<dyn Iterator<Item = Option<f64>> + 'a>;

    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

impl PartialEq for StepRow<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl PartialEq<[Option<f64>]> for StepRow<'_> {
    fn eq(&self, other: &[Option<f64>]) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter().copied())
    }
}

impl<const N: usize> PartialEq<[Option<f64>; N]> for StepRow<'_> {
    fn eq(&self, other: &[Option<f64>; N]) -> bool {
        *self == other[..]
    }
}

/// What a drawn segment represents (drawn in different styles).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// The grounded link (skull, suspensorium).
    Fixed,
    /// A moving skeletal link.
    Bone,
    /// A muscle or ligament line of action.
    Muscle,
}

/// One straight segment of a drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Style class.
    pub kind: SegmentKind,
    /// Label for the legend (`"EB4"`, `"LP"`).
    pub label: Key,
    /// Start point.
    pub from: Point,
    /// End point.
    pub to: Point,
}

/// A labelled point of a drawing.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnPoint {
    /// Landmark number in the mechanism's table, if it is a landmark.
    pub number: Option<u32>,
    /// Landmark name.
    pub name: Key,
    /// Position.
    pub at: Point,
    /// Whether it is a joint (drawn as a circle).
    pub is_joint: bool,
}

/// One configuration of the linkage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Links and muscles.
    pub segments: Vec<Segment>,
    /// Joints and other landmarks.
    pub points: Vec<DrawnPoint>,
}

/// The initial and final configurations, overlaid in the linkage drawing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Drawing {
    /// Start of the motion (as digitized).
    pub initial: Frame,
    /// End of the motion.
    pub last: Frame,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every way in stores the same cells: finite values kept bit for bit (−0 included),
    /// ±∞ and NaN absent; short rows padded, long ones cut.
    #[test]
    fn every_push_stores_the_same_cells() {
        let rows: [[f64; 4]; 3] = [
            [1.5, -0.0, f64::INFINITY, f64::NAN],
            [f64::NEG_INFINITY, f64::MAX, -f64::MIN_POSITIVE, 0.0],
            [1e-310, -2.0, 3.0, -4.0],
        ];
        let mut by_row = StepTable::with_width(4);
        let mut by_slice = StepTable::with_width(4);
        let mut by_array = StepTable::with_width(4);
        for row in rows {
            by_row.push_row(row);
            by_slice.push_slice(&row);
            by_array.push_array(row);
        }
        assert_eq!(by_row, by_slice);
        assert_eq!(by_row, by_array);
        let first = by_array.row(0);
        assert_eq!(first, [Some(1.5), Some(-0.0), None, None]);
        assert!(first.get(1).unwrap().is_sign_negative());
        assert_eq!(by_array.row(1).get(0), None);
        assert_eq!(by_array.row(2).get(0), Some(1e-310));

        let mut narrow = StepTable::with_width(2);
        narrow.push_array([1.0, 2.0, 3.0]);
        narrow.push_slice(&[4.0]);
        assert_eq!(narrow.row(0), [Some(1.0), Some(2.0)]);
        assert_eq!(narrow.row(1), [Some(4.0), None]);
        assert_eq!(narrow.get(2), None);
    }

    /// Absent cells compare equal to each other (as `None == None`), unlike NaN.
    #[test]
    fn tables_with_absent_cells_compare_equal() {
        let mut a = Report::with_step_keys(["x", "y"]);
        a.push_step([1.0, f64::NAN]);
        let b = a.clone();
        assert_eq!(a, b);
        let mut c = Report::with_step_keys(["x", "y"]);
        c.push_step([1.0, 2.0]);
        assert_ne!(a, c);
    }
}
