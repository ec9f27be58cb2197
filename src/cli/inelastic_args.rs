//! The inelastic spectra's options, shared by `compute` (its inelastic stage) and
//! `inelastic`: the targets, the hysteresis and the strength scan. Each command keeps its
//! own `--method` and `--substeps` (compute's also choose the elastic integrator).

use anyhow::Context;
use quakespec::inelastic::{Hysteresis, Scan, SpectrumOptions};
use quakespec::response::Method;

#[derive(Debug, Clone, clap::Args)]
pub struct InelasticOptionArgs {
    /// Target ductilities μ >= 1 of the constant-ductility rows of inelastic.csv, comma
    /// list ("" for none). compute: none unless given (no inelastic stage); inelastic:
    /// 1,1.5,2,4,6,8 unless given.
    #[arg(long)]
    pub ductility: Option<String>,
    /// Strength reduction factors R = f0/fy of the constant-strength rows, comma list
    /// (none unless given).
    #[arg(long)]
    pub strength_reduction: Option<String>,
    /// epp (elastic-perfectly-plastic, the default) or bilinear:ALPHA (kinematic
    /// hardening, post-yield stiffness ALPHA·k).
    #[arg(long)]
    pub hysteresis: Option<String>,
    /// Points of the strength scan, log-spaced from f̄y = 1 down to --scan-floor
    /// (default 61).
    #[arg(long)]
    pub scan_points: Option<usize>,
    /// The weakest f̄y the scan reaches, R = 1/floor (default 0.01).
    #[arg(long)]
    pub scan_floor: Option<f64>,
    /// The scan stops at the first strength whose μ is at least this many times the
    /// largest target (default 4; "inf": always down to --scan-floor, to look for every
    /// further crossing).
    #[arg(long)]
    pub scan_stop: Option<f64>,
}

/// A comma list of numbers ("" is none).
fn numbers(spec: &str, flag: &str) -> anyhow::Result<Vec<f64>> {
    spec.split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<f64>()
                .with_context(|| format!("{flag}: '{s}' is not a number"))
        })
        .collect()
}

impl InelasticOptionArgs {
    /// Whether a target list was given (`compute` runs its inelastic stage then).
    pub fn targets_given(&self) -> bool {
        self.ductility.is_some() || self.strength_reduction.is_some()
    }

    /// The options given that only a target list gives a use to, by flag name.
    pub fn tuning_given(&self) -> Vec<&'static str> {
        [
            (self.hysteresis.is_some(), "--hysteresis"),
            (self.scan_points.is_some(), "--scan-points"),
            (self.scan_floor.is_some(), "--scan-floor"),
            (self.scan_stop.is_some(), "--scan-stop"),
        ]
        .into_iter()
        .filter_map(|(given, flag)| given.then_some(flag))
        .collect()
    }

    /// The library's options, checked, for `method` and Newmark `substeps` (None: auto);
    /// `default_ductility` stands for an absent --ductility.
    pub fn options(
        &self,
        method: Method,
        substeps: Option<u32>,
        default_ductility: &str,
    ) -> anyhow::Result<SpectrumOptions> {
        let hysteresis: Hysteresis = self
            .hysteresis
            .as_deref()
            .unwrap_or("epp")
            .parse()
            .context("--hysteresis")?;
        let scan = Scan {
            points: self.scan_points.unwrap_or(Scan::default().points),
            floor: self.scan_floor.unwrap_or(Scan::default().floor),
            stop_factor: self.scan_stop.unwrap_or(Scan::default().stop_factor),
        };
        anyhow::ensure!(
            scan.points >= 2 && scan.floor > 0.0 && scan.floor < 1.0 && scan.stop_factor > 1.0,
            "--scan-points must be >= 2, --scan-floor between 0 and 1 (e.g. 0.01) and --scan-stop above 1 (e.g. 4, or inf)"
        );
        let opts = SpectrumOptions {
            hysteresis,
            method,
            substeps,
            scan,
            ductilities: numbers(
                self.ductility.as_deref().unwrap_or(default_ductility),
                "--ductility",
            )?,
            strength_reductions: numbers(
                self.strength_reduction.as_deref().unwrap_or(""),
                "--strength-reduction",
            )?,
        };
        opts.validate()?;
        Ok(opts)
    }
}
