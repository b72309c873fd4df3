//! Writers: what a run's results look like on disk and on stdout, as a library, so a script
//! writes them exactly as `jawlink` does. Each writer documents the columns or keys it
//! writes; those are a contract (new ones are added at the end, none is renamed). Writers
//! never print and never know which mechanism they write: they return `io::Result`s and
//! read [`Report`]s.
//!
//! - [`kinematics`]: the outputs of `jawlink kinematics` (frames, summary, strikes, groups,
//!   JSON).
//! - The helpers below: [`number`] and [`csv_field`], the CSV cells every writer uses.
//!
//! [`Report`]: linkage_core::report::Report

pub mod kinematics;

/// Keys in first-seen order without repeats.
pub fn union_keys<'a>(lists: impl IntoIterator<Item = Vec<&'a str>>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for list in lists {
        for k in list {
            if !out.iter().any(|o| o == k) {
                out.push(k.to_owned());
            }
        }
    }
    out
}

/// A row's grouping cells in a table's column order (`table`), each after a comma: the value
/// of each column the row's set has (`own`, whose values are `values`), else empty.
pub fn grouping_cells(out: &mut Vec<u8>, table: &[String], own: &[String], values: &[String]) {
    for g in table {
        out.push(b',');
        if let Some(v) = own.iter().position(|c| c == g).and_then(|i| values.get(i)) {
            csv_field(out, v);
        }
    }
}

/// A number for CSV: the shortest form that reads back to the same `f64` (zmij), with a
/// positive exponent written without its `+` (`1e16`, as ryu and Rust's `{}` write it);
/// nothing for a non-finite value.
///
/// ```
/// let mut out = Vec::new();
/// formats::write::number(&mut out, 0.1);
/// out.push(b' ');
/// formats::write::number(&mut out, 2.5e16);
/// out.push(b' ');
/// formats::write::number(&mut out, f64::NAN);
/// assert_eq!(out, b"0.1 2.5e16 ");
/// ```
pub fn number(out: &mut Vec<u8>, v: f64) {
    if v.is_finite() {
        let mut buffer = zmij::Buffer::new();
        let text = buffer.format_finite(v).as_bytes();
        // Only numbers from 1e16 up are written with a positive exponent.
        let plus = (v.abs() >= 1e15)
            .then(|| text.iter().position(|&b| b == b'+'))
            .flatten();
        match plus {
            None => out.extend_from_slice(text),
            Some(plus) => {
                out.extend_from_slice(&text[..plus]);
                out.extend_from_slice(&text[plus + 1..]);
            }
        }
    }
}

/// A CSV field, quoted when needed.
pub fn csv_field(out: &mut Vec<u8>, s: &str) {
    let special = |b: &u8| matches!(b, b',' | b'"' | b'\n' | b'\r');
    if s.as_bytes().iter().any(special) || s.starts_with(' ') || s.ends_with(' ') {
        out.push(b'"');
        out.extend_from_slice(s.replace('"', "\"\"").as_bytes());
        out.push(b'"');
    } else {
        out.extend_from_slice(s.as_bytes());
    }
}
