//! # jawlink-figures
//!
//! SVG figures of jawlink's reports and analyses, written without any system font or graphics
//! library. Input: plain data ([`Report`](linkage_core::report::Report)s with their
//! mechanism's description, [`SurveyPoint`]s, [`SpeciesMeans`] and [`DifferencePoint`]s,
//! [`kinematics::StrikeKinematics`](::kinematics::StrikeKinematics)); output: SVG text, with a
//! file name where a figure suggests one. No file I/O: the caller (the `jawlink` binary) writes
//! the files.
//!
//! ## Layers
//!
//! After the grammar of graphics, as the code stands today (the layers are functions shared
//! by the figure kinds more than one module each):
//!
//! - **data**: the input types above; each figure kind reduces them (means, SDs, bands,
//!   paired on the driver in the profiles) with the private `stats` helpers;
//! - **scales**: `ticks` ("nice" steps of 1, 2 or 5 × 10^k), the data-to-pixel maps of
//!   `chart::Axes` and the linkage's equal-aspect frame, axis labels and units from each
//!   quantity's meaning (`style`: [`quantity_axis_label`]);
//! - **marks**: points, whiskers, lines and bands drawn by the figure kinds on `chart`
//!   (`draw_marker`) with the Okabe-Ito palette, dash patterns and marker shapes of `style`;
//! - **guides**: axes, grid and tick labels (`chart`), legend rows (`chart::legend_rows`),
//!   direct labels placed clear of marks and of each other (`labels`, and which species a
//!   decoupling figure names, `species_labels`);
//! - **layout**: figure size and font ([`FigureStyle`], [`Length`]), text measure
//!   ([`text_width`]), margins sized from the widest tick label, labels cut or wrapped to fit
//!   (`chart::fit_label`, `style::wrap`);
//! - **SVG**: a minimal string builder (`svg`) that escapes text and never writes NaN.
//!
//! ## Figure kinds
//!
//! - [`linkage_svg`]: the linkage at the start and end of the motion (the paper's Figures 3B
//!   and 4), hand-written SVG on equal-aspect axes.
//! - [`profile_svgs`]: mean ± SD motion profiles of a specimen set, one file per step
//!   quantity, named `profiles-<set>-<key>.svg` (a name already taken gets `-2`, `-3`).
//! - [`survey_svg`], [`survey_svg_styled`]: KT by group and mechanism, one row per group
//!   (2 to 60 of them), with the measurement SD beside the between-specimen SD when given;
//!   [`survey_svg_faceted`]: one such panel per key, groups by mean or first appearance
//!   ([`SurveyOrder`]).
//! - [`trace_svgs`], [`rotation_svg`]: `jawlink kinematics`' series against a frame axis
//!   ([`FrameAxis`]: normalized time or frames since the first), and the KT link's rotation
//!   against the input's: per group the mean and ± 1 SD across all its strikes (one panel up
//!   to [`OVERLAY_GROUPS`] groups, a panel each beyond), strikes asked for by name one by one.
//!   [`evenly_across_groups`] picks the specimens a run draws one by one.
//!
//! Every figure file name follows one rule, [`file_slug`]: lower case, ASCII letters, digits
//! and `_`, every other run of characters one `-`.
//! - [`species_means_svg`] and [`difference_svg`]: the decoupling figures of `jawlink decouple`
//!   (species means of two quantities; the species difference against a covariate), for 6 to
//!   1,000 species: the extremes, largest residuals and species asked for are named, placed
//!   against a grid of obstacles (`labels::Obstacles`) in n log n; [`contrasts_svg`] (the
//!   independent contrasts' |standardized contrast| against its SD, Garland, Harvey & Ives
//!   1992) and [`residuals_svg`] (residual against fitted value of each OLS and PGLS fit).
//!
//! Every figure is hand-written SVG: text goes into the SVG as `<text>` elements for the viewer
//! to render, so nothing here reads a font. Colours are the Okabe-Ito palette with a dash
//! pattern or marker shape per series (readable in greyscale and by colour-blind readers);
//! [`FigureStyle`] sets the printed width, height and font size. Every function
//! takes only [`Report`](linkage_core::report::Report)s and mechanism descriptions, so a new
//! mechanism gets its figures without change here. Odd data (empty reports, absent cells, a
//! single specimen) gives a smaller figure, never a panic.

mod bands;
mod chart;
mod decoupling;
mod diagnostics;
mod kinematics;
mod labels;
mod linkage;
mod names;
mod profiles;
mod species_labels;
mod stats;
mod style;
mod subset;
mod survey;
mod svg;
mod ticks;

pub use bands::FrameAxis;
pub use chart::file_slug;
pub use decoupling::{
    DifferencePoint, FittedLine, LeftOut, SpeciesMeans, difference_svg, species_means_svg,
};
pub use diagnostics::{ContrastTrait, ResidualFit, contrasts_svg, residuals_svg};
pub use kinematics::{KinematicsFigure, OVERLAY_GROUPS, rotation_svg, trace_svgs};
pub use linkage::{linkage_svg, linkage_svg_mapped};
pub use profiles::profile_svgs;
pub use style::{
    DEFAULT_FONT_PT, FigureStyle, Length, lower_first, parse_length, quantity_axis_label,
    text_width,
};
pub use subset::evenly_across_groups;
pub use survey::{SurveyOrder, SurveyPoint, survey_svg, survey_svg_faceted, survey_svg_styled};

#[cfg(test)]
mod legibility;
#[cfg(test)]
mod test_support;
