//! The diagnostic figures of `jawlink decouple --out` (issue 23, item 3), from the
//! statistics of `contrasts.csv` and `fitted.csv`: `contrasts.svg` (|standardized contrast|
//! against its SD for both traits of every independent-contrasts fit, Garland, Harvey & Ives
//! 1992) and `residuals.svg` (residual against fitted value of the OLS and PGLS fits of the
//! species difference on each covariate and of the first quantity pair).

use figures::{ContrastTrait, FigureStyle, ResidualFit, contrasts_svg, residuals_svg};

use super::decouple::{Decoupling, RegressionRow};
use super::model_output::fitted;

/// A fit's method as a reader names it.
fn method_name(r: &RegressionRow) -> &'static str {
    match r.method {
        "ols" => "OLS",
        "pic" => "independent contrasts",
        "pgls_bm" => "PGLS (Brownian motion)",
        "pgls_lambda" => "PGLS (Pagel's λ)",
        _ => "fit",
    }
}

/// `(file name, svg)` of `contrasts.svg` (only when some fit has contrasts) and
/// `residuals.svg` (only when some fit has residuals); `named` species are named in the
/// residuals.
pub fn fit_figures(d: &Decoupling, named: &[String], style: &FigureStyle) -> Vec<(String, String)> {
    let mut traits: Vec<ContrastTrait> = Vec::new();
    for r in &d.regressions {
        let Some(t) = &r.contrasts else { continue };
        let fit = format!("{} ~ {}", r.response, r.predictor);
        let check =
            |c: Option<comparative::contrast_check::ContrastCheck>| c.map(|c| (c.r, c.slope, c.p));
        for (label, values, c) in [
            (
                &r.predictor,
                t.rows.iter().map(|c| (c.x, c.sd)).collect::<Vec<_>>(),
                check(t.x_check),
            ),
            (
                &r.response,
                t.rows.iter().map(|c| (c.y, c.sd)).collect(),
                check(t.y_check),
            ),
        ] {
            // A trait's contrasts on one tree are the same in every fit: drawn once.
            if traits
                .iter()
                .any(|x| x.label == *label && x.contrasts == values)
            {
                continue;
            }
            traits.push(ContrastTrait {
                label: label.clone(),
                fit: fit.clone(),
                contrasts: values,
                check: c,
            });
        }
    }
    // Residuals of the decoupling question: the difference on each covariate, and the first
    // pair (one quantity on the other); the other pairs are in fitted.csv.
    let first = d.regressions.first().map(|r| (&r.response, &r.predictor));
    let fits: Vec<ResidualFit> = d
        .regressions
        .iter()
        .filter(|r| {
            r.response == super::decouple::DIFFERENCE || Some((&r.response, &r.predictor)) == first
        })
        .map(|r| ResidualFit {
            fit: format!("{} ~ {}, {}", r.response, r.predictor, method_name(r)),
            points: fitted(r)
                .into_iter()
                .map(|(s, _, _, v, e)| (s.to_owned(), v, e))
                .collect(),
        })
        .filter(|f| !f.points.is_empty())
        .collect();
    let mut out = Vec::new();
    if !traits.is_empty() {
        out.push(("contrasts.svg".to_owned(), contrasts_svg(&traits, style)));
    }
    if !fits.is_empty() {
        out.push((
            "residuals.svg".to_owned(),
            residuals_svg(&fits, named, style),
        ));
    }
    out
}
