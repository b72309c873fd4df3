//! `jawlink kinematics`: strikes digitized frame by frame, measured with a scheme.
//!
//! Every file is read into strikes; every strike is measured in parallel; a bad file or a
//! bad strike is reported (exit 2 and 1) and never loses the others. Outputs are described in
//! `docs/kinematics.md`.

use std::io::{self, Write};
use std::path::Path;
use std::sync::Arc;

use kinematics::in_vivo::FOUR_BAR_SERIES;
use kinematics::model::{MechanismModel, ModelError, RotationSense};
use kinematics::strike::Strike;
use kinematics::windows::{self, WindowOptions};
use kinematics::{KinematicsError, measure};
use linkage_core::mechanism::ParamValue;
use rayon::prelude::*;

use super::{Context, Status};
use crate::cli::KinematicsArgs;
use crate::cli::OutputFormat;
use formats::Failure;
use formats::error::suggest;
use formats::frames::scheme::{self, SchemeInput};
use formats::frames::split::{StrikeTable, merge_repeated};
use formats::frames::{self, FrameOptions, ReadStrike};
use formats::set::{Loc, SourceFile};
use formats::write::kinematics::{self as out, Measured};

/// Strikes of a file whose reading warnings are said on stderr; the rest are counted.
const INPUT_WARNINGS_SAID: usize = 3;

/// Reads a small text file (scheme, strike table); `Err` is a fatal failure.
fn read_text(path: &Path) -> Result<Arc<SourceFile>, Failure> {
    let name = path.display().to_string();
    std::fs::read_to_string(path)
        .map(|t| SourceFile::with_text(name.clone(), t))
        .map_err(|e| {
            Failure::fatal(
                &SourceFile::streamed(name),
                Loc::Unknown,
                format!("cannot read: {e}"),
            )
        })
}

/// Strike windows asked for: the series that cuts, and how.
struct Windowing {
    series: String,
    opts: WindowOptions,
}

/// The window options from the arguments; `Err` is a usage error.
fn windowing(args: &KinematicsArgs, input: &SchemeInput) -> Result<Option<Windowing>, Failure> {
    let Some(name) = &args.windows_by else {
        return Ok(None);
    };
    let usage =
        |what: &str, m: String| Failure::fatal(&SourceFile::streamed(what), Loc::Unknown, m);
    let scheme = &input.scheme;
    let mut known: Vec<&str> = scheme
        .measurements()
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    if scheme.four_bar().is_some() {
        known.extend(FOUR_BAR_SERIES);
    }
    if !known.contains(&name.as_str()) {
        return Err(usage(
            "--windows-by",
            format!("`{name}` is not a measurement of the scheme"),
        )
        .with_help(suggest(name, "measurement", &known)));
    }
    let end = args.window_end.unwrap_or(args.window_onset);
    for (what, v) in [("--window-onset", args.window_onset), ("--window-end", end)] {
        if !(0.0..=1.0).contains(&v) {
            return Err(usage(
                what,
                format!("must be a fraction from 0 to 1, found {v}"),
            ));
        }
    }
    if end > args.window_onset {
        return Err(usage(
            "--window-end",
            format!("{end} is above the onset fraction {}", args.window_onset),
        ));
    }
    Ok(Some(Windowing {
        series: name.clone(),
        opts: WindowOptions {
            onset: args.window_onset,
            end,
            min_frames: args.window_min_frames.max(1),
            min_gap: args.window_min_gap,
        },
    }))
}

/// One row of `windows.csv` (a strike table): file, strike, first and last frame, individual.
type WindowRow = (String, String, i64, i64, Option<String>);

/// Cuts every recording of a file into its strike windows (see `kinematics::windows`): a
/// recording that cannot be measured is kept whole (its error comes when it is measured).
fn cut_windows(
    path: &str,
    strikes: formats::frames::Strikes,
    scheme: &kinematics::scheme::Scheme,
    w: &Windowing,
    rows: &mut Vec<WindowRow>,
    notes: &mut Vec<String>,
) -> formats::frames::Strikes {
    let mut out = Vec::new();
    for r in strikes {
        let Ok(read) = r else {
            out.push(r);
            continue;
        };
        let Ok(whole) = measure(scheme, &read.strike) else {
            out.push(Ok(read));
            continue;
        };
        let Some(series) = whole.series.iter().find(|s| s.name == w.series) else {
            out.push(Ok(read));
            continue;
        };
        let found = windows::find(&series.values, &w.opts);
        if found.is_empty() {
            notes.push(format!(
                "strike `{}`: no strike window by `{}`",
                read.strike.id, w.series
            ));
        }
        let id = &read.strike.id;
        let base = read
            .individual
            .as_deref()
            .and_then(|p| id.strip_suffix(&format!(":{p}")))
            .unwrap_or(id);
        let frames = read.strike.frames();
        let n = read.strike.landmarks().len();
        for (k, win) in found.iter().enumerate() {
            let name = format!("{base}-{}", k + 1);
            let full = match &read.individual {
                Some(p) => format!("{name}:{p}"),
                None => name.clone(),
            };
            let mut strike = Strike::new(full, Arc::clone(read.strike.landmarks()));
            for (f, &number) in frames.iter().enumerate().take(win.last + 1).skip(win.first) {
                // Frames of one strike increase: pushing a subrange cannot fail.
                let _ = strike.push_frame(number, (0..n).map(|l| read.strike.point(f, l)));
            }
            rows.push((
                path.to_owned(),
                name,
                frames[win.first],
                frames[win.last],
                read.individual.clone(),
            ));
            out.push(Ok(ReadStrike {
                strike,
                ..read.clone()
            }));
        }
    }
    out
}

/// `windows.csv`: the strike windows found, as a strike table (`--strike-table` reads it).
fn windows_csv(rows: &[WindowRow]) -> Vec<u8> {
    let mut out = b"file,strike,first_frame,last_frame,individual\n".to_vec();
    for (file, strike, first, last, individual) in rows {
        formats::write::csv_field(&mut out, file);
        out.push(b',');
        formats::write::csv_field(&mut out, strike);
        out.extend_from_slice(format!(",{first},{last},").as_bytes());
        formats::write::csv_field(&mut out, individual.as_deref().unwrap_or(""));
        out.push(b'\n');
    }
    out
}

/// The scheme (and its file) and reading options from the arguments; `Err` is a usage or
/// file error.
fn setup(args: &KinematicsArgs) -> Result<(SchemeInput, FrameOptions, Arc<SourceFile>), Failure> {
    let scheme_source = read_text(&args.scheme)?;
    let scheme = scheme::parse(&scheme_source)?;
    let strike_table = match &args.strike_table {
        Some(p) => {
            let src = read_text(p)?;
            Some(Arc::new(StrikeTable::parse(
                &src,
                src.text.as_deref().unwrap_or(""),
            )?))
        }
        None => None,
    };
    let usage =
        |what: &str, m: String| Failure::fatal(&SourceFile::streamed(what), Loc::Unknown, m);
    let strike_pattern = match &args.strike_pattern {
        Some(p) => {
            let re = regex::Regex::new(p)
                .map_err(|e| usage("--strike-pattern", format!("not a regular expression: {e}")))?;
            if re.capture_names().flatten().all(|n| n != "strike") {
                return Err(usage(
                    "--strike-pattern",
                    "the pattern needs a `(?P<strike>...)` group".into(),
                ));
            }
            Some(re)
        }
        None => None,
    };
    // Groups become output columns: none may take an existing column's name.
    let reserved = reserved_columns(&scheme.scheme);
    let pattern_groups: Vec<String> = strike_pattern
        .iter()
        .flat_map(|re| {
            re.capture_names()
                .flatten()
                .map(str::to_owned)
                .collect::<Vec<_>>()
        })
        .filter(|n| n != "strike" && n != "frame")
        .collect();
    let table_groups: Vec<String> = strike_table
        .as_ref()
        .map(|t| t.groups().to_vec())
        .unwrap_or_default();
    for (what, name) in pattern_groups
        .iter()
        .map(|n| ("--strike-pattern", n))
        .chain(table_groups.iter().map(|n| ("--strike-table", n)))
    {
        if reserved.contains(name) {
            return Err(usage(
                what,
                format!("the group `{name}` would take the name of an output column"),
            )
            .with_help("rename the group (it becomes a column of every output)"));
        }
    }
    let mut known: Vec<&str> = pattern_groups
        .iter()
        .chain(&table_groups)
        .map(String::as_str)
        .collect();
    known.extend(["individual", "file"]);
    for by in &args.by {
        if !known.contains(&by.as_str()) {
            return Err(usage(
                "--by",
                format!("`{by}` is not a group of the strikes"),
            )
            .with_help(format!(
                "{} (groups are the named groups of `--strike-pattern` and the columns of `--strike-table`)",
                suggest(by, "group", &known)
            )));
        }
    }
    if !(args.min_score.is_finite()) {
        return Err(Failure::fatal(
            &SourceFile::streamed("--min-score"),
            Loc::Unknown,
            "must be a number",
        ));
    }
    let opts = FrameOptions {
        min_score: args.min_score,
        frames_per_strike: args.frames_per_strike.map(|n| n as usize),
        strike_table,
        strike_pattern,
        tps_negative_missing: args.tps_negative_missing,
        tps_landmarks: scheme.tps_landmarks.clone(),
    };
    Ok((scheme, opts, scheme_source))
}

/// Resolves the model: an unknown id lists the known ones (the registry with the run's
/// `--linkage` declarations); a mechanism not turned by an input rotation is refused,
/// naming its driver. A scheme may map several mechanisms (`--model` chooses); only the
/// model's `[map.<id>]` is used.
fn model(
    ctx: &Context,
    args: &KinematicsArgs,
    input: &SchemeInput,
    source: &Arc<SourceFile>,
) -> Result<Option<MechanismModel<'static>>, Failure> {
    let (id, loc, at) = match (&args.model, &input.model) {
        (Some(id), _) => (id.clone(), Loc::Unknown, None),
        (None, Some((id, span))) => (id.clone(), Loc::Span(span.clone()), Some(source)),
        (None, None) => {
            return Ok(None);
        }
    };
    let fail = |m: String| match at {
        Some(src) => Failure::fatal(src, loc.clone(), m),
        None => Failure::fatal(&SourceFile::streamed("--model"), Loc::Unknown, m),
    };
    if input.scheme.four_bar().is_none() {
        return Err(fail(format!(
            "mechanism `{id}` models a strike's four-bar, and the scheme has no `[four_bar]`"
        ))
        .with_help("declare the four-bar's joints in `[four_bar]` (docs/kinematics.md)"));
    }
    let Some(mechanism) = crate::registry::find(ctx.registry, &id) else {
        let ids: Vec<&str> = ctx.registry.iter().map(|m| m.id()).collect();
        let known = crate::registry::known_ids(ctx.registry);
        let hint = match formats::error::closest(&id, ids.iter().copied()) {
            Some(k) => format!("did you mean `{k}`? known mechanisms: {known}"),
            None => format!("known mechanisms: {known}"),
        };
        return Err(fail(format!("unknown mechanism `{id}`")).with_help(format!(
            "{hint}; a linkage declared in a file runs with `--linkage FILE` (docs/oral-hyoid.md)"
        )));
    };
    // The generic four-bar, and a linkage declared to open counterclockwise, count their
    // input counterclockwise in the file's coordinates; every other opens with a positive
    // rotation.
    let counterclockwise = id == crate::registry::DECLARING_ID
        || matches!(
            ctx.declarations.table(&id).and_then(|t| t.get("opening")),
            Some(ParamValue::Text(o)) if o == "counterclockwise"
        );
    let sense = if counterclockwise {
        RotationSense::CounterClockwise
    } else {
        RotationSense::Opening
    };
    // One map for the run, kept as the registry keeps declared linkages.
    let landmarks: &'static [(String, String)] =
        Box::leak(input.map_of(&id).to_vec().into_boxed_slice());
    let refused = |e: ModelError| {
        match (&e, input.maps.iter().find(|m| m.id == id)) {
        (ModelError::UnknownLandmark { landmark, .. }, Some(m)) => {
            let known: Vec<&str> = mechanism
                .landmarks()
                .iter()
                .map(|l| l.name.as_ref())
                .collect();
            Failure::fatal(source, Loc::Span(m.span.clone()), e.to_string())
                .with_help(suggest(landmark, "landmark", &known))
        }
        _ => fail(e.to_string()).with_help(
            "the model turns the mechanism's input by each strike's opening input rotation: choose a rotation-driven mechanism (`jawlink mechanisms`)",
        ),
    }
    };
    MechanismModel::new(mechanism, landmarks, sense)
        .map(Some)
        .map_err(refused)
}

/// Every landmark of the model's mechanism is a landmark of the file (the map's, else its
/// own name): one error for the file, not one per strike.
fn check_model_landmarks(
    source: &Arc<SourceFile>,
    strikes: &formats::frames::Strikes,
    m: &MechanismModel<'_>,
) -> Result<(), Failure> {
    let read: Vec<&ReadStrike> = strikes.iter().flatten().collect();
    let Some(first) = read.first() else {
        return Ok(());
    };
    let has = |l: &str| {
        read.iter()
            .any(|r| r.strike.landmarks().iter().any(|n| n == l))
    };
    let missing: Vec<String> = m
        .mechanism()
        .landmarks()
        .iter()
        .filter(|l| !has(m.frame_landmark(&l.name)))
        .map(|l| match m.frame_landmark(&l.name) {
            f if f == l.name.as_ref() => format!("`{f}`"),
            f => format!("`{f}` (for `{}`)", l.name),
        })
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    let id = m.mechanism().id();
    Err(Failure::fatal(
        source,
        first.loc.clone(),
        format!(
            "mechanism `{id}` needs landmark(s) {} that no strike of this file has",
            missing.join(", ")
        ),
    )
    .with_help(format!(
        "map the mechanism's landmarks to the file's in the scheme's `[map.{id}]` (mechanism landmark = \"file landmark\")"
    )))
}

/// Names a group may not take: the columns and keys of the outputs (`individual` is a
/// group: a pattern's `individual` fills the `individual` column).
fn reserved_columns(scheme: &kinematics::scheme::Scheme) -> Vec<String> {
    let mut out: Vec<String> = [
        "file",
        "strike",
        "frame",
        "frames",
        "measurement",
        "unit",
        "value",
        "first",
        "min",
        "max",
        "range",
        "peak_frame",
        "first_frame",
        "last_frame",
        "warnings",
        "scorer",
        "series",
        "ratios",
        "four_bar",
        "mechanism",
        "mechanism_kt",
        "mechanism_input_rotation_deg",
        "n",
        "mean",
        "sd",
    ]
    .map(str::to_owned)
    .to_vec();
    out.extend(
        out::strike_columns(scheme)
            .into_iter()
            .filter(|c| c != "individual"),
    );
    out
}

/// The scheme checked once against a file's landmarks: a landmark no strike of the file
/// has (a typo in the scheme or the file's header) is one error for the file (exit 2), not
/// one per strike.
fn check_landmarks(
    source: &Arc<SourceFile>,
    strikes: &formats::frames::Strikes,
    scheme: &kinematics::scheme::Scheme,
) -> Result<(), Failure> {
    let read: Vec<&ReadStrike> = strikes.iter().flatten().collect();
    let Some(first) = read.first() else {
        return Ok(());
    };
    let mut has: Vec<&str> = Vec::new();
    for r in &read {
        for l in r.strike.landmarks().iter() {
            if !has.contains(&l.as_str()) {
                has.push(l);
            }
        }
    }
    let missing: Vec<&str> = scheme
        .landmarks()
        .into_iter()
        .filter(|l| !has.contains(l))
        .collect();
    let Some(&lack) = missing.first() else {
        return Ok(());
    };
    let needed_by = |l: &str| {
        scheme
            .measurements()
            .iter()
            .find(|m| m.kind.landmarks().contains(&l))
            .map_or_else(|| "the four-bar".to_owned(), |m| format!("`{}`", m.name))
    };
    let list: Vec<String> = missing
        .iter()
        .map(|l| format!("`{l}` (needed by {})", needed_by(l)))
        .collect();
    let (word, also) = if missing.len() == 1 {
        ("landmark", "")
    } else {
        ("landmarks", " (each checked once for the file)")
    };
    Err(Failure::fatal(
        source,
        first.loc.clone(),
        format!(
            "the scheme names {word} {} that no strike of this file has{also}",
            list.join(", ")
        ),
    )
    .with_help(suggest(lack, "landmark", &has)))
}

/// A measurement error as a failure at the strike, with the closest landmark as help. A
/// landmark the file lacks is said without the strike's name (the failure names it), so
/// that the same lack in every individual of a file is reported once.
fn measure_failure(source: &Arc<SourceFile>, read: &ReadStrike, e: &KinematicsError) -> Failure {
    let id = read.strike.id.clone();
    match e {
        KinematicsError::UnknownLandmark {
            landmark,
            measurement,
            ..
        } => {
            let known: Vec<&str> = read.strike.landmarks().iter().map(String::as_str).collect();
            Failure::new(
                source,
                read.loc.clone(),
                format!("no landmark `{landmark}` (needed by `{measurement}`)"),
            )
            .for_specimen(id)
            .with_help(suggest(landmark, "landmark", &known))
        }
        _ => Failure::new(source, read.loc.clone(), e.to_string()).for_specimen(id),
    }
}

/// Runs `jawlink kinematics`.
pub fn run(ctx: &mut Context, args: &KinematicsArgs) -> Status {
    let (input, opts, scheme_source) = match setup(args) {
        Ok(s) => s,
        Err(f) => {
            ctx.fail(&f);
            return ctx.status;
        }
    };
    let model = match model(ctx, args, &input, &scheme_source) {
        Ok(m) => m,
        Err(f) => {
            ctx.fail(&f);
            return ctx.status;
        }
    };
    let windowing = match windowing(args, &input) {
        Ok(w) => w,
        Err(f) => {
            ctx.fail(&f);
            return ctx.status;
        }
    };
    let mut window_rows: Vec<WindowRow> = Vec::new();
    let scheme = &input.scheme;
    let units = args.units.as_deref().unwrap_or("length");
    let mut failures: Vec<Failure> = Vec::new();
    let mut measured: Vec<Measured> = Vec::new();
    let mut notes: Vec<(String, String)> = Vec::new();
    for path in &args.files {
        let file = match frames::read(path, &opts) {
            Ok(r) => r,
            Err(f) => {
                ctx.fail(&f);
                failures.push(f);
                continue;
            }
        };
        let checked = check_landmarks(&file.source, &file.strikes, scheme).and_then(|()| {
            model.as_ref().map_or(Ok(()), |m| {
                check_model_landmarks(&file.source, &file.strikes, m)
            })
        });
        if let Err(f) = checked {
            ctx.fail(&f);
            failures.push(f);
            continue;
        }
        let mut file_notes = file.notes;
        let strikes = match &windowing {
            Some(w) => cut_windows(
                path,
                file.strikes,
                scheme,
                w,
                &mut window_rows,
                &mut file_notes,
            ),
            None => file.strikes,
        };
        for n in file_notes {
            say!("note: {path}: {n}");
            notes.push((path.clone(), n));
        }
        let source = file.source;
        // `Ok(Err)`: a reading failure (already merged by the reader); `Err`: a measurement
        // failure, merged across the file's strikes when they fail alike (a landmark the
        // file's header lacks fails every individual).
        let results: Vec<Result<Result<Measured, Failure>, Failure>> = strikes
            .into_par_iter()
            .map(|r| {
                let read = match r {
                    Ok(read) => read,
                    Err(f) => return Ok(Err(f)),
                };
                measure(scheme, &read.strike)
                    .map(|mut kinematics| {
                        let input = read
                            .warnings
                            .iter()
                            .map(|w| kinematics::Warning::Input { message: w.clone() });
                        kinematics.warnings.splice(0..0, input);
                        let mechanism = model.as_ref().map(|m| {
                            let (kt, why) = m.compare(&read.strike, &kinematics);
                            if let Some(reason) = why {
                                kinematics.warnings.push(kinematics::Warning::Mechanism {
                                    mechanism: kt.mechanism.clone(),
                                    reason,
                                });
                            }
                            kt
                        });
                        Ok(Measured {
                            file: path.clone(),
                            individual: read.individual.clone(),
                            scorer: read.scorer.clone(),
                            groups: read.groups.clone(),
                            kinematics,
                            mechanism,
                        })
                    })
                    .map_err(|e| measure_failure(&source, &read, &e))
            })
            .collect();
        let results = merge_repeated(results, |f| Some((f.message.clone(), f.help.clone())));
        // Warnings about how the file was read (frame names out of step in a study's every
        // strike) are said for the first few strikes on stderr; the outputs keep them all.
        let mut input_said = 0usize;
        let mut input_unsaid = 0usize;
        for r in results.into_iter().map(|r| r.and_then(|inner| inner)) {
            match r {
                Ok(m) => {
                    let input = m
                        .kinematics
                        .warnings
                        .iter()
                        .any(|w| matches!(w, kinematics::Warning::Input { .. }));
                    let quiet = input && input_said >= INPUT_WARNINGS_SAID;
                    input_said += usize::from(input && !quiet);
                    input_unsaid += usize::from(quiet);
                    for w in &m.kinematics.warnings {
                        if quiet && matches!(w, kinematics::Warning::Input { .. }) {
                            continue;
                        }
                        say!("warning: {path}: strike `{}`: {w}", m.kinematics.id);
                    }
                    measured.push(m);
                }
                Err(f) => {
                    ctx.fail(&f);
                    failures.push(f);
                }
            }
        }
        if input_unsaid > 0 {
            let strikes = if input_unsaid == 1 {
                "strike"
            } else {
                "strikes"
            };
            say!(
                "warning: {path}: {input_unsaid} more {strikes} with such warnings (each strike's `warnings` in the outputs names them)"
            );
        }
    }
    if let Err(f) = check_strikes(&measured, &args.strikes) {
        ctx.fail(&f);
        return ctx.status;
    }
    let by = (!args.by.is_empty()).then(|| out::by_groups(&measured, &args.by));
    let doc = || {
        out::json_document(
            &measured,
            scheme,
            units,
            &failures,
            &notes,
            by.as_ref().map(|rows| (&args.by[..], &rows[..])),
        )
    };
    let stdout = match (&by, args.format) {
        (None, OutputFormat::Table) => out::table(&measured, units).into_bytes(),
        (None, OutputFormat::Csv) => out::summary_csv(&measured, units),
        (Some(rows), OutputFormat::Table) => out::groups_table(&args.by, rows, units).into_bytes(),
        (Some(rows), OutputFormat::Csv) => out::groups_csv(&args.by, rows, units),
        (_, OutputFormat::Json) => doc(),
    };
    let mut lock = io::stdout().lock();
    if let Err(e) = lock.write_all(&stdout).and_then(|()| lock.flush()) {
        ctx.output_error("stdout", &e);
    }
    if let Some(dir) = &args.out {
        let windows = windowing.as_ref().map(|_| windows_csv(&window_rows));
        let groups = by
            .as_ref()
            .map(|rows| out::groups_csv(&args.by, rows, units));
        let written = write_out(dir, &measured, scheme, units, model.is_some(), &doc(), args)
            .and_then(|()| match &windows {
                Some(w) => crate::atomic::write(dir.join("windows.csv"), w),
                None => Ok(()),
            })
            .and_then(|()| match &groups {
                Some(g) => crate::atomic::write(dir.join("groups.csv"), g),
                None => Ok(()),
            });
        if let Err(e) = written {
            ctx.output_error(&dir.display().to_string(), &e);
        }
    }
    ctx.status
}

/// Writes the tables, the JSON document and the figures into `dir`, each atomically;
/// `modelled` when a mechanism models the strikes.
fn write_out(
    dir: &Path,
    measured: &[Measured],
    scheme: &kinematics::scheme::Scheme,
    units: &str,
    modelled: bool,
    json: &[u8],
    args: &KinematicsArgs,
) -> io::Result<()> {
    std::fs::create_dir_all(dir)?;
    crate::atomic::write(dir.join("frames.csv"), &out::frames_csv(measured, units))?;
    crate::atomic::write(dir.join("summary.csv"), &out::summary_csv(measured, units))?;
    crate::atomic::write(
        dir.join("strikes.csv"),
        &out::strikes_csv(measured, scheme, modelled),
    )?;
    crate::atomic::write(dir.join("kinematics.json"), json)?;
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures)?;
    let strikes: Vec<&kinematics::StrikeKinematics> =
        measured.iter().map(|m| &m.kinematics).collect();
    // A strike's group: its values of the --by groups, joined.
    let labels: Vec<String> = measured
        .iter()
        .map(|m| {
            let parts: Vec<&str> = args.by.iter().map(|b| m.group(b).unwrap_or("")).collect();
            if parts.iter().all(|p| p.is_empty()) {
                String::new()
            } else {
                parts.join(" / ")
            }
        })
        .collect();
    let labels: Vec<&str> = labels.iter().map(String::as_str).collect();
    let title = args.by.join(" / ");
    let drawn = drawn_strikes(measured, &args.strikes);
    let fig = figures::KinematicsFigure {
        groups: if args.by.is_empty() { &[] } else { &labels },
        group_title: &title,
        strikes: &drawn,
        axis: args.frame_axis.into(),
        units,
        panels_per_figure: args.panels_per_figure,
    };
    let style = args.figure.style();
    let mut svgs = figures::trace_svgs(&strikes, &fig, &style);
    svgs.extend(figures::rotation_svg(&strikes, &fig, &style));
    for (name, svg) in svgs {
        crate::atomic::write(figures.join(name), svg.as_bytes())?;
    }
    Ok(())
}

/// Indices of the strikes `--strikes` names (checked by [`check_strikes`]).
fn drawn_strikes(measured: &[Measured], names: &[String]) -> Vec<usize> {
    names
        .iter()
        .filter_map(|n| measured.iter().position(|m| m.kinematics.id == *n))
        .collect()
}

/// `--strikes` names only measured strikes: an unknown name is a usage error listing the
/// closest strike names (up to five), else how many strikes there are and a few of them.
fn check_strikes(measured: &[Measured], names: &[String]) -> Result<(), Failure> {
    let known: Vec<&str> = measured.iter().map(|m| m.kinematics.id.as_str()).collect();
    let Some(unknown) = names.iter().find(|n| !known.contains(&n.as_str())) else {
        return Ok(());
    };
    let mut close: Vec<(f64, &str)> = known
        .iter()
        .map(|k| (strsim::jaro_winkler(unknown, k), *k))
        .filter(|(s, _)| *s > 0.7)
        .collect();
    close.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(b.1)));
    let help = if close.is_empty() {
        let few: Vec<&str> = known.iter().take(5).copied().collect();
        format!(
            "{} strikes were measured, such as {}",
            known.len(),
            few.join(", ")
        )
    } else {
        let names: Vec<&str> = close.iter().take(5).map(|c| c.1).collect();
        format!("close names: {}", names.join(", "))
    };
    Err(Failure::fatal(
        &SourceFile::streamed("--strikes"),
        Loc::Unknown,
        format!("no strike `{unknown}` was measured"),
    )
    .with_help(help))
}
