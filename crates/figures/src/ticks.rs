//! "Nice" axis ticks (1, 2 or 5 × 10^k apart) for the hand-drawn linkage axes.

/// A tick step near `span / target` rounded to 1, 2 or 5 × 10^k (1 for degenerate input).
pub(crate) fn nice_step(span: f64, target: usize) -> f64 {
    let raw = span.abs() / target.max(1) as f64;
    if !raw.is_finite() || raw <= 0.0 {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    let fraction = raw / magnitude;
    let nice = if fraction <= 1.0 {
        1.0
    } else if fraction <= 2.0 {
        2.0
    } else if fraction <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * magnitude
}

/// Multiples of `step` inside `[lo, hi]` (at most 200, so odd input cannot blow up).
pub(crate) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite() && step.is_finite() && step > 0.0) || hi < lo {
        return Vec::new();
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).take(200).map(|i| i as f64 * step).collect()
}

/// The next finer nice step: 1 → 0.5, 2 → 1, 5 → 2 (× 10^k).
pub(crate) fn finer(step: f64) -> f64 {
    if !(step.is_finite() && step > 0.0) {
        return 1.0;
    }
    let magnitude = 10f64.powf(step.log10().floor());
    let mantissa = (step / magnitude).round();
    if mantissa >= 5.0 {
        2.0 * magnitude
    } else if mantissa >= 2.0 {
        magnitude
    } else {
        0.5 * magnitude
    }
}

/// Whether `v` is 1, 2 or 5 × 10^k.
fn is_nice(v: f64) -> bool {
    if !(v.is_finite() && v > 0.0) {
        return false;
    }
    let mantissa = v / 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|m| (mantissa - m).abs() < 1e-9 * m)
}

/// The step between labelled ticks on an axis whose ticks `at` are `step` apart, `step_px`
/// pixels on screen: `step` itself when labels `label_px` tall or wide (gap included) fit
/// between ticks, else the smallest nice multiple of `step` (1, 2 or 5 × 10^k) that leaves
/// them room and still labels three ticks, else the smallest whole multiple that does
/// (`0, 0.3, 0.6`), else the nice one (fewer labels, never overlapping).
pub(crate) fn label_step(step: f64, step_px: f64, label_px: f64, at: &[f64]) -> f64 {
    if !(step_px.is_finite() && step_px > 0.0) || step_px >= label_px {
        return step;
    }
    let wanted = at.len().min(3);
    let labelled = |s: f64| at.iter().filter(|v| on_step(**v, s)).count();
    let least = (label_px / step_px).ceil().max(2.0);
    let mut nice = None;
    let mut m = 1.0;
    'outer: for _ in 0..30 {
        for k in [2.0, 5.0, 10.0] {
            let candidate = m * k;
            if candidate >= least && is_nice(candidate * step) {
                nice = Some(candidate * step);
                break 'outer;
            }
        }
        m *= 10.0;
    }
    if let Some(s) = nice.filter(|s| labelled(*s) >= wanted) {
        return s;
    }
    let whole = (least as usize..least as usize + 10)
        .map(|m| m as f64 * step)
        .find(|s| labelled(*s) >= wanted);
    whole.or(nice).unwrap_or(step)
}

/// Whether tick `v` falls on a multiple of `label_step`.
pub(crate) fn on_step(v: f64, label_step: f64) -> bool {
    let k = v / label_step;
    (k - k.round()).abs() < 1e-6
}

/// A tick label with as many decimals as the step needs.
pub(crate) fn tick_label(value: f64, step: f64) -> String {
    let decimals = if step >= 1.0 || step <= 0.0 || !step.is_finite() {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let s = format!("{value:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        // Avoids "-0" and "-0.0".
        s.trim_start_matches('-').to_owned()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finer_steps_and_label_steps_stay_nice() {
        assert_eq!(finer(5.0), 2.0);
        assert_eq!(finer(2.0), 1.0);
        assert_eq!(finer(1.0), 0.5);
        assert!((finer(0.2) - 0.1).abs() < 1e-12);
        assert_eq!(finer(f64::NAN), 1.0);
        // Labels 30 px wide on ticks 10 px apart: every 5th of step 1, every 5th of step 2
        // (10), every 10th... never a step that is not 1, 2 or 5 × 10^k.
        let at = |step: f64, n: usize| (0..n).map(|i| i as f64 * step).collect::<Vec<_>>();
        assert_eq!(label_step(1.0, 10.0, 30.0, &at(1.0, 30)), 5.0);
        assert_eq!(label_step(2.0, 10.0, 30.0, &at(2.0, 30)), 10.0);
        assert_eq!(label_step(5.0, 10.0, 15.0, &at(5.0, 30)), 10.0);
        assert_eq!(label_step(0.5, 40.0, 30.0, &at(0.5, 30)), 0.5);
        // Seven ticks 10 px apart, labels 25 px: every 5th would label two; every 3rd three.
        assert_eq!(label_step(1.0, 10.0, 25.0, &at(1.0, 7)), 3.0);
        assert!(on_step(30.0, 10.0) && !on_step(35.0, 10.0));
    }

    #[test]
    fn steps_are_one_two_or_five() {
        assert_eq!(nice_step(10.0, 5), 2.0);
        assert_eq!(nice_step(0.7, 5), 0.2);
        assert_eq!(nice_step(300.0, 6), 50.0);
        assert_eq!(nice_step(0.0, 5), 1.0);
        assert_eq!(nice_step(f64::NAN, 5), 1.0);
    }

    #[test]
    fn ticks_stay_inside_the_range() {
        assert_eq!(ticks(-0.5, 4.1, 2.0), vec![0.0, 2.0, 4.0]);
        assert!(ticks(1.0, 0.0, 1.0).is_empty());
        assert!(ticks(0.0, 1e12, 1.0).len() <= 200);
    }

    #[test]
    fn labels_use_the_step_precision() {
        assert_eq!(tick_label(0.4, 0.2), "0.4");
        assert_eq!(tick_label(10.0, 5.0), "10");
        assert_eq!(tick_label(-0.0, 0.5), "0.0");
    }
}
