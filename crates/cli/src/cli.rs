//! Command-line arguments.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::params::{Override, parse_override};

/// Output format of `run` and `survey` on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutputFormat {
    /// Aligned, readable columns.
    Table,
    /// Comma-separated values (the `summary.csv` layout).
    Csv,
    /// The JSON document described in `docs/specimen-sets.md`.
    Json,
}

/// Four-bar linkage biomechanics of fish feeding.
#[derive(Debug, Parser)]
#[command(name = "jawlink", version, about, max_term_width = 100)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate every specimen and print a summary table.
    #[command(
        after_help = "Inputs: docs/specimen-sets.md. Outputs (summary.csv, summary-long.csv, steps.csv, results.json, figures): docs/cli.md#jawlink-run-file and docs/specimen-sets.md#tables-csv; with --digitization-error: docs/uncertainty.md#outputs"
    )]
    Run(RunArgs),
    /// Validate inputs and print each link's and muscle's initial length and angle.
    #[command(
        after_help = "Inputs: docs/specimen-sets.md. Outputs: docs/cli.md#jawlink-check-file"
    )]
    Check(CheckArgs),
    /// Compare KT across species and mechanisms.
    #[command(
        after_help = "Outputs (survey.csv, decoupling.csv, survey.svg): docs/cli.md#jawlink-survey-file; with --digitization-error: docs/uncertainty.md#3-surveys-with-measurement-error"
    )]
    Survey(SurveyArgs),
    /// List the registered mechanisms: landmarks, parameters, summary keys.
    Mechanisms(MechanismsArgs),
    /// Convert a tpsDig or landmark CSV file into a specimen-set TOML.
    #[command(after_help = "The sets it writes: docs/specimen-sets.md#specimen-sets-toml")]
    Import(ImportArgs),
    /// Test oral-pharyngeal functional decoupling across species (OLS, PIC, PGLS).
    #[command(
        after_help = "Outputs (species.csv, regressions.csv, excluded.csv, decouple.json, figures): docs/decoupling.md#outputs"
    )]
    Decouple(DecoupleArgs),
    /// Repeatability and digitization error from specimens digitized more than once.
    #[command(
        after_help = "Outputs (repeatability.csv, digitization-error.csv): docs/uncertainty.md#output"
    )]
    Repeatability(crate::commands::repeatability::RepeatabilityArgs),
    /// Measure strikes digitized frame by frame (tpsDig, DeepLabCut, SLEAP, tidy CSV).
    #[command(
        after_help = "Outputs (frames.csv, summary.csv, strikes.csv, kinematics.json, figures): docs/kinematics.md#outputs"
    )]
    Kinematics(KinematicsArgs),
}

/// Input files and the options that apply to all of them.
#[derive(Debug, Args)]
pub struct InputArgs {
    /// Specimen sets (.toml), tpsDig files (.tps) or tidy landmark CSV files (.csv).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// Mechanism id for .tps and .csv inputs (see `jawlink mechanisms`).
    #[arg(long, short, value_name = "ID")]
    pub mechanism: Option<String>,
    /// Species for .tps and .csv inputs (and sets that name none).
    #[arg(long, value_name = "NAME")]
    pub species: Option<String>,
    /// Length unit for .tps and .csv inputs (and sets that name none).
    #[arg(long, value_name = "UNIT")]
    pub units: Option<String>,
    /// Override a parameter for every specimen of every input (repeatable).
    #[arg(long = "param", short, value_name = "KEY=VALUE", value_parser = parse_override)]
    pub params: Vec<Override>,
    /// Landmark map for .tps and .csv inputs: run every mechanism it names on every specimen,
    /// its landmarks taken from the file's as the map says; its [input] table says how the
    /// files read (id, species and scale columns, units, y down, parameter columns;
    /// docs/specimen-sets.md).
    #[arg(long, value_name = "FILE")]
    pub map: Option<String>,
    /// Linkage declarations (a TOML file of `[[linkage]]` tables, each with its `id`): each
    /// runs as a mechanism of that id, for `-m`, maps and every command (repeatable;
    /// docs/oral-hyoid.md).
    #[arg(long = "linkage", value_name = "FILE")]
    pub linkages: Vec<String>,
    /// Read negative tpsDig coordinates as missing landmarks (tpsDig's `-1 -1`; geomorph's
    /// `negNA = TRUE`). By default they are ordinary coordinates.
    #[arg(long)]
    pub negative_missing: bool,
    /// What names a tpsDig record's specimen (geomorph's `specID`): `id` (its `ID=`, else its
    /// image, else `#<record>`), `image` (the `IMAGE=` file stem) or `record` (`#<record>`).
    /// A name given again in one file is another digitization of that specimen.
    #[arg(long, value_name = "RULE", default_value = "id", value_parser = parse_specimen_names)]
    pub id: formats::tps::SpecimenNames,
    /// Read every tpsDig record in its original units, ignoring `SCALE=` (by default, a file
    /// whose records are scaled only in part has its unscaled records refused).
    #[arg(long)]
    pub ignore_scale: bool,
}

/// `jawlink mechanisms`.
#[derive(Debug, Args)]
pub struct MechanismsArgs {
    /// Also list the linkages declared in this file (`[[linkage]]` tables; repeatable).
    #[arg(long = "linkage", value_name = "FILE")]
    pub linkages: Vec<String>,
}

impl Command {
    /// The `--linkage` files of the command.
    pub fn linkage_files(&self) -> &[String] {
        match self {
            Self::Run(a) => &a.input.linkages,
            Self::Check(a) => &a.input.linkages,
            Self::Survey(a) => &a.input.linkages,
            Self::Mechanisms(a) => &a.linkages,
            Self::Import(a) => &a.input.linkages,
            Self::Decouple(a) => &a.input.linkages,
            Self::Repeatability(a) => &a.input.linkages,
            Self::Kinematics(a) => &a.linkages,
        }
    }
}

/// `--id`: one of `id`, `image`, `record`.
fn parse_specimen_names(s: &str) -> Result<formats::tps::SpecimenNames, String> {
    formats::tps::SpecimenNames::parse(s).ok_or_else(|| {
        let values: Vec<&str> = formats::tps::SpecimenNames::VALUES
            .iter()
            .map(|(n, _)| *n)
            .collect();
        format!("expected one of {}", values.join(", "))
    })
}

/// `jawlink run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Inputs.
    #[command(flatten)]
    pub input: InputArgs,
    /// Report only these summary keys (comma-separated or repeated, such as `--keys kt`):
    /// the table, CSV, JSON and `uncertainty.csv` carry no others.
    #[arg(long, value_name = "KEY,...", value_delimiter = ',')]
    pub keys: Vec<String>,
    /// Format of stdout.
    #[arg(long, short, value_enum, default_value_t = OutputFormat::Table)]
    pub format: OutputFormat,
    /// Also write summary.csv, summary-long.csv, steps.csv, results.json and figures/ into
    /// this directory (and summary-<mechanism>.csv when several mechanisms run).
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Leave out the per-step tables: no steps.csv, no `steps` in the JSON.
    #[arg(long)]
    pub no_steps: bool,
    /// Figure size and font.
    #[command(flatten)]
    pub figure: FigureArgs,
    /// Measurement error propagated to every output (docs/uncertainty.md).
    #[command(flatten)]
    pub error: crate::uncertainty::ErrorArgs,
}

/// `jawlink check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Inputs.
    #[command(flatten)]
    pub input: InputArgs,
    /// Write an SVG of each specimen's initial linkage into this directory.
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Figure size and font.
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// `jawlink survey`.
#[derive(Debug, Args)]
pub struct SurveyArgs {
    /// Inputs.
    #[command(flatten)]
    pub input: InputArgs,
    /// Format of stdout.
    #[arg(long, short, value_enum, default_value_t = OutputFormat::Table)]
    pub format: OutputFormat,
    /// Also write survey.csv, decoupling.csv and survey.svg into this directory.
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Survey this summary key instead of every KT-like one (repeatable; the figure has
    /// a panel per key), such as `--key closing_ma`.
    #[arg(long = "key", short = 'k', value_name = "KEY")]
    pub keys: Vec<String>,
    /// Group by this column of the inputs instead of species (repeatable: lake, site,
    /// population, diet, sex; `species` is one of them). Outputs name the group by the
    /// column's own name.
    #[arg(long = "by", value_name = "COLUMN")]
    pub by: Vec<String>,
    /// The figure's order of groups: `mean` (the largest mean on top) or `first` (as they
    /// first appear in the inputs); species always before groups that are not species.
    #[arg(long, value_enum, default_value_t = SurveyOrderArg::Mean)]
    pub order: SurveyOrderArg,
    /// Figure size and font.
    #[command(flatten)]
    pub figure: FigureArgs,
    /// Measurement error beside the between-specimen SD (docs/uncertainty.md).
    #[command(flatten)]
    pub error: crate::uncertainty::ErrorArgs,
}

/// Size and font of the SVG figures (docs/cli.md, "Figures").
#[derive(Debug, Clone, Args)]
pub struct FigureArgs {
    /// Figure width, printed at that size: a number with mm, cm, in, pt or px, a bare
    /// number is mm (85 for a journal's single column, 175 for a double one).
    #[arg(long, value_name = "LENGTH", value_parser = figures::parse_length)]
    pub figure_width: Option<figures::Length>,
    /// Figure height, as the width (default: from the width and the figure's shape). The
    /// survey spreads its rows to fill it, shared among its panels (one per `--key`) by the
    /// rows each needs; a height smaller than the rows need scales the figure to fit.
    #[arg(long, value_name = "LENGTH", value_parser = figures::parse_length)]
    pub figure_height: Option<figures::Length>,
    /// Body text size in points at the printed size (titles 1.2×, ticks 0.9×).
    #[arg(long, value_name = "PT", default_value_t = figures::DEFAULT_FONT_PT)]
    pub font_size: f64,
}

impl FigureArgs {
    /// The figures' style.
    pub fn style(&self) -> figures::FigureStyle {
        figures::FigureStyle {
            width: self.figure_width.clone(),
            height: self.figure_height.clone(),
            font_pt: self.font_size,
        }
    }
}

/// `jawlink import`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// Inputs (.tps or .csv).
    #[command(flatten)]
    pub input: InputArgs,
    /// Write the set to this file instead of stdout (one input).
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Write one set per input into this directory, named after the input (`fish.tps` →
    /// `fish.toml`); needed for several inputs.
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Citation recorded as the set's `source`.
    #[arg(long, value_name = "TEXT")]
    pub source: Option<String>,
}

/// `jawlink decouple`.
#[derive(Debug, Args)]
pub struct DecoupleArgs {
    /// Inputs.
    #[command(flatten)]
    pub input: InputArgs,
    /// The first quantity, as MECHANISM:KEY (a summary key of that mechanism).
    #[arg(
        long = "a",
        value_name = "MECHANISM:KEY",
        default_value = "oral:maxillary_kt"
    )]
    pub a: String,
    /// The second quantity; the difference is a − b.
    #[arg(
        long = "b",
        value_name = "MECHANISM:KEY",
        default_value = "pharyngeal:kt"
    )]
    pub b: String,
    /// Species covariates: a CSV with a `species` column, then numeric columns.
    #[arg(long, value_name = "FILE.csv")]
    pub covariates: Option<PathBuf>,
    /// Phylogeny with branch lengths (tips named as the species): Newick, one or several
    /// trees (each fitted; their distribution in trees.csv), or Nexus with a TREES block.
    #[arg(long, value_name = "FILE")]
    pub tree: Option<PathBuf>,
    /// Also fit PGLS with Pagel's λ by maximum likelihood (needs --tree).
    #[arg(long)]
    pub lambda: bool,
    /// A linear model of several predictors, `RESPONSE ~ X1 + X2` (names: difference, the
    /// two quantities, covariate columns; `~ 1` for the mean alone), fitted by OLS and with
    /// --tree by PIC, PGLS-BM and PGLS-λ (with --lambda); repeatable. `difference ~ 1` is
    /// always fitted.
    #[arg(long, value_name = "FORMULA")]
    pub model: Vec<String>,
    /// Per-species intervals: `t` (Welch t of the difference, paired t of the paired
    /// difference; nominal coverage at any n) or `bootstrap` (percentile bootstrap, which
    /// covers too little at the 3-10 specimens of a survey; for comparison).
    #[arg(long, value_enum, default_value_t = IntervalArg::T)]
    pub interval: IntervalArg,
    /// Seed of the bootstrap (with `--interval bootstrap`) and of the permutations of
    /// Blomberg's K (with `--tree`).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Permutations of the tips for the p of Blomberg's K (with `--tree`).
    #[arg(long, value_name = "N", default_value_t = 999)]
    pub permutations: usize,
    /// Bootstrap resamples per species (with `--interval bootstrap`).
    #[arg(long, value_name = "N", default_value_t = 2000)]
    pub bootstrap: usize,
    /// Format of stdout.
    #[arg(long, short, value_enum, default_value_t = OutputFormat::Table)]
    pub format: OutputFormat,
    /// Also write species.csv, regressions.csv, excluded.csv, fitted.csv, contrasts.csv,
    /// models.csv, signal.csv (with --tree), trees.csv (several trees), decouple.json and SVG
    /// figures into this directory.
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Name these species in the figures, beside the ones named anyway (the extremes and
    /// largest residuals): comma-separated or repeated, matched as tree tips are (trimmed,
    /// `_` as a space).
    #[arg(long, value_name = "SPECIES,...", value_delimiter = ',')]
    pub label: Vec<String>,
    /// Figure size and font.
    #[command(flatten)]
    pub figure: FigureArgs,
}

/// How `decouple` makes its per-species intervals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum IntervalArg {
    /// Welch t and paired t intervals.
    T,
    /// Percentile bootstrap intervals.
    Bootstrap,
}

impl From<IntervalArg> for comparative::decoupling::IntervalMethod {
    fn from(a: IntervalArg) -> Self {
        match a {
            IntervalArg::T => Self::T,
            IntervalArg::Bootstrap => Self::Bootstrap,
        }
    }
}

/// `jawlink kinematics`.
#[derive(Debug, Args)]
pub struct KinematicsArgs {
    /// Frame files: tpsDig (.tps), DeepLabCut, SLEAP analysis or tidy frame CSV (.csv).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// The measurement scheme (TOML; see docs/kinematics.md).
    #[arg(long, value_name = "FILE")]
    pub scheme: PathBuf,
    /// Format of stdout (`csv` is the summary.csv layout).
    #[arg(long, short, value_enum, default_value_t = OutputFormat::Table)]
    pub format: OutputFormat,
    /// Also write frames.csv, summary.csv, strikes.csv, kinematics.json and figures/ here
    /// (and groups.csv with --by).
    #[arg(long, short, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Points with a DeepLabCut likelihood or SLEAP score below this are missing.
    #[arg(long, value_name = "P", default_value_t = formats::frames::DEFAULT_MIN_SCORE)]
    pub min_score: f64,
    /// Cut every file's frames into strikes of N frames, in file order.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub frames_per_strike: Option<u32>,
    /// A CSV of strikes: `strike` and `first_frame,last_frame` to cut them, optionally
    /// `file`, `individual`, `scale` (pixels per unit) and group columns such as `species`
    /// (without the frame columns it only gives each strike these by name).
    #[arg(long, value_name = "FILE")]
    pub strike_table: Option<PathBuf>,
    /// tpsDig: a regular expression on each record's image name (else ID) whose `strike`
    /// group names its strike and optional `frame` group its frame number; other named
    /// groups (`species`, `individual`) become output columns. Default: the strike is the
    /// name up to its last `_`, frames are numbered by record order.
    #[arg(long, value_name = "REGEX")]
    pub strike_pattern: Option<String>,
    /// Summaries per group (a `--strike-pattern` group, a strike-table column, `individual`
    /// or `file`) on stdout and in groups.csv: n strikes, mean and SD of every series'
    /// range, ratio and KT. Repeatable.
    #[arg(long, value_name = "GROUP")]
    pub by: Vec<String>,
    /// tpsDig: negative coordinates mark missing points (otherwise they are data).
    #[arg(long)]
    pub tps_negative_missing: bool,
    /// Length unit of the coordinates, for the outputs' unit columns.
    #[arg(long, value_name = "UNIT")]
    pub units: Option<String>,
    /// Cut each recording into strikes where this measurement (of the scheme, or a
    /// four-bar series) rises above and falls back below a fraction of its range; with
    /// --out, the windows go to windows.csv (a strike table).
    #[arg(long, value_name = "MEASUREMENT", conflicts_with_all = ["strike_table", "frames_per_strike"])]
    pub windows_by: Option<String>,
    /// Strike windows: onset where the value rises above this fraction of its range.
    #[arg(long, value_name = "F", default_value_t = 0.2)]
    pub window_onset: f64,
    /// Strike windows: end where the value falls below this fraction of its range (default:
    /// the onset fraction).
    #[arg(long, value_name = "F")]
    pub window_end: Option<f64>,
    /// Strike windows: windows of fewer frames are dropped.
    #[arg(long, value_name = "N", default_value_t = 3)]
    pub window_min_frames: usize,
    /// Strike windows: windows fewer than N frames apart are joined.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub window_min_gap: usize,
    /// Figures: also draw these strikes one by one (comma-separated or repeated strike
    /// names, as in the `strike` column) on top of their group's mean and band.
    #[arg(long, value_name = "STRIKE", value_delimiter = ',')]
    pub strikes: Vec<String>,
    /// Figures: the frame axis of the traces, `normalized` (0 at a strike's first frame, 1
    /// at its last) or `frames` (frames since its first).
    #[arg(long, value_enum, default_value_t = FrameAxisArg::Normalized)]
    pub frame_axis: FrameAxisArg,
    /// Figures: at most N group panels a figure; more groups are drawn on pages
    /// (`trace-gape-page-1.svg`, `-page-2` ...) on the same scales, so 44 species at 85 mm
    /// fit a journal page (12 a page is a 3 × 4 grid at 85 mm). 0: every panel in one
    /// figure.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub panels_per_figure: usize,
    /// Figure size and font.
    #[command(flatten)]
    pub figure: FigureArgs,
    /// A mechanism (see `jawlink mechanisms`) that models each strike's first frame, turned
    /// by the strike's opening input rotation, its KT beside the in-vivo KT (the scheme's
    /// `[four_bar] model`, which this overrides; docs/kinematics.md).
    #[arg(long, value_name = "ID")]
    pub model: Option<String>,
    /// Linkage declarations (a TOML file of `[[linkage]]` tables, each with its `id`): each
    /// can model the strikes (`--model <id>`; repeatable; docs/oral-hyoid.md).
    #[arg(long = "linkage", value_name = "FILE")]
    pub linkages: Vec<String>,
}

/// The order of the survey figure's groups.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SurveyOrderArg {
    /// The largest mean on top.
    Mean,
    /// As the groups first appear in the inputs.
    First,
}

/// The frame axis of the kinematics figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameAxisArg {
    /// 0 at a strike's first frame, 1 at its last.
    Normalized,
    /// Frames since the strike's first frame.
    Frames,
}

impl From<FrameAxisArg> for figures::FrameAxis {
    fn from(a: FrameAxisArg) -> Self {
        match a {
            FrameAxisArg::Normalized => Self::Normalized,
            FrameAxisArg::Frames => Self::Frames,
        }
    }
}
