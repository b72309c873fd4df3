//! The lower-jaw lever (`jaw-lever`): closing and opening mechanical advantage, the
//! adductor's effective mechanical advantage and the static bite force through jaw closing
//! (Westneat 1994, Wainwright & Richard 1995, Westneat 2003).

mod mechanics;

use linkage_core::geometry::{Point, deg, rad};
use linkage_core::mechanism::{
    LandmarkDef, Mechanism, MechanismError, ParameterDef, Quantity, Specimen,
};
use linkage_core::report::{Drawing, DrawnPoint, Frame, Report, Segment, SegmentKind};

use crate::error::{OralHyoidError, bad_parameter};
use crate::model::{STEPS_KEY, steps_of};
pub use mechanics::{JawLandmarks, JawPosition, LeverState};

/// The lower jaw as a third-class lever about the quadrate–articular joint, closed by the
/// adductor mandibulae; its leverage is followed from the digitized (closed) position to an
/// open gape.
///
/// Closing MA = closing in-lever / out-lever (|1-2| / |1-4|), opening MA = |1-3| / |1-4|
/// (Westneat 1994; Wainwright & Richard 1995); the closing velocity ratio is 1 / closing MA
/// (the lever's kinematic transmission of tip speed). The adductor pulls along 2 → 5, so its
/// effective MA is its moment arm about 1 over the out-lever (MA · sin of the insertion
/// angle), and the static bite force at the tip, perpendicular to the out-lever, is the
/// adductor force times that EMA (Westneat 2003), at every gape of the range. The opening
/// sense is the one that stretches the adductor, so mirrored specimens agree.
///
/// ```
/// use linkage_core::prelude::*;
/// use oral_hyoid::JawLever;
/// let mut s = Specimen::new("1");
/// for (name, x, y) in [
///     ("quadrate_articular", 0.0, 0.0),
///     ("coronoid_insertion", -0.5, 0.4),
///     ("retroarticular", 0.2, -0.1),
///     ("jaw_tip", -2.0, 0.2),
///     ("adductor_origin", 0.3, 1.2),
/// ] {
///     s.landmarks.insert(name.into(), Point::new(x, y));
/// }
/// let r = JawLever.simulate(&s).unwrap();
/// let ma = r.summary_value("closing_ma").unwrap();
/// assert!((ma - 0.41f64.sqrt() / 4.04f64.sqrt()).abs() < 1e-12);
/// assert!(r.summary_value("closing_ema_closed").unwrap() <= ma);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct JawLever;

/// Registry id of [`JawLever`].
pub const JAW_LEVER_ID: &str = "jaw-lever";

/// Landmarks, numbered in digitizing order.
pub const LANDMARKS: &[LandmarkDef] = &[
    LandmarkDef::new(
        1,
        "quadrate_articular",
        "Quadrate–articular joint: the jaw joint, fulcrum of the lower-jaw lever",
    ),
    LandmarkDef::new(
        2,
        "coronoid_insertion",
        "Insertion of the adductor mandibulae on the coronoid process (closing in-lever)",
    ),
    LandmarkDef::new(
        3,
        "retroarticular",
        "Attachment of the interoperculo-mandibular ligament on the retroarticular process \
         (opening in-lever)",
    ),
    LandmarkDef::new(
        4,
        "jaw_tip",
        "Tip of the lower jaw at the anterior-most tooth (out-lever)",
    ),
    LandmarkDef::new(
        5,
        "adductor_origin",
        "Origin of the adductor mandibulae on the suspensorium (preopercle)",
    ),
];

/// Parameter key of the widest gape, and its default (degrees).
const GAPE_KEY: &str = "gape_deg";
const DEFAULT_GAPE_DEG: f64 = 30.0;
/// Parameter key of the adductor force, and its default (N).
const FORCE_KEY: &str = "adductor_force";
const DEFAULT_FORCE: f64 = 1.0;

/// Parameters with their defaults.
pub const PARAMETERS: &[ParameterDef] = &[
    ParameterDef::number(
        GAPE_KEY,
        DEFAULT_GAPE_DEG,
        "deg",
        "widest gape of the range, from the digitized closed jaw (0 < gape < 180)",
    ),
    ParameterDef::number(
        STEPS_KEY,
        30.0,
        "",
        "number of equal steps of the gape range",
    ),
    ParameterDef::number(
        FORCE_KEY,
        DEFAULT_FORCE,
        "N",
        "adductor mandibulae force along its line of action (≥ 0)",
    ),
];

/// Summary keys.
pub const SUMMARY_QUANTITIES: &[Quantity] = &[
    Quantity::new(
        "closing_ma",
        "1",
        "closing mechanical advantage: closing in-lever / out-lever, |1-2| / |1-4|",
        Some("MA closing"),
    ),
    Quantity::new(
        "opening_ma",
        "1",
        "opening mechanical advantage: opening in-lever / out-lever, |1-3| / |1-4|",
        Some("MA opening"),
    ),
    Quantity::new(
        "closing_velocity_ratio",
        "1",
        "tip speed / insertion speed in closing: 1 / closing MA",
        None,
    ),
    Quantity::new("closing_in_lever", "length", "|1-2|", None),
    Quantity::new("opening_in_lever", "length", "|1-3|", None),
    Quantity::new("out_lever", "length", "|1-4|", None),
    Quantity::new(
        "adductor_insertion_angle_open_deg",
        "deg",
        "angle at 2 between the in-lever 2→1 and the adductor 2→5, at the open gape",
        None,
    ),
    Quantity::new(
        "adductor_insertion_angle_closed_deg",
        "deg",
        "angle at 2 between the in-lever 2→1 and the adductor 2→5, mouth closed",
        None,
    ),
    Quantity::new(
        "closing_ema_open",
        "1",
        "adductor effective MA at the open gape: moment arm about 1 / out-lever",
        Some("EMA"),
    ),
    Quantity::new(
        "closing_ema_closed",
        "1",
        "adductor effective MA with the mouth closed",
        Some("EMA"),
    ),
    Quantity::new(
        "bite_force_open",
        "N",
        "static bite force at the tip, perpendicular to the out-lever, at the open gape",
        None,
    ),
    Quantity::new(
        "bite_force_closed",
        "N",
        "static bite force at the tip, perpendicular to the out-lever, mouth closed",
        None,
    ),
    Quantity::new(
        "adductor_length_closed",
        "length",
        "adductor length |2-5| with the mouth closed",
        None,
    ),
    Quantity::new(
        "adductor_shortening",
        "length",
        "adductor length at the open gape minus closed",
        None,
    ),
    Quantity::new(
        "adductor_strain",
        "1",
        "adductor shortening / its length at the open gape",
        None,
    ),
];

/// Step keys (the first is the driver).
pub const STEP_QUANTITIES: &[Quantity] = &[
    Quantity::new(
        "gape_deg",
        "deg",
        "gape angle from the closed mouth (driver)",
        None,
    ),
    Quantity::new("adductor_length", "length", "adductor length |2-5|", None),
    Quantity::new(
        "adductor_insertion_angle_deg",
        "deg",
        "angle at 2 between 2→1 and 2→5",
        None,
    ),
    Quantity::new(
        "adductor_moment_arm",
        "length",
        "distance from 1 to the adductor's line of action",
        None,
    ),
    Quantity::new("closing_ema", "1", "adductor moment arm / out-lever", None),
    Quantity::new("bite_force", "N", "adductor force × closing EMA", None),
];

impl JawLever {
    fn landmarks_of(specimen: &Specimen) -> Result<JawLandmarks, OralHyoidError> {
        let get = |i: usize| specimen.landmark(&LANDMARKS[i].name);
        Ok(JawLandmarks {
            quadrate_articular: get(0)?,
            coronoid_insertion: get(1)?,
            retroarticular: get(2)?,
            jaw_tip: get(3)?,
            adductor_origin: get(4)?,
        })
    }

    /// The report of `specimen`: with `motion`, every step and the drawing; without, only
    /// the summary ([`Mechanism::summarize`]), from the closed and widest positions alone,
    /// computed as the full run computes them (the same values bit for bit).
    fn run(specimen: &Specimen, motion: bool) -> Result<Report, OralHyoidError> {
        let jaw = Self::landmarks_of(specimen)?;
        let gape_deg = specimen.number_or(GAPE_KEY, DEFAULT_GAPE_DEG)?;
        if !(gape_deg > 0.0 && gape_deg < 180.0) {
            return Err(bad_parameter(
                GAPE_KEY,
                format!("must be between 0 and 180 (exclusive), found {gape_deg}"),
            )
            .into());
        }
        let steps = steps_of(specimen)?;
        let force = specimen.number_or(FORCE_KEY, DEFAULT_FORCE)?;
        if force < 0.0 {
            return Err(bad_parameter(
                FORCE_KEY,
                format!("a muscle pulls: must be ≥ 0, found {force}"),
            )
            .into());
        }
        let sense = jaw.opening_sense()?;
        let mut report = if motion {
            let mut r = Report::with_step_keys(STEP_QUANTITIES.iter().map(|q| q.key.clone()));
            r.steps.reserve_exact(steps + 1);
            r
        } else {
            Report::default()
        };
        // Gape in degrees as the user gave it, so the driver column reads 0, 1, ... exactly.
        let gape_at = |k: usize| gape_deg * (k as f64 / steps as f64);
        // The closed (first) and widest (last) positions, for the summary and the drawing.
        let mut ends = Vec::with_capacity(2);
        if !motion {
            for k in [0, steps] {
                let p = jaw.at_gape(rad(gape_at(k)), sense);
                ends.push((p, jaw.lever(&p)));
            }
        }
        for k in (0..=steps).filter(|_| motion) {
            let p = jaw.at_gape(rad(gape_at(k)), sense);
            let l = jaw.lever(&p);
            if k == 0 || k == steps {
                ends.push((p, l));
            }
            report.push_step([
                gape_at(k),
                l.adductor_length,
                deg(l.insertion_angle),
                l.moment_arm,
                l.effective_mechanical_advantage,
                force * l.effective_mechanical_advantage,
            ]);
        }
        let [(closed_at, closed), (open_at, open)] = [ends[0], ends[ends.len() - 1]];
        let closing_ma = jaw.closing_in_lever() / jaw.out_lever();
        let summary = [
            closing_ma,
            jaw.opening_in_lever() / jaw.out_lever(),
            1.0 / closing_ma,
            jaw.closing_in_lever(),
            jaw.opening_in_lever(),
            jaw.out_lever(),
            deg(open.insertion_angle),
            deg(closed.insertion_angle),
            open.effective_mechanical_advantage,
            closed.effective_mechanical_advantage,
            force * open.effective_mechanical_advantage,
            force * closed.effective_mechanical_advantage,
            closed.adductor_length,
            open.adductor_length - closed.adductor_length,
            (open.adductor_length - closed.adductor_length) / open.adductor_length,
        ];
        report.summary.reserve_exact(summary.len());
        for (q, v) in SUMMARY_QUANTITIES.iter().zip(summary) {
            report.push_summary(q.key.clone(), v);
        }
        if motion {
            report.drawing = Some(Drawing {
                initial: frame(&jaw, &closed_at),
                last: frame(&jaw, &open_at),
            });
        }
        Ok(report)
    }
}

/// The jaw (out-lever and both in-levers), the adductor and the five landmarks.
fn frame(jaw: &JawLandmarks, at: &JawPosition) -> Frame {
    let q = jaw.quadrate_articular;
    let seg = |kind, label: &'static str, from, to| Segment {
        kind,
        label: label.into(),
        from,
        to,
    };
    let points: [Point; 5] = [
        q,
        at.coronoid_insertion,
        at.retroarticular,
        at.jaw_tip,
        jaw.adductor_origin,
    ];
    Frame {
        segments: vec![
            seg(SegmentKind::Bone, "lower jaw", q, at.jaw_tip),
            seg(
                SegmentKind::Bone,
                "coronoid process",
                q,
                at.coronoid_insertion,
            ),
            seg(
                SegmentKind::Bone,
                "retroarticular process",
                q,
                at.retroarticular,
            ),
            seg(
                SegmentKind::Muscle,
                "adductor mandibulae",
                at.coronoid_insertion,
                jaw.adductor_origin,
            ),
        ],
        points: LANDMARKS
            .iter()
            .zip(points)
            .map(|(def, at)| DrawnPoint {
                number: Some(def.number),
                name: def.name.clone(),
                at,
                is_joint: def.number == 1,
            })
            .collect(),
    }
}

impl Mechanism for JawLever {
    fn id(&self) -> &str {
        JAW_LEVER_ID
    }

    fn description(&self) -> &str {
        "Lower-jaw lever about the quadrate–articular joint (Westneat 1994; Wainwright & \
         Richard 1995; Westneat 2003): closing MA = |1-2| / |1-4|, opening MA = |1-3| / |1-4|, \
         closing velocity ratio = 1 / closing MA; the jaw is opened about 1 from the \
         digitized closed position to gape_deg in `steps` steps, and at every gape the \
         adductor mandibulae (2 → 5) has its effective MA (moment arm about 1 / out-lever) \
         and the static bite force at the tip (adductor_force × EMA). Opening is the rotation \
         that stretches the adductor, so mirrored specimens agree."
    }

    fn landmarks(&self) -> &[LandmarkDef] {
        LANDMARKS
    }

    fn parameters(&self) -> &[ParameterDef] {
        PARAMETERS
    }

    fn summary_quantities(&self) -> &[Quantity] {
        SUMMARY_QUANTITIES
    }

    fn step_quantities(&self) -> &[Quantity] {
        STEP_QUANTITIES
    }

    fn simulate(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        Ok(Self::run(specimen, true)?)
    }

    /// The summary from the closed and widest positions only: the steps between them feed
    /// only the step rows and the drawing.
    fn summarize(&self, specimen: &Specimen) -> Result<Report, MechanismError> {
        Ok(Self::run(specimen, false)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use linkage_core::mechanism::ParamValue;

    /// The specimens of a bundled jaw-lever set (landmarks by name, the set's parameters).
    fn specimens(text: &str) -> Vec<Specimen> {
        let doc: toml::Table = text.parse().expect("a fixture");
        let number = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
        let params: Vec<(String, f64)> = doc
            .get("parameters")
            .and_then(toml::Value::as_table)
            .into_iter()
            .flatten()
            .filter_map(|(k, v)| Some((k.clone(), number(v)?)))
            .collect();
        doc["specimens"]
            .as_array()
            .expect("specimens")
            .iter()
            .map(|s| {
                let mut sp = Specimen::new(s["id"].as_str().expect("an id"));
                let own = s.get("parameters").and_then(toml::Value::as_table);
                for (k, v) in params.iter().cloned().chain(
                    own.into_iter()
                        .flatten()
                        .filter_map(|(k, v)| Some((k.clone(), number(v)?))),
                ) {
                    sp.parameters.insert(k, ParamValue::Number(v));
                }
                for (name, xy) in s["landmarks"].as_table().expect("landmarks") {
                    let xy = xy.as_array().expect("[x, y]");
                    let (x, y) = (number(&xy[0]).unwrap(), number(&xy[1]).unwrap());
                    sp.landmarks.insert(name.clone(), Point::new(x, y));
                }
                sp
            })
            .collect()
    }

    /// `summarize` gives `simulate`'s summary and labels bit for bit, and its errors, on
    /// every bundled jaw-lever specimen (the bad one included) at several gapes, step
    /// counts and adductor forces, and on the specimens moved about.
    #[test]
    fn the_summary_alone_is_the_full_run_s_bit_for_bit() {
        let sets = [
            include_str!("../../../../fixtures/specimens/jaw-lever-sciaenops-ocellatus.toml"),
            include_str!("../../../../fixtures/specimens/jaw-lever-cheilinus-chlorourus.toml"),
            include_str!("../../../../fixtures/bad/jaw-lever-adductor-through-joint.toml"),
        ];
        let mut compared = 0;
        let mut failed = 0;
        for text in sets {
            for base in specimens(text) {
                for (gape, steps, force, shift) in [
                    (None, None, None, 0.0),
                    (Some(1e-3), Some(1.0), Some(0.0), 0.37),
                    (Some(45.0), Some(7.0), Some(12.5), -1.3),
                    (Some(179.0), Some(250.0), None, 1e3),
                    (Some(200.0), None, None, 0.0),
                    (None, None, Some(-1.0), 0.0),
                ] {
                    let mut s = base.clone();
                    for (key, v) in [(GAPE_KEY, gape), (STEPS_KEY, steps), (FORCE_KEY, force)] {
                        if let Some(v) = v {
                            s.parameters.insert(key, ParamValue::Number(v));
                        }
                    }
                    for p in s.landmarks.values_mut() {
                        *p = Point::new(p.x + shift, p.y - 0.5 * shift);
                    }
                    let (full, short) = (JawLever.simulate(&s), JawLever.summarize(&s));
                    match (full, short) {
                        (Ok(full), Ok(short)) => {
                            let bits = |r: &Report| -> Vec<(String, u64)> {
                                r.summary
                                    .iter()
                                    .map(|(k, v)| (k.to_string(), v.to_bits()))
                                    .collect()
                            };
                            assert_eq!(bits(&short), bits(&full), "specimen {}", s.id);
                            assert_eq!(short.labels, full.labels, "specimen {}", s.id);
                            assert!(short.steps.is_empty() && short.drawing.is_none());
                            compared += 1;
                        }
                        (Err(a), Err(b)) => {
                            assert_eq!(a.to_string(), b.to_string(), "specimen {}", s.id);
                            failed += 1;
                        }
                        (a, b) => panic!("specimen {}: {a:?} against {b:?}", s.id),
                    }
                }
            }
        }
        assert!(
            compared >= 20 && failed >= 3,
            "{compared} compared, {failed} failed"
        );
    }
}
