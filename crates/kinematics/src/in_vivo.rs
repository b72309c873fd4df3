//! The four-bar in vivo: link lengths and their rigidity across frames, input and output
//! rotations relative to the ground link from the first frame, in-vivo KT, and the model KT
//! of the first frame's geometry for the same input rotation.

use linkage_core::fourbar::{AssemblyMode, FourBar, Link};
use linkage_core::geometry::{Point, cross, signed_angle};

use crate::Warning;
use crate::error::KinematicsError;
use crate::measure::{Series, index, unwrap};
use crate::scheme::{FourBarJoints, KtLink, Unit};
use crate::strike::Strike;
use crate::summary::{matched_range_ratio, mean_sd, ols_slope};

/// Names of the series a four-bar adds to a strike (rotations in radians, lengths in the
/// file's unit), in output order.
pub const FOUR_BAR_SERIES: [&str; 7] = [
    "input_rotation",
    "coupler_rotation",
    "output_rotation",
    "ground_length",
    "input_length",
    "coupler_length",
    "output_length",
];

/// The rigidity check of one link: its length across the frames where both its joints are
/// present.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkRigidity {
    /// Which link.
    pub link: Link,
    /// Mean length.
    pub mean: Option<f64>,
    /// Coefficient of variation: sample SD over mean (needs two frames).
    pub cv: Option<f64>,
    /// Frames measured.
    pub frames: usize,
}

/// The four-bar of one strike, in vivo and modelled.
#[derive(Debug, Clone, PartialEq)]
pub struct InVivoFourBar {
    /// The first frame's assembly mode; rotations are counted counterclockwise positive for
    /// a left-assembled linkage and clockwise positive for a right-assembled one, so a
    /// mirrored specimen gives the same values. `None` when the first frame lacks a joint or
    /// is at toggle (rotations then counterclockwise).
    pub mode: Option<AssemblyMode>,
    /// The link whose rotation over the input's is the KT (the scheme's choice).
    pub kt_link: KtLink,
    /// Rigidity of the ground, input, coupler and output links.
    pub rigidity: [LinkRigidity; 4],
    /// In-vivo KT as the ratio of ranges: range of the KT link's rotation (the scheme's
    /// `kt_link`: output or coupler) over range of the input rotation across the frames
    /// where both exist (always ≥ 0).
    pub kt_range: Option<f64>,
    /// In-vivo KT as the least-squares slope (with intercept) of the KT link's rotation on
    /// the input rotation over the opening phase.
    pub kt_slope: Option<f64>,
    /// Last frame (number) of the opening phase: the frame of peak input rotation (the
    /// largest absolute input rotation from the first frame, the first such frame on ties).
    pub opening_end_frame: Option<i64>,
    /// Frames of the opening phase with both rotations present (used by `kt_slope`).
    pub opening_frames: usize,
    /// Input rotation at the end of the opening phase (radians, in the sense of `mode`).
    pub opening_input_rotation: Option<f64>,
    /// The KT link's rotation in the first frame's linkage (rigid, ground fixed) when its
    /// input is turned by `opening_input_rotation` (radians, in the sense of `mode`).
    pub model_output_rotation: Option<f64>,
    /// Model KT: `model_output_rotation / opening_input_rotation` (linkage_core's finite KT
    /// of a closed-form sweep in steps of at most 1°).
    pub model_kt: Option<f64>,
}

const LINKS: [Link; 4] = [Link::Ground, Link::Input, Link::Coupler, Link::Output];

/// Follows the four-bar through the strike; appends its series to `series` and its
/// warnings to `warnings`.
pub(crate) fn four_bar(
    strike: &Strike,
    joints: &FourBarJoints,
    rigidity_cv: f64,
    series: &mut Vec<Series>,
    warnings: &mut Vec<Warning>,
) -> Result<InVivoFourBar, KinematicsError> {
    let names = joints.names();
    let mut idx = [0usize; 4];
    for (slot, name) in idx.iter_mut().zip(names) {
        *slot = index(strike, name, "four_bar")?;
    }
    let n = strike.frame_count();
    let frames = strike.frames();
    let at = |f: usize| idx.map(|i| strike.point(f, i));
    // Links as (from, to) joint positions in loop order: ground p0->p1, input p0->a,
    // coupler a->b, output p1->b.
    const ENDS: [(usize, usize); 4] = [(0, 3), (0, 1), (1, 2), (3, 2)];
    let mut lengths: [Vec<Option<f64>>; 4] = Default::default();
    let mut relative: [Vec<Option<f64>>; 3] = Default::default();
    for f in 0..n {
        let j = at(f);
        let vec = |(s, e): (usize, usize)| Some(j[e]? - j[s]?).filter(|v| v.x != 0.0 || v.y != 0.0);
        for (k, ends) in ENDS.iter().enumerate() {
            lengths[k].push(vec(*ends).map(|v| v.norm()));
        }
        let ground = vec(ENDS[0]);
        for (r, link) in [1, 2, 3].into_iter().enumerate() {
            relative[r].push(ground.zip(vec(ENDS[link])).map(|(g, l)| signed_angle(g, l)));
        }
    }
    let first = at(0);
    let missing: Vec<String> = names
        .iter()
        .zip(first)
        .filter(|(_, p)| p.is_none())
        .map(|(name, _)| (*name).to_owned())
        .collect();
    let mode = match first {
        [Some(_), Some(a), Some(b), Some(q)] => {
            let side = cross(q - a, b - a);
            (side != 0.0).then_some(if side > 0.0 {
                AssemblyMode::Left
            } else {
                AssemblyMode::Right
            })
        }
        _ => None,
    };
    let sense = sense(mode);
    // Raw (counterclockwise) rotations from the first frame, relative to the ground link.
    let rotations: [Vec<Option<f64>>; 3] = relative.map(|rel| {
        let Some(start) = rel.first().copied().flatten() else {
            return vec![None; n];
        };
        let mut r: Vec<Option<f64>> = rel.iter().map(|v| v.map(|v| v - start)).collect();
        unwrap(&mut r);
        r
    });
    if !missing.is_empty() {
        warnings.push(Warning::FirstFrameIncomplete { landmarks: missing });
    }
    let rigidity = std::array::from_fn(|k| {
        let (mean, sd, count) = mean_sd(&lengths[k]);
        let cv = mean.zip(sd).and_then(|(m, s)| (m > 0.0).then(|| s / m));
        LinkRigidity {
            link: LINKS[k],
            mean,
            cv,
            frames: count,
        }
    });
    for r in &rigidity {
        if let Some(cv) = r.cv.filter(|&cv| cv > rigidity_cv) {
            warnings.push(Warning::NotRigid {
                link: r.link,
                cv,
                threshold: rigidity_cv,
            });
        }
    }
    // `+ 0.0` turns the -0.0 of a mirrored first frame into 0.
    let oriented = |v: &[Option<f64>]| v.iter().map(|r| r.map(|r| sense * r + 0.0)).collect();
    let rotation = |k: usize| {
        Series::new(
            FOUR_BAR_SERIES[k],
            Unit::Angle,
            oriented(&rotations[k]),
            frames,
        )
    };
    let (input, coupler, output) = (rotation(0), rotation(1), rotation(2));
    let kt = match joints.kt_link {
        KtLink::Coupler => 1,
        KtLink::Output => 2,
    };
    let kt_series = [&coupler, &output][kt - 1];
    let (kt_range, left_out) = matched_range_ratio(&kt_series.values, &input.values, frames);
    if !left_out.is_empty() {
        warnings.push(Warning::UnmatchedFrames {
            ratio: "kt_range".to_owned(),
            numerator: kt_series.name.clone(),
            denominator: input.name.clone(),
            frames: left_out,
        });
    }
    let end = input
        .summary
        .peak_index
        .filter(|&e| e > 0 && input.values[e] != Some(0.0));
    let pairs: Vec<(f64, f64)> = end.map_or_else(Vec::new, |e| {
        (0..=e)
            .filter_map(|f| rotations[0][f].zip(rotations[kt][f]))
            .collect()
    });
    let kt_slope = ols_slope(&pairs);
    let turn = end.and_then(|e| rotations[0][e]);
    if turn.is_none() && !rotations[0].iter().all(Option::is_none) {
        warnings.push(Warning::NoOpening);
    }
    let mut model_output_rotation = None;
    let mut model_kt = None;
    if let ([Some(p0), Some(a), Some(b), Some(q)], Some(turn)) = (first, turn) {
        match model(p0, a, b, q, turn, joints.kt_link) {
            Ok(out) => {
                model_output_rotation = Some(sense * out);
                model_kt = Some(out / turn).filter(|k| k.is_finite());
            }
            Err(e) => warnings.push(Warning::Model {
                reason: e.to_string(),
            }),
        }
    }
    series.push(input);
    series.push(coupler);
    series.push(output);
    for (k, values) in lengths.into_iter().enumerate() {
        series.push(Series::new(
            FOUR_BAR_SERIES[3 + k],
            Unit::Length,
            values,
            frames,
        ));
    }
    Ok(InVivoFourBar {
        mode,
        kt_link: joints.kt_link,
        rigidity,
        kt_range,
        kt_slope,
        opening_end_frame: end.map(|e| frames[e]),
        opening_frames: pairs.len(),
        opening_input_rotation: turn.map(|t| sense * t),
        model_output_rotation,
        model_kt,
    })
}

/// The sign that turns a counterclockwise rotation into one in the sense of `mode`
/// (clockwise positive for a right-assembled linkage), and back.
pub(crate) fn sense(mode: Option<AssemblyMode>) -> f64 {
    if mode == Some(AssemblyMode::Right) {
        -1.0
    } else {
        1.0
    }
}

/// Rotation (radians, counterclockwise) of the KT link of the rigid linkage of these joints
/// when its input turns by `turn` from them.
fn model(
    p0: Point,
    a: Point,
    b: Point,
    q: Point,
    turn: f64,
    link: KtLink,
) -> Result<f64, linkage_core::error::LinkageError> {
    let fb = FourBar::from_joints(p0, a, b, q)?;
    let steps = turn.abs().to_degrees().ceil().max(1.0) as usize;
    let total = fb.sweep_total_rotations(turn, steps)?;
    Ok(match link {
        KtLink::Coupler => total.coupler,
        KtLink::Output => total.output,
    })
}
