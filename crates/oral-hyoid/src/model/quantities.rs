//! The quantity tables (keys, units, meanings) a model's mechanism describes itself with.

use std::borrow::Cow;

use linkage_core::mechanism::{Key, Quantity};

use super::{FourBarModel, ROTATION_KEY, TRANSMISSION};

impl FourBarModel {
    /// Fills `summary` and `steps` from the reported links, driver and points.
    pub fn with_quantities(mut self) -> Self {
        let mut summary = Vec::new();
        let headline = &self.reported[0];
        if self.headline_alias {
            summary.push(q(
                "kt",
                "1",
                format!(
                    "headline KT: finite KT of the {} ({})",
                    words(&headline.name),
                    headline.kt
                ),
            ));
            summary.push(q(
                "kt_instantaneous_start",
                "1",
                format!(
                    "instantaneous KT of the {} at the start",
                    words(&headline.name)
                ),
            ));
            summary.push(q(
                "kt_instantaneous_end",
                "1",
                format!(
                    "instantaneous KT of the {} at the end",
                    words(&headline.name)
                ),
            ));
        }
        summary.push(q(
            ROTATION_KEY,
            "deg",
            format!(
                "rotation of the {} (input), opening positive",
                words(&self.links[0])
            ),
        ));
        let mut steps = Vec::new();
        match &self.shortening {
            None => steps.push(q(
                ROTATION_KEY,
                "deg",
                format!("rotation of the {} (driver)", words(&self.links[0])),
            )),
            Some(s) => {
                steps.push(q(
                    s.percent_key.clone(),
                    "percent",
                    format!(
                        "shortening of the {} (driver), percent of its resting length",
                        words(&s.label)
                    ),
                ));
                steps.push(q(
                    ROTATION_KEY,
                    "deg",
                    format!("rotation of the {} (input)", words(&self.links[0])),
                ));
            }
        }
        for r in &self.reported {
            // " relative to …" when a parameter chooses the frame of this link's rotation.
            let frame =
                self.frame
                    .as_ref()
                    .filter(|f| f.link == r.link)
                    .map_or(String::new(), |f| {
                        format!(
                            " relative to the frame `{}` names ({})",
                            f.parameter,
                            f.options
                                .iter()
                                .enumerate()
                                .map(|(i, (n, _, w))| format!(
                                    "{n}{}: the {w}",
                                    if i == 0 { ", the default" } else { "" }
                                ))
                                .collect::<Vec<_>>()
                                .join("; ")
                        )
                    });
            summary.push(q(
                r.rotation.clone(),
                "deg",
                format!(
                    "rotation of the {}{frame}, in the input's opening sense",
                    words(&r.name)
                ),
            ));
            summary.push(Quantity {
                // The literature's name ("maxillary KT", Westneat 1990), for axes and tables.
                paper_label: Some(Cow::Owned(kt_label(&r.kt))),
                ..q(
                    r.kt.clone(),
                    "1",
                    format!(
                        "finite KT: rotation of the {}{frame} / rotation of the {}",
                        words(&r.name),
                        words(&self.links[0])
                    ),
                )
            });
            summary.push(q(
                r.kt_start.clone(),
                "1",
                format!("instantaneous KT of the {} at the start", words(&r.name)),
            ));
            summary.push(q(
                r.kt_end.clone(),
                "1",
                format!("instantaneous KT of the {} at the end", words(&r.name)),
            ));
            steps.push(q(
                r.rotation.clone(),
                "deg",
                format!("cumulative rotation of the {}", words(&r.name)),
            ));
            steps.push(q(
                r.kt_step.clone(),
                "1",
                format!("instantaneous KT of the {}", words(&r.name)),
            ));
        }
        summary.push(q(
            "transmission_angle_initial_deg",
            "deg",
            "angle between coupler and output at the start".into(),
        ));
        summary.push(q(
            "transmission_angle_end_deg",
            "deg",
            "angle between coupler and output at the end".into(),
        ));
        steps.push(q(
            TRANSMISSION,
            "deg",
            "angle between coupler and output (90° best, 0°/180° toggle)".into(),
        ));
        if let Some(s) = &self.shortening {
            steps.push(q(
                s.length_key.clone(),
                "length",
                format!("length of the {}", words(&s.label)),
            ));
        }
        let joint_words = [
            "the input pivot (ground on input)",
            "the input-coupler joint (input on coupler)",
            "the coupler-output joint (coupler on output)",
            "the output pivot (ground on output)",
        ];
        for (j, w) in self.joints.iter().zip(joint_words) {
            for when in ["initial", "end"] {
                let at = if when == "initial" { "start" } else { "end" };
                summary.push(q(
                    format!("joint_force_{j}_{when}"),
                    "N/N",
                    format!(
                        "joint reaction force at {w}, at the {at}, per N of output load (1 N across the output link at the coupler-output joint, resisting the motion); joint_reactions = ends or steps"
                    ),
                ));
                summary.push(q(
                    format!("joint_force_{j}_direction_{when}_deg"),
                    "deg",
                    format!(
                        "direction of that force at the {at}, degrees from the fixed link (input pivot to output pivot), positive in the opening sense"
                    ),
                ));
            }
            steps.push(q(
                format!("joint_force_{j}"),
                "N/N",
                format!(
                    "joint reaction force at {w} per N of output load (joint_reactions = steps)"
                ),
            ));
            steps.push(q(
                format!("joint_force_{j}_direction_deg"),
                "deg",
                format!("direction of the joint force at {w} from the fixed link, opening sense positive (joint_reactions = steps)"),
            ));
        }
        for when in ["initial", "end"] {
            summary.push(q(
                format!("input_force_{when}"),
                "N/N",
                format!(
                    "balancing input torque over the input link's length at the {}, per N of output load (virtual work: equals |output KT| x output length / input length)",
                    if when == "initial" { "start" } else { "end" }
                ),
            ));
        }
        for p in &self.points {
            summary.push(q(
                p.displacement.clone(),
                "length",
                format!("displacement of {} over the motion", p.name),
            ));
        }
        let link_words = ["input link", "coupler", "output link", "fixed link"];
        for (link, role) in self.links.iter().zip(link_words) {
            summary.push(q(
                link_length_key(link),
                "length",
                format!(
                    "length of the {} ({role}), joint to joint at rest",
                    words(link)
                ),
            ));
        }
        summary.push(q(
            DIAGONAL_KEY,
            "length",
            "distance from the input-coupler joint to the output pivot at rest (the diagonal of the published KT formula)".into(),
        ));
        summary.push(Quantity {
            key: Cow::Borrowed("grashof_type"),
            unit: Cow::Borrowed(""),
            meaning: Cow::Borrowed("Grashof class of the link lengths (label)"),
            paper_label: None,
        });
        if let Some(f) = &self.frame {
            summary.push(q(
                f.parameter.clone(),
                "",
                format!(
                    "the frame of the {} rotation and KT used (label: the parameter's value)",
                    words(
                        &self
                            .reported
                            .iter()
                            .find(|r| r.link == f.link)
                            .map_or("link".into(), |r| r.name.to_string())
                    )
                ),
            ));
        }
        self.outputs = super::layout::layout(&self, &summary);
        self.summary = summary;
        self.steps = steps;
        self
    }
}

/// Summary key of a link's length at rest: `opercle` → `opercle_length` (the anatomical
/// name of a parameter table's column for it). Made once per model and borrowed by every
/// report ([`link_lengths_at`]): a model lives for the run (presets for the process), and an
/// owned key would be one allocation per key per specimen.
fn link_length_key(link: &str) -> Key {
    Cow::Borrowed(Box::leak(format!("{link}_length").into_boxed_str()))
}

/// Where the link-length keys start in `summary` (a model's quantities): the four before
/// [`DIAGONAL_KEY`], input, coupler, output, fixed.
pub(crate) fn link_lengths_at(summary: &[Quantity]) -> Option<usize> {
    summary
        .iter()
        .position(|q| q.key == DIAGONAL_KEY)?
        .checked_sub(4)
}

/// Summary key of the diagonal at rest, as the parameter of the same name.
pub(crate) const DIAGONAL_KEY: &str = "diagonal";

fn q(key: impl Into<Key>, unit: &'static str, meaning: String) -> Quantity {
    Quantity {
        key: key.into(),
        unit: Cow::Borrowed(unit),
        meaning: Cow::Owned(meaning),
        paper_label: None,
    }
}

/// The name of a finite-KT key in words: `maxillary_kt` → "Maxillary KT", `kt` → "KT".
fn kt_label(key: &str) -> String {
    let stem = key.strip_suffix("kt").unwrap_or(key).trim_end_matches('_');
    let mut words = words(stem);
    if let Some(first) = words.get_mut(..1) {
        first.make_ascii_uppercase();
    }
    if words.is_empty() {
        "KT".to_owned()
    } else {
        format!("{words} KT")
    }
}

/// A snake-case name in words (`lower_jaw` → `lower jaw`), for meanings.
fn words(name: &str) -> String {
    name.replace('_', " ")
}

#[cfg(test)]
mod tests {
    use super::kt_label;

    #[test]
    fn kt_keys_read_as_the_literature_names_them() {
        assert_eq!(kt_label("maxillary_kt"), "Maxillary KT");
        assert_eq!(kt_label("opercular_kt"), "Opercular KT");
        assert_eq!(kt_label("lower_jaw_kt"), "Lower jaw KT");
        assert_eq!(kt_label("kt"), "KT");
    }
}
