//! DeepLabCut's and SLEAP's HDF5 exports (`.h5`, `.hdf5`), read with the pure-Rust
//! [`hdf5_reader`] (no system library).
//!
//! Each file is turned into the CSV its tool exports from the same data and read by
//! [`super::dlc`] or [`super::sleap`], so an `.h5` gives exactly what its CSV export gives
//! (the same strikes, frames, points and scores; numbers are carried as the shortest text
//! that reads back to the same `f64`). Errors name the file and the dataset; a row-level
//! error names the row of the dataset instead of a line.
//!
//! **DeepLabCut.** `analyze_videos` writes its predictions with
//! `DataFrame.to_hdf(path, "df_with_missing", format="table", mode="w")`
//! (`deeplabcut/pose_estimation_tensorflow/predict_videos.py`; the CSV only with
//! `save_as_csv=True`): a PyTables table, the group `/df_with_missing` with the dataset
//! `table`, a compound of the row index (`index`, the frame number) and one array field per
//! block of same-typed columns (`values_block_0`, ...). pandas keeps the column MultiIndex
//! (`scorer`, \[`individuals`,\] `bodyparts`, `coords`) in attributes that PyTables pickles
//! with protocol 0 (`tables/attributeset.py`): the group's `non_index_axes` (the columns in
//! order) and `info` (the level names), the table's `values_block_<n>_kind` (the block's
//! columns) (`pandas/io/pytables.py`, `AppendableFrameTable`). The key is `df_with_missing`,
//! else `tracks` (the multi-animal tracks `stitch_tracklets` writes the same way), else the
//! first group pandas wrote. Only those simple pickles
//! (lists, tuples, dicts of text and numbers) are read: nothing is executed. Not read: the
//! `fixed` format (`to_hdf` without `format="table"`, as DeepLabCut writes labelled data,
//! `CollectedData_<labeller>.h5`) and a multi-level row index: export those as CSV.
//!
//! **SLEAP.** The analysis HDF5 (`sleap-convert --format analysis`, File > Export Analysis
//! HDF5; `sleap/info/write_tracking_h5.py`, `write_occupancy_file`) stores its matrices
//! transposed for MATLAB: `tracks` \[tracks × 2 × nodes × frames\], `point_scores` \[tracks ×
//! nodes × frames\], `instance_scores` \[tracks × frames\], `track_occupancy` \[frames ×
//! tracks\], `node_names` \[nodes\] and `track_names` \[tracks\] (empty when untracked: one
//! track, named `""` as in the CSV). Frame `i` is column `i` (SLEAP exports all frames from
//! frame 0). As SLEAP's CSV export, a row per occupied track and frame (a missing
//! `track_occupancy` counts a frame occupied where any point is present).

use std::sync::Arc;

use hdf5_reader::{ByteOrder, Dataset, Datatype, Hdf5File};

use super::FrameOptions;
use super::split::Cut;
use crate::error::Failure;
use crate::set::{Loc, SourceFile};

/// How to get a CSV instead, for the errors about files this reader cannot read.
pub const EXPORT_HELP: &str = "export a CSV instead: DeepLabCut `deeplabcut.analyze_videos(..., save_as_csv=True)` (or `deeplabcut.analyze_videos_converth5_to_csv(folder)`), SLEAP `sleap-convert --format analysis.csv <labels>.slp`";

/// Reads a DeepLabCut or SLEAP HDF5 file. `Err` is a file-level failure (unreadable, not one
/// of the two layouts, a dataset of the wrong shape or type).
pub fn read(source: &Arc<SourceFile>, opts: &FrameOptions) -> Result<Cut, Failure> {
    let fatal = |m: String| Failure::fatal(source, Loc::Unknown, m).with_help(EXPORT_HELP);
    let file = Hdf5File::open(&source.name)
        .map_err(|e| fatal(format!("not a readable HDF5 file: {e}")))?;
    if let Some(key) = pandas_key(&file) {
        let (csv, header_rows) = dlc_csv(&file, &key).map_err(fatal)?;
        let cut = super::dlc::read(source, csv.as_bytes(), opts)?;
        Ok(relocate(cut, &format!("{key}/table"), Some(header_rows)))
    } else if file.dataset("tracks").is_ok() && file.dataset("node_names").is_ok() {
        let csv = sleap_csv(&file).map_err(fatal)?;
        let cut = super::sleap::read(source, csv.as_bytes(), opts)?;
        Ok(relocate(cut, "tracks", None))
    } else {
        Err(fatal(
            "neither DeepLabCut's table (group `df_with_missing`) nor SLEAP's analysis datasets (`tracks`, `node_names`)".into(),
        ))
    }
}

/// The key of the pandas frame in the file: `df_with_missing` (`analyze_videos`), `tracks`
/// (multi-animal tracks after `stitch_tracklets`), else the first group pandas wrote
/// (with a `pandas_type` attribute).
fn pandas_key(file: &Hdf5File) -> Option<String> {
    let is_pandas = |g: &hdf5_reader::group::Group| g.attribute("pandas_type").is_ok();
    for key in ["df_with_missing", "tracks"] {
        if file.group(key).is_ok_and(|g| is_pandas(&g)) {
            return Some(key.to_owned());
        }
    }
    let groups = file.root_group().ok()?.groups().ok()?;
    groups
        .iter()
        .find(|g| is_pandas(g))
        .map(|g| g.name().trim_start_matches('/').to_owned())
}

/// Failures and strikes of the CSV made from `dataset` point at the dataset, not at lines of
/// a CSV the user never saw: a line becomes the dataset's row (DeepLabCut, after
/// `header_rows`) or just the dataset (SLEAP, whose messages name the frame).
fn relocate(mut cut: Cut, dataset: &str, header_rows: Option<usize>) -> Cut {
    let fix = |f: &mut Failure| {
        if let Loc::Line(line) = f.loc {
            let place = match header_rows {
                Some(h) if line > h => format!("dataset `{dataset}`, row {}", line - h - 1),
                _ => format!("dataset `{dataset}`"),
            };
            f.message = format!("{place}: {}", f.message);
        }
        f.loc = Loc::Unknown;
    };
    for s in &mut cut.strikes {
        match s {
            Ok(s) => s.loc = Loc::Unknown,
            Err(f) => fix(f),
        }
    }
    cut
}

/// The numbers of a numeric dataset (integers or floats, either byte order), in row-major
/// order.
fn numbers(ds: &Dataset, name: &str) -> Result<Vec<f64>, String> {
    let bytes = ds
        .read_raw_bytes()
        .map_err(|e| format!("dataset `{name}`: {e}"))?;
    decode(ds.dtype(), &bytes)
        .ok_or_else(|| format!("dataset `{name}`: expected numbers, found {:?}", ds.dtype()))
}

/// Numbers of `bytes` read as `dtype`; `None` for a type that is not a plain number.
fn decode(dtype: &Datatype, bytes: &[u8]) -> Option<Vec<f64>> {
    let (size, kind, order) = match dtype {
        Datatype::FloatingPoint { size, byte_order } => (*size as usize, 'f', *byte_order),
        Datatype::FixedPoint {
            size,
            signed,
            byte_order,
        } => (*size as usize, if *signed { 'i' } else { 'u' }, *byte_order),
        _ => return None,
    };
    if !matches!(size, 1 | 2 | 4 | 8) || (kind == 'f' && size < 4) {
        return None;
    }
    let values = bytes
        .chunks_exact(size)
        .map(|c| {
            let mut b = [0u8; 8];
            b[..size].copy_from_slice(c);
            if matches!(order, ByteOrder::BigEndian) {
                b[..size].reverse();
            }
            let raw = u64::from_le_bytes(b);
            match (kind, size) {
                ('f', 4) => f64::from(f32::from_bits(raw as u32)),
                ('f', _) => f64::from_bits(raw),
                ('u', _) => raw as f64,
                // Sign-extend the `size`-byte integer.
                (_, _) => {
                    let shift = 64 - 8 * size as u32;
                    (((raw << shift) as i64) >> shift) as f64
                }
            }
        })
        .collect();
    Some(values)
}

/// A number as a CSV cell: empty for NaN (pandas' `to_csv`), the shortest text that reads
/// back to the same `f64` otherwise (`inf` stays `inf`, for the CSV reader to refuse).
fn cell(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else {
        format!("{v}")
    }
}

// ---------------------------------------------------------------- DeepLabCut

/// The CSV DeepLabCut's `to_csv` writes from the table, and its number of header rows.
fn dlc_csv(file: &Hdf5File, key: &str) -> Result<(String, usize), String> {
    let group = file.group(key).map_err(|e| format!("group `{key}`: {e}"))?;
    let gattr = |name: &str| -> Result<String, String> {
        group
            .attribute(name)
            .and_then(|a| a.read_string())
            .map_err(|e| format!("group `{key}`, attribute `{name}`: {e}"))
    };
    let pandas_type = gattr("pandas_type")?;
    if pandas_type != "frame_table" {
        return Err(format!(
            "group `{key}` is pandas' `{pandas_type}`, not a table (`to_hdf(..., format=\"table\")`, as `analyze_videos` writes); DeepLabCut's labelled data (`CollectedData_<labeller>.h5`, pandas' `fixed` format) has its CSV beside it"
        ));
    }
    let columns = pickle::parse(gattr("non_index_axes")?.as_bytes())
        .ok()
        .and_then(|v| {
            // [(1, [column tuples])]
            let axes = v.list()?;
            axes.iter()
                .find(|a| {
                    a.list()
                        .is_some_and(|t| t.first().and_then(|n| n.int()) == Some(1))
                })
                .and_then(|a| a.list()?.get(1)?.list().map(|c| c.to_vec()))
        })
        .ok_or_else(|| {
            format!("group `{key}`, attribute `non_index_axes`: not pandas' list of columns")
        })?;
    let columns: Vec<Vec<String>> = columns
        .iter()
        .map(|c| match c {
            pickle::Value::List(parts) => parts.iter().map(|p| p.text()).collect(),
            other => Some(vec![other.text()?]),
        })
        .collect::<Option<_>>()
        .ok_or_else(|| {
            format!("group `{key}`, attribute `non_index_axes`: a column name that is not text")
        })?;
    let levels = columns.first().map_or(0, Vec::len);
    if levels == 0 || columns.iter().any(|c| c.len() != levels) {
        return Err(format!(
            "group `{key}`: columns with different numbers of levels"
        ));
    }
    let names: Vec<String> = gattr("info")
        .ok()
        .and_then(|s| pickle::parse(s.as_bytes()).ok())
        .and_then(|info| {
            let axis = info.get_int(1)?;
            axis.get("names")?
                .list()?
                .iter()
                .map(|n| n.text())
                .collect::<Option<Vec<_>>>()
        })
        .filter(|n| n.len() == levels)
        .unwrap_or_else(|| {
            let default: &[&str] = match levels {
                4 => &["scorer", "individuals", "bodyparts", "coords"],
                _ => &["scorer", "bodyparts", "coords"],
            };
            default.iter().map(|s| (*s).to_owned()).collect()
        });

    let table_name = format!("{key}/table");
    let table = file
        .dataset(&table_name)
        .map_err(|e| format!("dataset `{table_name}`: {e}"))?;
    let Datatype::Compound { size, fields } = table.dtype() else {
        return Err(format!(
            "dataset `{table_name}`: not a PyTables table (compound rows)"
        ));
    };
    let row_size = *size as usize;
    let bytes = table
        .read_raw_bytes()
        .map_err(|e| format!("dataset `{table_name}`: {e}"))?;
    let rows = bytes.len().checked_div(row_size).unwrap_or(0);
    let field = |name: &str| fields.iter().find(|f| f.name == name);
    let index = field("index").ok_or_else(|| {
        format!("dataset `{table_name}`: no field `index` (a multi-level row index is not read)")
    })?;
    // Each column's place: (field, position in it), from the blocks' `_kind` attributes.
    let mut place: Vec<Option<(usize, usize)>> = vec![None; columns.len()];
    let mut blocks: Vec<(usize, usize, &Datatype)> = Vec::new(); // (offset, width, base type)
    for f in fields
        .iter()
        .filter(|f| f.name.starts_with("values_block_"))
    {
        let kind_name = format!("{}_kind", f.name);
        let kind = table
            .attribute(&kind_name)
            .and_then(|a| a.read_string())
            .map_err(|e| format!("dataset `{table_name}`, attribute `{kind_name}`: {e}"))?;
        let kind = pickle::parse(kind.as_bytes())
            .ok()
            .and_then(|v| v.list().map(|l| l.to_vec()))
            .ok_or_else(|| {
                format!("dataset `{table_name}`, attribute `{kind_name}`: not a list of columns")
            })?;
        let (base, width) = match &f.datatype {
            Datatype::Array { base, dims } => {
                (base.as_ref(), dims.iter().product::<u64>() as usize)
            }
            other => (other, 1),
        };
        if kind.len() != width {
            return Err(format!(
                "dataset `{table_name}`: field `{}` has {width} values but `{kind_name}` names {}",
                f.name,
                kind.len()
            ));
        }
        let b = blocks.len();
        blocks.push((f.byte_offset as usize, width, base));
        for (pos, k) in kind.iter().enumerate() {
            let name: Option<Vec<String>> = match k {
                pickle::Value::List(parts) => parts.iter().map(|p| p.text()).collect(),
                other => other.text().map(|t| vec![t]),
            };
            if let Some(c) = name.and_then(|n| columns.iter().position(|c| *c == n)) {
                place[c] = Some((b, pos));
            }
        }
    }
    if let Some(c) = place.iter().position(Option::is_none) {
        return Err(format!(
            "dataset `{table_name}`: column `{}` is in no values block",
            columns[c].join("/")
        ));
    }

    let mut out = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut wrote = |record: Vec<String>| out.write_record(&record).map_err(|e| e.to_string());
    for (l, name) in names.iter().enumerate() {
        let mut record = vec![name.clone()];
        record.extend(columns.iter().map(|c| c[l].clone()));
        wrote(record)?;
    }
    let index_size = element_size(&index.datatype);
    for r in 0..rows {
        let row = &bytes[r * row_size..(r + 1) * row_size];
        let at = index.byte_offset as usize;
        let index_cell = match &index.datatype {
            Datatype::String { .. } => {
                let raw = row.get(at..at + index_size).unwrap_or(&[]);
                String::from_utf8_lossy(raw)
                    .trim_end_matches(['\0', ' '])
                    .to_owned()
            }
            dt => row
                .get(at..at + index_size)
                .and_then(|b| decode(dt, b))
                .and_then(|v| v.first().copied())
                .map(cell)
                .ok_or_else(|| {
                    format!("dataset `{table_name}`: field `index` is neither a number nor text")
                })?,
        };
        let mut record = vec![index_cell];
        for p in &place {
            let (b, pos) = p.expect("checked above");
            let (offset, _, base) = blocks[b];
            let size = element_size(base);
            let at = offset + pos * size;
            let v = row
                .get(at..at + size)
                .and_then(|b| decode(base, b))
                .and_then(|v| v.first().copied())
                .ok_or_else(|| {
                    format!("dataset `{table_name}`: a values block that is not numbers")
                })?;
            record.push(cell(v));
        }
        wrote(record)?;
    }
    let text = out.into_inner().map_err(|e| e.to_string())?;
    Ok((String::from_utf8_lossy(&text).into_owned(), levels))
}

/// Bytes of one element of a plain type.
fn element_size(dt: &Datatype) -> usize {
    match dt {
        Datatype::FloatingPoint { size, .. } | Datatype::FixedPoint { size, .. } => *size as usize,
        Datatype::String {
            size: hdf5_reader::StringSize::Fixed(n),
            ..
        } => *n as usize,
        _ => 0,
    }
}

// ---------------------------------------------------------------- SLEAP

/// The CSV SLEAP's analysis CSV export writes from the same matrices.
fn sleap_csv(file: &Hdf5File) -> Result<String, String> {
    let dataset = |name: &str| {
        file.dataset(name)
            .map_err(|e| format!("dataset `{name}`: {e}"))
    };
    let strings = |name: &str| -> Result<Vec<String>, String> {
        let ds = dataset(name)?;
        if ds
            .num_elements()
            .map_err(|e| format!("dataset `{name}`: {e}"))?
            == 0
        {
            return Ok(Vec::new());
        }
        ds.read_strings()
            .map_err(|e| format!("dataset `{name}`: {e}"))
    };
    let nodes = strings("node_names")?;
    let names = match file.dataset("track_names") {
        Ok(_) => strings("track_names")?,
        Err(_) => Vec::new(),
    };
    let tracks_ds = dataset("tracks")?;
    let shape: Vec<usize> = tracks_ds.shape().iter().map(|&d| d as usize).collect();
    let [t_count, 2, n_count, f_count] = shape[..] else {
        return Err(format!(
            "dataset `tracks` has shape {shape:?}; SLEAP's analysis HDF5 has [tracks, 2, nodes, frames]{}",
            if shape.get(1) == Some(&3) {
                " (3-D coordinates: `jawlink kinematics` measures planar (2-D) frames, 3-D is out of scope)"
            } else {
                ""
            }
        ));
    };
    if n_count != nodes.len() {
        return Err(format!(
            "dataset `tracks` has {n_count} nodes but `node_names` names {}",
            nodes.len()
        ));
    }
    if !names.is_empty() && names.len() != t_count {
        return Err(format!(
            "dataset `tracks` has {t_count} tracks but `track_names` names {}",
            names.len()
        ));
    }
    let xy = numbers(&tracks_ds, "tracks")?;
    let optional = |name: &str, want: &[usize]| -> Result<Option<Vec<f64>>, String> {
        let Ok(ds) = file.dataset(name) else {
            return Ok(None);
        };
        let shape: Vec<usize> = ds.shape().iter().map(|&d| d as usize).collect();
        if shape != want {
            return Err(format!(
                "dataset `{name}` has shape {shape:?}, expected {want:?} to match `tracks`"
            ));
        }
        numbers(&ds, name).map(Some)
    };
    let point_scores = optional("point_scores", &[t_count, n_count, f_count])?;
    let instance_scores = optional("instance_scores", &[t_count, f_count])?;
    let occupancy = optional("track_occupancy", &[f_count, t_count])?;
    let at = |t: usize, c: usize, n: usize, f: usize| xy[((t * 2 + c) * n_count + n) * f_count + f];

    let mut out = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut header = vec![
        "track".to_owned(),
        "frame_idx".to_owned(),
        "instance.score".to_owned(),
    ];
    for n in &nodes {
        header.extend([format!("{n}.x"), format!("{n}.y"), format!("{n}.score")]);
    }
    out.write_record(&header).map_err(|e| e.to_string())?;
    for f in 0..f_count {
        for t in 0..t_count {
            let occupied = match &occupancy {
                Some(o) => o[f * t_count + t] != 0.0,
                None => (0..n_count).any(|n| !at(t, 0, n, f).is_nan()),
            };
            if !occupied {
                continue;
            }
            let track = match names.get(t) {
                Some(name) => name.clone(),
                None if t_count == 1 => String::new(),
                None => t.to_string(),
            };
            let mut record = vec![
                track,
                f.to_string(),
                instance_scores
                    .as_ref()
                    .map_or(String::new(), |s| cell(s[t * f_count + f])),
            ];
            for n in 0..n_count {
                record.push(cell(at(t, 0, n, f)));
                record.push(cell(at(t, 1, n, f)));
                record.push(
                    point_scores
                        .as_ref()
                        .map_or(String::new(), |s| cell(s[(t * n_count + n) * f_count + f])),
                );
            }
            out.write_record(&record).map_err(|e| e.to_string())?;
        }
    }
    let text = out.into_inner().map_err(|e| e.to_string())?;
    Ok(String::from_utf8_lossy(&text).into_owned())
}

// ---------------------------------------------------------------- pickle

/// The subset of Python's pickle protocol 0 that PyTables writes for pandas' metadata
/// (`pickle.dumps(value, 0)` of lists, tuples and dicts of text and numbers). Building
/// objects (`c`, `R`, `b`, ...) is refused: nothing is executed.
mod pickle {
    /// A pickled value.
    #[derive(Debug, Clone, PartialEq)]
    pub enum Value {
        /// `None`.
        None,
        /// A bool.
        Bool(bool),
        /// An integer.
        Int(i64),
        /// A float.
        Float(f64),
        /// Text (unicode or bytes).
        Text(String),
        /// A list or tuple.
        List(Vec<Value>),
        /// A dict, in order.
        Dict(Vec<(Value, Value)>),
        /// The stack mark (never a result).
        Mark,
    }

    impl Value {
        /// The items of a list or tuple.
        pub fn list(&self) -> Option<&[Value]> {
            match self {
                Value::List(l) => Some(l),
                _ => None,
            }
        }
        /// An integer's value.
        pub fn int(&self) -> Option<i64> {
            match self {
                Value::Int(i) => Some(*i),
                _ => None,
            }
        }
        /// Text, and numbers as pandas prints them in a CSV header.
        pub fn text(&self) -> Option<String> {
            match self {
                Value::Text(s) => Some(s.clone()),
                Value::Int(i) => Some(i.to_string()),
                _ => None,
            }
        }
        /// A dict's value under the text key `key`.
        pub fn get(&self, key: &str) -> Option<&Value> {
            match self {
                Value::Dict(d) => d
                    .iter()
                    .find(|(k, _)| matches!(k, Value::Text(t) if t == key))
                    .map(|(_, v)| v),
                _ => None,
            }
        }
        /// A dict's value under the integer key `key`.
        pub fn get_int(&self, key: i64) -> Option<&Value> {
            match self {
                Value::Dict(d) => d
                    .iter()
                    .find(|(k, _)| *k == Value::Int(key))
                    .map(|(_, v)| v),
                _ => None,
            }
        }
    }

    /// Parses a protocol-0 pickle.
    pub fn parse(input: &[u8]) -> Result<Value, String> {
        let mut stack: Vec<Value> = Vec::new();
        let mut memo: Vec<(usize, Value)> = Vec::new();
        let mut i = 0;
        let line = |i: &mut usize| -> Result<String, String> {
            let rest = &input[*i..];
            let end = rest
                .iter()
                .position(|&b| b == b'\n')
                .ok_or("unterminated pickle line")?;
            *i += end + 1;
            Ok(String::from_utf8_lossy(&rest[..end]).into_owned())
        };
        let pop_mark = |stack: &mut Vec<Value>| -> Result<Vec<Value>, String> {
            let m = stack
                .iter()
                .rposition(|v| *v == Value::Mark)
                .ok_or("pickle: no mark")?;
            let items = stack.split_off(m + 1);
            stack.pop();
            Ok(items)
        };
        while i < input.len() {
            let op = input[i];
            i += 1;
            match op {
                b'(' => stack.push(Value::Mark),
                b'N' => stack.push(Value::None),
                b'l' => {
                    let items = pop_mark(&mut stack)?;
                    stack.push(Value::List(items));
                }
                b't' => {
                    let items = pop_mark(&mut stack)?;
                    stack.push(Value::List(items));
                }
                b')' | b']' => stack.push(Value::List(Vec::new())),
                b'}' => stack.push(Value::Dict(Vec::new())),
                b'd' => {
                    let items = pop_mark(&mut stack)?;
                    let mut d = Vec::new();
                    let mut it = items.into_iter();
                    while let (Some(k), Some(v)) = (it.next(), it.next()) {
                        d.push((k, v));
                    }
                    stack.push(Value::Dict(d));
                }
                b'a' => {
                    let v = stack.pop().ok_or("pickle: empty stack")?;
                    match stack.last_mut() {
                        Some(Value::List(l)) => l.push(v),
                        _ => return Err("pickle: append to a non-list".into()),
                    }
                }
                b'e' => {
                    let items = pop_mark(&mut stack)?;
                    match stack.last_mut() {
                        Some(Value::List(l)) => l.extend(items),
                        _ => return Err("pickle: appends to a non-list".into()),
                    }
                }
                b's' => {
                    let v = stack.pop().ok_or("pickle: empty stack")?;
                    let k = stack.pop().ok_or("pickle: empty stack")?;
                    match stack.last_mut() {
                        Some(Value::Dict(d)) => d.push((k, v)),
                        _ => return Err("pickle: setitem on a non-dict".into()),
                    }
                }
                b'u' => {
                    let items = pop_mark(&mut stack)?;
                    let Some(Value::Dict(d)) = stack.last_mut() else {
                        return Err("pickle: setitems on a non-dict".into());
                    };
                    let mut it = items.into_iter();
                    while let (Some(k), Some(v)) = (it.next(), it.next()) {
                        d.push((k, v));
                    }
                }
                b'p' => {
                    let n: usize = line(&mut i)?
                        .trim()
                        .parse()
                        .map_err(|_| "pickle: bad memo")?;
                    let top = stack.last().ok_or("pickle: empty stack")?.clone();
                    memo.push((n, top));
                }
                b'g' => {
                    let n: usize = line(&mut i)?
                        .trim()
                        .parse()
                        .map_err(|_| "pickle: bad memo")?;
                    let v = memo
                        .iter()
                        .rev()
                        .find(|(k, _)| *k == n)
                        .map(|(_, v)| v.clone())
                        .ok_or("pickle: unknown memo")?;
                    stack.push(v);
                }
                b'I' | b'L' => {
                    let s = line(&mut i)?;
                    let s = s.trim().trim_end_matches('L');
                    stack.push(match s {
                        "00" => Value::Bool(false),
                        "01" => Value::Bool(true),
                        _ => Value::Int(s.parse().map_err(|_| "pickle: bad integer")?),
                    });
                }
                b'F' => {
                    let s = line(&mut i)?;
                    stack.push(Value::Float(
                        s.trim().parse().map_err(|_| "pickle: bad float")?,
                    ));
                }
                b'V' => {
                    let s = line(&mut i)?;
                    stack.push(Value::Text(unescape_raw_unicode(&s)));
                }
                b'S' => {
                    let s = line(&mut i)?;
                    let s = s.trim();
                    let inner = s
                        .strip_prefix('\'')
                        .and_then(|s| s.strip_suffix('\''))
                        .or_else(|| s.strip_prefix('"').and_then(|s| s.strip_suffix('"')))
                        .ok_or("pickle: bad string")?;
                    stack.push(Value::Text(inner.to_owned()));
                }
                b'.' => return stack.pop().ok_or_else(|| "pickle: empty".into()),
                b'\n' | b'\r' => {}
                other => return Err(format!("pickle: opcode `{}` is not read", other as char)),
            }
        }
        Err("pickle: no STOP".into())
    }

    /// Python's `raw-unicode-escape`: `\uXXXX` and `\UXXXXXXXX`, all else as is.
    fn unescape_raw_unicode(s: &str) -> String {
        let mut out = String::new();
        let mut chars = s.chars().peekable();
        while let Some(c) = chars.next() {
            if c == '\\' && matches!(chars.peek(), Some('u') | Some('U')) {
                let width = if chars.next() == Some('u') { 4 } else { 8 };
                let hex: String = chars.by_ref().take(width).collect();
                match u32::from_str_radix(&hex, 16).ok().and_then(char::from_u32) {
                    Some(ch) if hex.len() == width => out.push(ch),
                    _ => {
                        out.push('\\');
                        out.push_str(&hex);
                    }
                }
            } else {
                out.push(c);
            }
        }
        out
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn reads_pandas_metadata_pickles() {
            let v = parse(b"(lp0\n(I1\n(lp1\n(Vs\\u00e9\np2\nVa\np3\nVx\np4\ntp5\na(g2\ng3\nVy\np6\ntp7\natp8\na.").unwrap();
            let axis = &v.list().unwrap()[0];
            let cols = axis.list().unwrap()[1].list().unwrap();
            assert_eq!(
                cols[1],
                Value::List(vec![
                    Value::Text("s\u{e9}".into()),
                    Value::Text("a".into()),
                    Value::Text("y".into())
                ])
            );
            let info =
                parse(b"(dp0\nI1\n(dp1\nVnames\np2\n(lp3\nVscorer\np4\nassVindex\np5\n(dp6\ns.")
                    .unwrap();
            let names = info.get_int(1).unwrap().get("names").unwrap();
            assert_eq!(names.list().unwrap()[0].text().as_deref(), Some("scorer"));
            assert!(parse(b"cos\nsystem\n(S'ls'\ntR.").is_err());
            assert!(parse(b"(lp0\n").is_err());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_numbers_of_any_width_and_order() {
        let le = Datatype::FloatingPoint {
            size: 8,
            byte_order: ByteOrder::LittleEndian,
        };
        assert_eq!(decode(&le, &1.5f64.to_le_bytes()), Some(vec![1.5]));
        let be = Datatype::FixedPoint {
            size: 2,
            signed: true,
            byte_order: ByteOrder::BigEndian,
        };
        assert_eq!(decode(&be, &(-3i16).to_be_bytes()), Some(vec![-3.0]));
        let f4 = Datatype::FloatingPoint {
            size: 4,
            byte_order: ByteOrder::LittleEndian,
        };
        assert_eq!(decode(&f4, &0.25f32.to_le_bytes()), Some(vec![0.25]));
        assert_eq!(cell(f64::NAN), "");
        assert_eq!(cell(580.23), "580.23");
        assert_eq!("580.23".parse::<f64>().unwrap(), 580.23);
    }

    #[test]
    fn errors_point_at_the_dataset_row_not_a_csv_line() {
        let source = SourceFile::streamed("v.h5");
        let cut = Cut {
            strikes: vec![
                Err(Failure::new(
                    &source,
                    Loc::Line(5),
                    "`inf` is not a finite number",
                )),
                Err(Failure::new(&source, Loc::Line(2), "bad header")),
            ],
            notes: Vec::new(),
        };
        let cut = relocate(cut, "df_with_missing/table", Some(3));
        let e = cut.strikes[0].as_ref().unwrap_err();
        assert_eq!(
            e.to_string(),
            "v.h5: dataset `df_with_missing/table`, row 1: `inf` is not a finite number"
        );
        let e = cut.strikes[1].as_ref().unwrap_err();
        assert_eq!(
            e.to_string(),
            "v.h5: dataset `df_with_missing/table`: bad header"
        );
    }
}
