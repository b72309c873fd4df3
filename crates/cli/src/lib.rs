//! # jawlink (the command-line tool)
//!
//! The registry of mechanisms; validation against a mechanism; parallel, streaming
//! simulation; the commands. The readers and the table, CSV and JSON writers are the
//! [`formats`] library.
//!
//! The data path: file -> [`formats::open`] -> [`formats::set::SetHeader`] + raw specimens
//! -> [`validation`] against a [`registry`] mechanism -> [`pipeline`] (simulate) ->
//! [`formats::write`].

/// `eprintln!` that never panics: with stderr closed (`jawlink run … 2>&1 | head`) the
/// messages stop, never the run or the files it writes.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

pub mod atomic;
pub mod cli;
pub mod commands;
pub mod diagnostics;
pub mod naming;
pub mod params;
pub mod pipeline;
pub mod registry;
pub mod uncertainty;
pub mod validation;

use std::process::ExitCode;

use clap::Parser;
use linkage_core::mechanism::Mechanism;

use crate::cli::{Cli, Command};
use crate::commands::Context;

/// Runs the command line `args` (including the program name) against `registry`.
pub fn main_with(registry: &'static [&'static dyn Mechanism], args: Vec<String>) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let mut ctx = Context::new(registry);
    if let Err(f) = ctx.register_linkages(cli.command.linkage_files()) {
        ctx.fail(&f);
        return ctx.status.into();
    }
    let status = match &cli.command {
        Command::Run(a) => commands::run::run(&mut ctx, a),
        Command::Check(a) => commands::check::run(&mut ctx, a),
        Command::Survey(a) => commands::survey::run(&mut ctx, a),
        Command::Mechanisms(_) => commands::mechanisms::run(&mut ctx),
        Command::Import(a) => commands::import::run(&mut ctx, a),
        Command::Decouple(a) => commands::decouple::run(&mut ctx, a),
        Command::Repeatability(a) => commands::repeatability::run(&mut ctx, a),
        Command::Kinematics(a) => commands::kinematics::run(&mut ctx, a),
    };
    status.into()
}

/// The `jawlink` binary: the process arguments against [`registry::MECHANISMS`].
pub fn main() -> ExitCode {
    main_with(registry::MECHANISMS, std::env::args().collect())
}
