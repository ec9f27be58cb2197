//! Where peaks are read (`--peaks peer|samples|exact`).
//!
//! The exact recurrence gives the state at the record's samples. The true peak of the
//! piecewise-linear response usually falls between them; how far a tool looks between them
//! moves short-period spectra by percents (docs/NUMERICS.md, "Where peaks are read"):
//!
//! - [`PeakMode::Samples`]: at the samples only. Under-reads by up to 1 − cos(π·dt/T)
//!   (4.9 % at T = 10·dt). Boore's smc2psa_rot reads here.
//! - [`PeakMode::Peer`]: as PEER's NGA-West2 processing (Boore's programs) does: each step is
//!   split into [`peer_substeps`] linear sub-steps of the input and peaks are read at them.
//! - [`PeakMode::Exact`]: the continuous-time maximum of the exact piecewise-linear response,
//!   inside the steps too.

/// Where peaks are read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PeakMode {
    /// PEER NGA-West2's sub-steps (the default: it is what the flatfiles hold).
    #[default]
    Peer,
    /// At the record's samples.
    Samples,
    /// The continuous-time maximum of the exact piecewise-linear response.
    Exact,
}

named_options!(PeakMode, "peak reading",
    Peer => "peer",
    Samples => "samples" | "sample",
    Exact => "exact" | "continuous",
);

/// PEER's sub-steps per record step for period `period_s` at step `dt_s`:
/// ns = max(1, floor(10·dt/T − 0.01) + 1). Boore's Fortran truncates toward zero
/// (`int(10.0*dt/T - 0.01) + 1`); for 10·dt/T < 0.01 truncation gives 1 where floor gives
/// 0, hence the max. ns = 1 (reading at the samples) once T ≥ 10·dt.
pub fn peer_substeps(period_s: f64, dt_s: f64) -> u32 {
    if period_s <= 0.0 {
        return 1;
    }
    let x = 10.0 * dt_s / period_s - 0.01;
    // The most sub-steps a step is split into: T = 1e-4 s at dt = 0.01 s gives 1000.
    // Beyond that a period this short is below any record's content; clamp so a typo
    // cannot ask for billions of sub-steps.
    let ns = (x.floor() + 1.0).clamp(1.0, MAX_PEER_SUBSTEPS as f64);
    ns as u32
}

/// The cap on [`peer_substeps`].
pub const MAX_PEER_SUBSTEPS: u32 = 4096;

impl PeakMode {
    /// Steps each record step is split into for reading peaks: [`peer_substeps`] for
    /// `Peer`, 1 for `Samples` (and for `Exact`, which finds the maximum inside each step
    /// rather than sampling it).
    pub fn substeps(self, period_s: f64, dt_s: f64) -> u32 {
        match self {
            PeakMode::Peer => peer_substeps(period_s, dt_s),
            PeakMode::Samples | PeakMode::Exact => 1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The formula at its edges: ns = 1 from T = 10·dt up (10·dt/T − 0.01 = 0.99), and
    /// 2 just below 10·dt/1.01·… (10·dt/T − 0.01 ≥ 1 ⇔ T ≤ 10·dt/1.01).
    #[test]
    fn peer_substeps_edges() {
        let dt = 0.01;
        assert_eq!(peer_substeps(0.1, dt), 1);
        assert_eq!(peer_substeps(20.0, dt), 1);
        assert_eq!(peer_substeps(10.0 * dt / 1.01 + 1e-9, dt), 1);
        assert_eq!(peer_substeps(10.0 * dt / 1.01 - 1e-9, dt), 2);
        // T = 0.01 s at dt = 0.005 s: floor(5 − 0.01) + 1 = 5.
        assert_eq!(peer_substeps(0.01, 0.005), 5);
        // T = 0.02 s at dt = 0.01 s: floor(4.99) + 1 = 5.
        assert_eq!(peer_substeps(0.02, dt), 5);
        assert_eq!(peer_substeps(1e-9, dt), MAX_PEER_SUBSTEPS);
        assert_eq!(PeakMode::Samples.substeps(0.02, dt), 1);
        assert_eq!(PeakMode::Exact.substeps(0.02, dt), 1);
        assert_eq!("PEER".parse::<PeakMode>(), Ok(PeakMode::Peer));
        assert!(
            "nope"
                .parse::<PeakMode>()
                .unwrap_err()
                .contains("peer, samples or exact")
        );
    }
}
