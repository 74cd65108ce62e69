//! The `mcrender` command line: `render` a scene (the built-in Cornell box when
//! no file is given), `merge` renders of disjoint samples, print `info` about a
//! scene, and the estimator lab.
//!
//! Every failure is one line on stderr naming the file, line or element and
//! what is wrong, and a non-zero exit status; never a panic or a backtrace.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use mcrender_cli::scene_args::SceneArgs;
use mcrender_cli::{clap_error_line, info, lab, merge_command, one_line, render_command};

/// A physically based Monte Carlo renderer and estimator lab.
#[derive(Parser)]
#[command(name = "mcrender", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to an image file.
    Render(render_command::RenderArgs),
    /// Merge the film states of renders of disjoint sample ranges
    /// (`render --spp-range A..B --checkpoint part.state`) into one image.
    Merge(merge_command::MergeArgs),
    /// Describe a scene: geometry, lights and their power, materials, camera, integrator.
    Info(SceneArgs),
    /// Compare direct-lighting strategies against a reference: images, error
    /// heat maps, grid, convergence plot, tables and an HTML report.
    Compare(lab::compare::CompareArgs),
    /// Error of image A against reference B: RMSE, relMSE, MAE per channel.
    Diff(lab::diff::DiffArgs),
    /// One strategy's error against spp (1, 2, 4, …): CSV, JSON and plot.
    Convergence(lab::convergence::ConvergenceArgs),
    /// Draw a warp from the unit square: its sample points, and its
    /// histogram next to the pdf it should match.
    Warp(lab::warp::WarpArgs),
}

fn main() -> ExitCode {
    // Last line of defence: a bug must still end in one line, not a backtrace.
    std::panic::set_hook(Box::new(|info| {
        // A closed stdout (`mcrender warp … | head`) is not a bug: stop
        // quietly with the status of a writer killed by SIGPIPE (128 + 13).
        let payload = info.payload();
        let message = payload
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| payload.downcast_ref::<&str>().copied())
            .unwrap_or_default();
        if message.starts_with("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(141);
        }
        eprintln!("mcrender: internal error (please report): {info}");
    }));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return usage_error(&error),
    };
    let result = match cli.command {
        Command::Render(args) => render_command::run(&args),
        Command::Merge(args) => merge_command::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Compare(args) => lab::compare::run(&args),
        Command::Diff(args) => lab::diff::run(&args),
        Command::Convergence(args) => lab::convergence::run(&args),
        Command::Warp(args) => lab::warp::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("mcrender: error: {}", one_line(&error));
            ExitCode::FAILURE
        }
    }
}

/// Help and version go out as clap writes them; a bad command line is one
/// line on stderr (clap's message without its usage block) and status 2.
fn usage_error(error: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(
        error.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        // Printing help can only fail on a closed stream: nothing to report to.
        let _ = error.print();
        return ExitCode::from(error.exit_code().clamp(0, 255) as u8);
    }
    eprintln!("mcrender: error: {}", clap_error_line(error));
    ExitCode::from(2)
}
