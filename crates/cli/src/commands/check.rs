//! `jawlink check`: validate inputs and print every link's and muscle's initial length and
//! direction, read from the report's drawing (so it works for every mechanism); with
//! `--out DIR`, an SVG of each specimen's initial linkage.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::Path;

use linkage_core::geometry::direction;
use linkage_core::report::{Frame, Report, SegmentKind};

use super::{Context, Status};
use crate::cli::CheckArgs;
use crate::naming::UniqueNames;
use crate::pipeline;
use crate::validation::PreparedSet;

/// The initial segments of a report as table lines.
pub fn segment_table(report: &Report, units: &str) -> String {
    let mut s = String::new();
    let Some(drawing) = &report.drawing else {
        s.push_str("  (this mechanism reports no drawing)\n");
        return s;
    };
    let w = drawing
        .initial
        .segments
        .iter()
        .map(|g| g.label.len())
        .max()
        .unwrap_or(0)
        .max(7);
    let length = format!("length_{}", if units.is_empty() { "units" } else { units });
    let lw = length.len().max(10);
    let names = |p| point_name(&drawing.initial, p);
    let nw = drawing
        .initial
        .points
        .iter()
        .map(|p| p.name.len())
        .max()
        .unwrap_or(0)
        .max(4);
    let _ = writeln!(
        s,
        "  {:<w$}  {:<6}  {:<nw$}  {:<nw$}  {length:>lw$}  {:>10}",
        "segment", "kind", "from", "to", "angle_deg"
    );
    for g in &drawing.initial.segments {
        let kind = match g.kind {
            SegmentKind::Fixed => "fixed",
            SegmentKind::Bone => "bone",
            SegmentKind::Muscle => "muscle",
        };
        let v = g.to - g.from;
        let _ = writeln!(
            s,
            "  {:<w$}  {kind:<6}  {:<nw$}  {:<nw$}  {:>lw$.4}  {:>10.2}",
            g.label,
            names(g.from),
            names(g.to),
            v.norm(),
            direction(v).to_degrees(),
        );
    }
    s
}

/// The name of the drawn point at `at`, or `-`.
fn point_name(frame: &Frame, at: linkage_core::geometry::Point) -> &str {
    frame
        .points
        .iter()
        .find(|p| (p.at - at).norm() <= 1e-9 * (1.0 + at.coords.norm()))
        .map_or("-", |p| p.name.as_ref())
}

/// The report with only its initial frame, for the check drawing.
fn initial_only(report: &Report) -> Report {
    let mut r = report.clone();
    if let Some(d) = r.drawing.as_mut() {
        d.last = Frame::default();
    }
    r
}

fn write_svg(
    dir: &Path,
    (set, stem): (&PreparedSet, &str),
    (id, report): (&str, &Report),
    style: &figures::FigureStyle,
    names: &mut UniqueNames,
) -> io::Result<()> {
    let units = set.header.units.as_deref().unwrap_or("");
    let title = format!("specimen {id} (initial), set {stem}");
    let species = set.header.species.as_deref();
    let figure = figures::linkage_svg_mapped(
        &initial_only(report),
        (&title, species),
        units,
        style,
        &super::run::file_landmarks(set),
    );
    if let Some(svg) = figure {
        let name = figures::file_slug(&format!("check-{stem}-{id}"), "check");
        let name = names.claim(&name, ".svg");
        crate::atomic::write(dir.join(name), svg.as_bytes())?;
    }
    Ok(())
}

/// A failed motion still shows the specimen at rest.
const REST: pipeline::Extras<'static> = pipeline::Extras {
    rest: true,
    summary_only: false,
    errors: None,
};

/// Runs `jawlink check`.
pub fn run(ctx: &mut Context, args: &CheckArgs) -> Status {
    let loaded = ctx.load(&args.input);
    let sets = loaded.iter().map(|(s, _)| s);
    let stems = match args.out.as_ref().map(|_| crate::naming::set_stems(sets)) {
        Some(Err(e)) => {
            say!("error: --out: {e}");
            ctx.status.fatal = true;
            return ctx.status;
        }
        Some(Ok(s)) => s,
        None => Vec::new(),
    };
    let mut names = UniqueNames::default();
    if let Some(dir) = &args.out {
        if let Err(e) = std::fs::create_dir_all(dir) {
            ctx.output_error("creating the output directory", &e);
            return ctx.status;
        }
    }
    let bar = pipeline::progress(loaded.iter().map(|(_, s)| s));
    let style = args.figure.style();
    let mut stdout = io::BufWriter::new(io::stdout().lock());
    let mut stdout_ok = true;
    for (i, (set, stream)) in loaded.into_iter().enumerate() {
        let stem = stems.get(i).map_or("", String::as_str);
        let units = set.header.units.clone().unwrap_or_default();
        let result =
            pipeline::process_with(&set, stream, &bar, REST, |outcomes| -> io::Result<()> {
                for o in outcomes {
                    let (status, report) = match (&o.result, &o.rest) {
                        (Ok(r), _) => ("ok", r),
                        (Err(f), Some(rest)) => {
                            ctx.fail(f);
                            ("motion failed (see the error); at rest", rest)
                        }
                        (Err(f), None) => {
                            ctx.fail(f);
                            continue;
                        }
                    };
                    let grashof = report
                        .label("grashof_type")
                        .map(|g| format!(", Grashof type {g}"))
                        .unwrap_or_default();
                    let head = format!(
                        "{}: specimen {} ({}{grashof}): {status}\n",
                        set.label(),
                        o.id,
                        set.mechanism().id()
                    );
                    if stdout_ok {
                        let printed = stdout.write_all(head.as_bytes()).and_then(|()| {
                            stdout.write_all(segment_table(report, &units).as_bytes())
                        });
                        if let Err(e) = printed {
                            // A closed pipe stops the printing, never the figures.
                            stdout_ok = false;
                            ctx.output_error("writing stdout", &e);
                        }
                    }
                    if let Some(dir) = &args.out {
                        write_svg(dir, (&set, stem), (&o.id, report), &style, &mut names)?;
                    }
                }
                Ok(())
            });
        if let Err(e) = result {
            ctx.output_error("writing output", &e);
            return ctx.status;
        }
    }
    bar.finish_and_clear();
    if let Err(e) = stdout.flush() {
        ctx.output_error("writing stdout", &e);
    }
    ctx.status
}
