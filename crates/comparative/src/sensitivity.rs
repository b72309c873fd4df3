//! Sensitivity of KT to link lengths: the elasticity ∂ln KT/∂ln L, the percentage change of
//! KT per percent change of one link with the others and the starting input angle held.
//! It says which link drives a specimen's KT (Alfaro, Bolnick & Wainwright 2004, Evolution
//! 58:495: many-to-one mapping of four-bar lengths onto KT).
//!
//! Two ways: [`instantaneous_kt_elasticities`] differentiates the velocity ratio of the
//! four-bar analytically; [`checked_elasticity`] takes central differences in ln L at two
//! step sizes and reports their difference, for the finite KT of a motion and for any
//! mechanism's summary key through its length parameters ([`parameter_elasticities`]).

use linkage_core::error::LinkageError;
use linkage_core::fourbar::{AssemblyMode, FourBar, Link, LinkLengths};
use linkage_core::geometry::cross;
use linkage_core::geometry::{Point, Vector};
use linkage_core::mechanism::{Mechanism, ParamValue, Specimen};

/// Why an elasticity cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensitivityError {
    /// The linkage cannot be built or driven at the lengths (or slightly changed lengths)
    /// asked for: it sits at or next to a limit position.
    #[error(transparent)]
    Linkage(#[from] LinkageError),
    /// KT is zero or changes sign within the step: its logarithm is undefined.
    #[error("KT is zero or changes sign: its elasticity is undefined")]
    ZeroKt,
}

/// Link order of the elasticity arrays: ground, input, coupler, output.
pub const LINKS: [Link; 4] = [Link::Ground, Link::Input, Link::Coupler, Link::Output];

fn with_length(l: LinkLengths, link: Link, value: f64) -> LinkLengths {
    let mut l = l;
    match link {
        Link::Ground => l.ground = value,
        Link::Input => l.input = value,
        Link::Coupler => l.coupler = value,
        Link::Output => l.output = value,
    }
    l
}

fn length_of(l: &LinkLengths, link: Link) -> f64 {
    match link {
        Link::Ground => l.ground,
        Link::Input => l.input,
        Link::Coupler => l.coupler,
        Link::Output => l.output,
    }
}

/// The output link's instantaneous KT (ω_output/ω_input) at the start and its analytic
/// elasticities to the four link lengths `[ground, input, coupler, output]`, with the
/// starting input angle (from the ground line) and the assembly mode held.
///
/// KT = (a × c)/(o × c) with a, c, o the input, coupler and output link vectors (the velocity
/// loop ω_i a⊥ + ω_c c⊥ = ω_o o⊥ dotted with c); the coupler–output joint B moves with the
/// lengths as c·dB = L_c dL_c + c·dA and o·dB = L_o dL_o + o·dP₁ (the two circles it lies on).
///
/// ```
/// use comparative::sensitivity::instantaneous_kt_elasticities;
/// use linkage_core::fourbar::{AssemblyMode, LinkLengths};
/// let l = LinkLengths { ground: 4.0, input: 1.0, coupler: 3.5, output: 3.0 };
/// let (kt, e) = instantaneous_kt_elasticities(l, 1.0, AssemblyMode::Left).unwrap();
/// assert!(kt > 0.0);
/// // KT is homogeneous of degree 0 in the lengths: the elasticities sum to zero.
/// assert!(e.iter().sum::<f64>().abs() < 1e-9);
/// ```
pub fn instantaneous_kt_elasticities(
    lengths: LinkLengths,
    input_angle: f64,
    mode: AssemblyMode,
) -> Result<(f64, [f64; 4]), SensitivityError> {
    let fb = FourBar::from_lengths(lengths, input_angle, mode)?;
    let [p0, a_pt, b_pt, p1] = fb.start_pose().joints;
    let (a, c, o) = (a_pt - p0, b_pt - a_pt, b_pt - p1);
    let (n, d) = (cross(a, c), cross(o, c));
    if d.abs() < 1e-300 {
        return Err(LinkageError::Toggle {
            input_angle_deg: input_angle.to_degrees(),
        }
        .into());
    }
    let kt = n / d;
    if kt == 0.0 {
        return Err(SensitivityError::ZeroKt);
    }
    // Ground along the frame's +x from the input pivot, as from_lengths builds it.
    let ground_dir = (p1 - p0) * (1.0 / lengths.ground);
    let input_dir = a * (1.0 / lengths.input);
    let det = cross(c, o);
    let mut e = [0.0; 4];
    for (slot, link) in e.iter_mut().zip(LINKS) {
        let unit = |l: Link| if l == link { 1.0 } else { 0.0 };
        let d_a = input_dir * unit(Link::Input);
        let d_p1 = ground_dir * unit(Link::Ground);
        // Solve [c; o] dB = r by Cramer's rule.
        let r1 = lengths.coupler * unit(Link::Coupler) + c.dot(&d_a);
        let r2 = lengths.output * unit(Link::Output) + o.dot(&d_p1);
        let d_b = Vector::new((r1 * o.y - r2 * c.y) / det, (c.x * r2 - o.x * r1) / det);
        let (da, dc, d_o) = (d_a, d_b - d_a, d_b - d_p1);
        let dn = cross(da, c) + cross(a, dc);
        let dd = cross(d_o, c) + cross(o, dc);
        let dkt = (dn * d - n * dd) / (d * d);
        *slot = length_of(&lengths, link) * dkt / kt;
    }
    Ok((kt, e))
}

/// An elasticity from central differences, with its check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elasticity {
    /// ∂ln y/∂ln L, Richardson-extrapolated from the two step sizes.
    pub value: f64,
    /// |difference between the central differences at steps h and h/2|: a value much
    /// smaller than `value` means the difference quotient has converged.
    pub discrepancy: f64,
}

/// Step in ln L of [`checked_elasticity`].
pub const LOG_STEP: f64 = 1e-3;

/// ∂ln|f|/∂ln x at `x` by central differences in ln x at steps h = [`LOG_STEP`] and h/2,
/// Richardson-extrapolated: e = (4·e_{h/2} − e_h)/3.
///
/// ```
/// use comparative::sensitivity::checked_elasticity;
/// let e = checked_elasticity(2.0, |x| Ok::<_, ()>(3.0 * x.powi(3))).unwrap().unwrap();
/// assert!((e.value - 3.0).abs() < 1e-9);
/// ```
pub fn checked_elasticity<E>(
    x: f64,
    mut f: impl FnMut(f64) -> Result<f64, E>,
) -> Result<Option<Elasticity>, E> {
    let mut central = |h: f64| -> Result<Option<f64>, E> {
        let (up, down) = (f(x * h.exp())?, f(x * (-h).exp())?);
        Ok((up * down > 0.0).then(|| (up.abs().ln() - down.abs().ln()) / (2.0 * h)))
    };
    let (Some(e1), Some(e2)) = (central(LOG_STEP)?, central(LOG_STEP / 2.0)?) else {
        return Ok(None);
    };
    Ok(Some(Elasticity {
        value: (4.0 * e2 - e1) / 3.0,
        discrepancy: (e1 - e2).abs(),
    }))
}

/// Elasticities of the finite KT of `link` (its rotation / the input's over a rotation of
/// the input by `rotation` radians in `steps` steps) to `[ground, input, coupler, output]`,
/// by [`checked_elasticity`].
pub fn finite_kt_elasticities(
    lengths: LinkLengths,
    input_angle: f64,
    mode: AssemblyMode,
    rotation: f64,
    steps: usize,
    link: Link,
) -> Result<[Elasticity; 4], SensitivityError> {
    let kt = |l: LinkLengths| -> Result<f64, SensitivityError> {
        let fb = FourBar::from_lengths(l, input_angle, mode)?;
        let total = fb.sweep_total_rotations(rotation, steps)?;
        Ok(total.of(link) / total.input)
    };
    let mut out = [Elasticity {
        value: 0.0,
        discrepancy: 0.0,
    }; 4];
    for (slot, which) in out.iter_mut().zip(LINKS) {
        let x = length_of(&lengths, which);
        *slot = checked_elasticity(x, |v| kt(with_length(lengths, which, v)))?
            .ok_or(SensitivityError::ZeroKt)?;
    }
    Ok(out)
}

/// The elasticity of one summary key to one length parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterElasticity {
    /// Parameter key (a link length: a length unit, [`linkage_core::mechanism::is_length_unit`]).
    pub parameter: String,
    /// The elasticity, or `None` when the key is absent, zero or changes sign nearby or the
    /// changed specimen does not simulate.
    pub elasticity: Option<Elasticity>,
}

/// Elasticities of summary `key` to every length parameter (a length unit, [`linkage_core::mechanism::is_length_unit`]) that the
/// specimen gives as a non-zero number, through any mechanism: for specimens given by link
/// lengths, this is which link drives their KT.
pub fn parameter_elasticities(
    mechanism: &dyn Mechanism,
    specimen: &Specimen,
    key: &str,
) -> Vec<ParameterElasticity> {
    let mut out = Vec::new();
    for def in mechanism.parameters() {
        if !linkage_core::mechanism::is_length_unit(&def.unit) {
            continue;
        }
        let Some(ParamValue::Number(x)) = specimen.parameters.get(def.key.as_ref()) else {
            continue;
        };
        if *x == 0.0 {
            continue;
        }
        let mut work = specimen.clone();
        let elasticity = checked_elasticity(*x, |v| {
            work.parameters
                .insert(def.key.to_string(), ParamValue::Number(v));
            mechanism
                .simulate(&work)
                .ok()
                .and_then(|r| r.summary_value(key))
                .ok_or(())
        })
        .ok()
        .flatten();
        out.push(ParameterElasticity {
            parameter: def.key.to_string(),
            elasticity,
        });
    }
    out
}

/// Link lengths and starting input angle (from the ground line, radians) of a four-bar
/// digitized as its joints in loop order from the input pivot, with its assembly mode: what
/// the functions above take for a landmark specimen.
pub fn lengths_of_joints(
    joints: [Point; 4],
) -> Result<(LinkLengths, f64, AssemblyMode), SensitivityError> {
    let fb = FourBar::from_joints(joints[0], joints[1], joints[2], joints[3])?;
    let [p0, a, _, p1] = fb.start_pose().joints;
    let (g, i) = (p1 - p0, a - p0);
    Ok((fb.lengths(), cross(g, i).atan2(g.dot(&i)), fb.mode()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use oral_hyoid::GenericFourBar;

    fn crank_rocker() -> (LinkLengths, f64) {
        let ([g, i, c, o], angle) = jawlink_fixtures::four_bars::CRANK_ROCKER;
        (
            LinkLengths {
                ground: g,
                input: i,
                coupler: c,
                output: o,
            },
            angle,
        )
    }

    #[test]
    fn analytic_elasticities_match_checked_central_differences() {
        for (lengths, angle) in [crank_rocker(), {
            let ([g, i, c, o], a) = jawlink_fixtures::four_bars::DOUBLE_ROCKER;
            (
                LinkLengths {
                    ground: g,
                    input: i,
                    coupler: c,
                    output: o,
                },
                a,
            )
        }] {
            for mode in [AssemblyMode::Left, AssemblyMode::Right] {
                let Ok((kt, analytic)) = instantaneous_kt_elasticities(lengths, angle, mode) else {
                    continue;
                };
                let kt_of = |l: LinkLengths| -> Result<f64, SensitivityError> {
                    let fb = FourBar::from_lengths(l, angle, mode)?;
                    Ok(fb.instantaneous_kt(&fb.start_pose(), Link::Output)?)
                };
                assert!((kt_of(lengths).unwrap() - kt).abs() < 1e-12);
                for (k, link) in LINKS.into_iter().enumerate() {
                    let x = length_of(&lengths, link);
                    let e = checked_elasticity(x, |v| kt_of(with_length(lengths, link, v)))
                        .unwrap()
                        .unwrap();
                    assert!(
                        e.discrepancy < 1e-3 * (1.0 + e.value.abs()),
                        "{mode:?} {link:?}: {e:?} against {}",
                        analytic[k]
                    );
                    assert!(
                        (e.value - analytic[k]).abs() < 1e-6 * (1.0 + analytic[k].abs()),
                        "{mode:?} {link:?}: analytic {} numeric {}",
                        analytic[k],
                        e.value
                    );
                }
                assert!(analytic.iter().sum::<f64>().abs() < 1e-9);
            }
        }
    }

    #[test]
    fn finite_kt_elasticities_are_scale_free_and_match_the_mechanism() {
        let (lengths, angle) = crank_rocker();
        let e = finite_kt_elasticities(
            lengths,
            angle,
            AssemblyMode::Left,
            30f64.to_radians(),
            30,
            Link::Output,
        )
        .unwrap();
        // Scaling every link leaves KT unchanged (Euler: the elasticities sum to 0).
        assert!(e.iter().map(|x| x.value).sum::<f64>().abs() < 1e-6);
        assert!(e.iter().all(|x| x.discrepancy < 1e-4));
        // The same through the generic mechanism's length parameters.
        let mut s = Specimen::new("crank-rocker");
        for (k, v) in [
            ("ground_length", lengths.ground),
            ("input_length", lengths.input),
            ("coupler_length", lengths.coupler),
            ("output_length", lengths.output),
            ("input_angle_deg", angle.to_degrees()),
        ] {
            s.parameters.insert(k, ParamValue::Number(v));
        }
        let p = parameter_elasticities(&GenericFourBar, &s, "kt");
        assert_eq!(p.len(), 4);
        for (pe, direct) in p.iter().zip(e) {
            let v = pe.elasticity.unwrap().value;
            assert!((v - direct.value).abs() < 1e-6, "{}", pe.parameter);
        }
    }

    #[test]
    fn joints_give_back_their_lengths_and_angle() {
        let (lengths, angle) = crank_rocker();
        let fb = FourBar::from_lengths(lengths, angle, AssemblyMode::Left).unwrap();
        let j = fb.start_pose().joints;
        let (l, a, mode) = lengths_of_joints(j).unwrap();
        assert!((l.coupler - lengths.coupler).abs() < 1e-12);
        assert!((a - angle).abs() < 1e-12);
        assert_eq!(mode, AssemblyMode::Left);
    }
}
