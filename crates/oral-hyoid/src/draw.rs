//! The linkage drawing of a report: the four links, the muscle driver and the landmarks, at
//! the start and the end of the motion.

use std::borrow::Cow;

use linkage_core::fourbar::Pose;
use linkage_core::report::{Drawing, DrawnPoint, Frame, Segment, SegmentKind};

use crate::model::{FourBarModel, RunView, Shortening};

/// The initial and last frames.
pub(crate) fn drawing(
    model: &FourBarModel,
    run: RunView<'_>,
    first: &Pose,
    last: &Pose,
) -> Drawing {
    Drawing {
        initial: frame(model, &run, first),
        last: frame(model, &run, last),
    }
}

fn frame(model: &FourBarModel, run: &RunView<'_>, pose: &Pose) -> Frame {
    let [p0, a, b, p1] = pose.joints;
    let [input, coupler, output, ground] = &model.links;
    let seg = |kind, label: &Cow<'static, str>, from, to| Segment {
        kind,
        label: label.clone(),
        from,
        to,
    };
    let mut segments = Vec::with_capacity(5);
    segments.push(seg(SegmentKind::Fixed, ground, p1, p0));
    segments.push(seg(SegmentKind::Bone, input, p0, a));
    segments.push(seg(SegmentKind::Bone, coupler, a, b));
    // A shortening output link is a muscle (the sternohyoideus).
    let output_kind = match model.shortening.as_ref().map(|s| &s.kind) {
        Some(Shortening::OutputLink) => SegmentKind::Muscle,
        _ => SegmentKind::Bone,
    };
    segments.push(seg(output_kind, output, b, p1));
    let mut points = Vec::with_capacity(4 + run.tracked.len());
    for (i, at) in pose.joints.iter().enumerate() {
        points.push(DrawnPoint {
            number: Some(i as u32 + 1),
            name: model.joints[i].clone(),
            at: *at,
            is_joint: true,
        });
    }
    if let (Some(m), Some(s)) = (run.muscle, &model.shortening) {
        let insertion = run.fb.position(pose, m.insertion);
        segments.push(seg(SegmentKind::Muscle, &s.label, m.origin, insertion));
        if let Shortening::Muscle {
            origin,
            insertion: name,
            ..
        } = &s.kind
        {
            points.push(landmark(model, origin, m.origin));
            points.push(landmark(model, name, insertion));
        }
    }
    for (p, id) in model.points.iter().zip(run.tracked) {
        points.push(landmark(model, &p.name, run.fb.position(pose, *id)));
    }
    Frame { segments, points }
}

fn landmark(model: &FourBarModel, name: &str, at: linkage_core::geometry::Point) -> DrawnPoint {
    let def = model.landmarks.iter().find(|l| l.name == *name);
    DrawnPoint {
        number: def.map(|l| l.number),
        name: def.map_or_else(|| Cow::Owned(name.to_owned()), |l| l.name.clone()),
        at,
        is_joint: false,
    }
}
