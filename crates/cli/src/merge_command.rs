//! `mcrender merge`: add the film states of renders of disjoint samples of one
//! render (`render --spp-range A..B --checkpoint part.state`, one per process
//! or machine) and write the image of their union — bit for bit the image of
//! a single render of those samples — and optionally the merged state. A
//! merge that lacks some of the requested samples fails unless
//! `--allow-gaps` accepts it, so that a scheduler's next step never ships a
//! partial image.

use std::ops::Range;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::Args;
use render::image_io::WriteOptions;
use render::render_state::{MAX_SAMPLE_RANGES, SampleSet};

use crate::output::{check_distinct, check_output, write_film_images};
use crate::render_command::warn_about_rejected;
use crate::state_file::{StateLock, read_state, write_state};

/// Options of `mcrender merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// State files of the parts (`render --checkpoint`, or `merge --state`).
    #[arg(required = true, value_name = "PARTS")]
    parts: Vec<PathBuf>,
    /// Output image: .exr (linear float), .pfm, .hdr or .png (sRGB).
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// Also write the per-pixel variance of the mean to FILE.
    #[arg(long, value_name = "FILE")]
    variance: Option<PathBuf>,
    /// Also write the merged state to FILE, to merge again or resume.
    #[arg(long, value_name = "FILE")]
    state: Option<PathBuf>,
    /// Exposure in stops applied to PNG output.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
    /// Write the merge even when the parts do not hold every requested
    /// sample (a part missing or interrupted); without it, that fails.
    #[arg(long)]
    allow_gaps: bool,
}

/// Run `mcrender merge`.
pub fn run(args: &MergeArgs) -> Result<ExitCode> {
    check_output(&args.output, true)?;
    if let Some(path) = &args.variance {
        check_output(path, true)?;
    }
    if let Some(path) = &args.state {
        check_output(path, false)?;
    }
    if !args.exposure.is_finite() {
        bail!(
            "--exposure must be a finite number of stops, got {}",
            args.exposure
        );
    }
    let mut outputs = vec![("-o", args.output.as_path())];
    outputs.extend(args.variance.as_deref().map(|p| ("--variance", p)));
    outputs.extend(args.state.as_deref().map(|p| ("--state", p)));
    check_distinct(&outputs, &args.parts)?;
    // Held until the merge is written: no second process writes this state.
    let _lock = args.state.as_deref().map(StateLock::acquire).transpose()?;
    let (first_path, rest) = args.parts.split_first().expect("clap requires a part");
    let first = read_state(first_path)?;
    let mut header = first.header;
    let mut film = first.film;
    for path in rest {
        let part = read_state(path)?;
        if let Some(mismatch) = header.identity.mismatch(&part.header.identity) {
            bail!(
                "{}: cannot merge: {}",
                path.display(),
                mismatch.describe(
                    &path.display().to_string(),
                    &first_path.display().to_string()
                )
            );
        }
        if let Err(overlap) = header.samples.union(&part.header.samples) {
            bail!(
                "{}: cannot merge: its samples {} overlap samples {}..{} of the parts before it \
                 (each sample must come from one part)",
                path.display(),
                part.header.samples,
                overlap.start,
                overlap.end
            );
        }
        if header.samples.ranges().len() > MAX_SAMPLE_RANGES {
            bail!(
                "{}: cannot merge: the parts' samples would fall into more than \
                 {MAX_SAMPLE_RANGES} separate ranges",
                path.display()
            );
        }
        film.merge(&part.film)?;
        let (a, b) = (&header.requested, &part.header.requested);
        header.requested = a.start.min(b.start)..a.end.max(b.end);
    }
    let held = &header.samples;
    let complete = *held == SampleSet::from_range(header.requested.clone());
    if !complete && !args.allow_gaps {
        bail!(
            "cannot merge: the parts hold samples {held}, not all of the requested {}: \
             a part is missing or was interrupted (resume it with --resume, or pass \
             --allow-gaps to merge what there is)",
            range_text(&header.requested)
        );
    }
    let options = WriteOptions {
        exposure_stops: args.exposure,
        ..WriteOptions::default()
    };
    write_film_images(&film, &args.output, args.variance.as_deref(), &options)?;
    if let Some(path) = &args.state {
        write_state(path, &header, &film)?;
    }
    warn_about_rejected(&film);
    if !complete {
        eprintln!(
            "mcrender: warning: the parts hold samples {held}, not all of {} (--allow-gaps)",
            range_text(&header.requested)
        );
    }
    eprintln!(
        "mcrender: merged {} parts: samples {held} ({} spp) → {}",
        args.parts.len(),
        held.len(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}

fn range_text(range: &Range<u32>) -> String {
    format!("{}..{}", range.start, range.end)
}
