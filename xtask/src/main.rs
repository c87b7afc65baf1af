//! `cargo xtask`: the project's automation, in Rust (rust-analyzer's xtask pattern).
//!
//! - `cargo xtask identities [--cases N]`: runs the course's identity catalogue with N
//!   degeneracy-biased cases each and prints the verdict table, then the course's worked
//!   examples evaluated by the library.
//! - `cargo xtask gradients [--out DIR]`: colour interpolation strips, one PNG per space.
//! - `cargo xtask runge [--out DIR]`: the Runge-phenomenon plot (PNG).
//! - `cargo xtask texture-study [--out DIR]`: the texture filters' time-vs-error study.
//! - `cargo xtask raster-pictures [--out DIR]`: z-fighting per depth format, fill rule, AA, lines, polygons.
//! - `cargo xtask raytrace-pictures [--out DIR]`: Cornell box (direct, ray cast), Whitted, thin lens.
//! - `cargo xtask ci`: what CI runs (fmt check, clippy with warnings denied, the tests).

// The xtask is a command-line tool: printing is its output (the libraries never print).
#![allow(clippy::print_stdout)]

mod gradients;
mod identities;
mod output;
mod raster_pictures;
mod raytrace_pictures;
mod runge;
mod texture_study;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "xtask", about = "infographe project tasks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check the course's transform identities and print the worked examples.
    Identities {
        /// Random cases per identity (degeneracy-biased generators, fixed seed).
        #[arg(long, default_value_t = 10_000)]
        cases: u32,
    },
    /// Write the colour-interpolation gradient strips (linear RGB, sRGB-encoded, Lab, Oklab).
    Gradients {
        /// Output folder (created if missing).
        #[arg(long, default_value = "out/gradients")]
        out: std::path::PathBuf,
    },
    /// Write the Runge-phenomenon plot: the function, equispaced degree 5 and 9, the Chebyshev fix.
    Runge {
        /// Output folder (created if missing).
        #[arg(long, default_value = "out/runge")]
        out: std::path::PathBuf,
    },
    /// Texture filters on a grazing checkerboard plane against a 256-sample reference: table and PNGs.
    TextureStudy {
        /// Output folder (created if missing).
        #[arg(long, default_value = "out/texture-study")]
        out: std::path::PathBuf,
    },
    /// Rasterizer pictures: z-fighting per depth format, fill-rule coverage, AA patterns, lines, polygons.
    RasterPictures {
        /// Output folder (created if missing).
        #[arg(long, default_value = "out/raster")]
        out: std::path::PathBuf,
    },
    /// Ray-traced pictures: the Cornell box (direct lighting, ray cast), Whitted, thin lens.
    RaytracePictures {
        /// Output folder (created if missing).
        #[arg(long, default_value = "out/raytrace")]
        out: std::path::PathBuf,
    },
    /// Run what CI runs: `cargo fmt --check`, clippy with warnings denied, the tests.
    Ci,
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Identities { cases } => identities::run(cases),
        Command::Gradients { out } => gradients::run(&out),
        Command::Runge { out } => runge::run(&out),
        Command::TextureStudy { out } => texture_study::run(&out),
        Command::RasterPictures { out } => raster_pictures::run(&out),
        Command::RaytracePictures { out } => raytrace_pictures::run(&out),
        Command::Ci => ci(),
    }
}

/// The README's test command and the two static checks, in the order CI runs them.
fn ci() -> Result<()> {
    let steps: [&[&str]; 3] = [
        &["fmt", "--all", "--check"],
        &[
            "clippy",
            "--workspace",
            "--all-targets",
            "--",
            "-D",
            "warnings",
        ],
        &["test", "--workspace"],
    ];
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    for args in steps {
        eprintln!("$ cargo {}", args.join(" "));
        let status = std::process::Command::new(&cargo).args(args).status()?;
        anyhow::ensure!(
            status.success(),
            "`cargo {}` failed ({status})",
            args.join(" ")
        );
    }
    Ok(())
}
