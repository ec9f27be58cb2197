//! Response-history analysis by modal superposition (Chopra, *Dynamics of Structures*,
//! §13.1–13.2): every mode an SDOF oscillator driven by the ground motion, superposed in
//! time.
//!
//! Mode n of a classically damped structure obeys D̈n + 2ξnωn Ḋn + ωn² Dn = −üg(t)
//! (Chopra eq. 13.1.6), the equation of the SDOF oscillator of period Tn and damping ξn, so
//! Dn(t) is that oscillator's relative displacement. It is integrated by the engine's own
//! exact piecewise-linear recurrence (Nigam & Jennings 1969; [`coefficients::exact`]) at
//! the record's own step: the recurrence is exact for input that is linear between samples,
//! so no sub-step is needed for the histories themselves. The floor displacements are
//! u(t) = Σn Γn φn Dn(t) (eq. 13.1.3 with qn = Γn Dn), and every other response quantity r
//! (storey drift, storey shear, overturning moment, base shear) is linear in u, so
//! r(t) = Σn rn^st Dn(t), rn^st being the static response to the displacement Γn φn (the
//! "modal static response" of §13.1.3, here per unit Dn rather than per unit An = ωn² Dn).
//!
//! So the whole superposition of one record is one matrix product: R = L D, L the
//! (responses × modes) matrix of the rn^st (computed once per structure by
//! [`StaticResponse::of_displacements`]), D the (modes × samples) histories. The product
//! runs through nalgebra's gemm (matrixmultiply's blocked kernels) in blocks of samples that
//! stay in cache, and the peaks |r| are read off each block as it is made.
//!
//! **Peaks are read at the record's samples.** The superposed response between two samples
//! is not the superposition of each mode's own peak, so the within-step maximum of the
//! combination is not sought; at the usual 0.005–0.02 s steps and the periods of buildings
//! the samples miss a peak by at most 1 − cos(π dt/T) of it (0.5 % for dt/T = 1/30).
//!
//! Records × modes is one batch of oscillators: a [`HistoryBackend`] integrates it (the
//! CPU's [`CpuHistories`] spreads it over rayon's threads, one record a task, its modes
//! the inner loop); a GPU backend would implement the same trait.

use std::time::Instant;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::{DampingError, ModalDamping, Modes, StaticResponse, Structure, StructureError};
use crate::grid::Oscillator;
use crate::record::Record;
use crate::response::coefficients;
use crate::response::gpu::GpuBackend;
use crate::response::gpu::history_layout::HistoryInput;
use crate::stats::{self, Summary};

/// Samples of one superposition block: 20 modes × 512 samples of D (80 KiB) and
/// 4·20 + 1 responses × 512 (330 KiB) stay in L2.
const BLOCK_SAMPLES: usize = 512;

/// Records integrated per batch: bounds the histories in memory (64 records of 20 modes ×
/// 8,000 samples are 82 MB) while keeping both cores busy.
pub const DEFAULT_BATCH: usize = 64;

/// A response-history analysis could not run.
#[derive(Debug, thiserror::Error)]
pub enum RhaError {
    #[error(transparent)]
    Structure(#[from] StructureError),
    #[error(transparent)]
    Damping(#[from] DampingError),
    /// A history backend failed for a whole batch (a GPU lost, say).
    #[error("{0}")]
    Backend(String),
}

/// What the superposition needs of a structure: each mode's oscillator and the matrix L of
/// modal static responses.
#[derive(Debug, Clone)]
pub struct RhaModel {
    /// (Tn, ξn) of every mode, longest period first.
    pub oscillators: Vec<Oscillator>,
    /// Degrees of freedom (floors).
    pub n_dof: usize,
    /// Whether the structure is a shear building (storey rows present in [`Self::map`]).
    pub storeys: bool,
    /// Storey heights, m (drift ratio = drift / height), for a shear building.
    pub storey_heights_m: Vec<f64>,
    /// L, responses × modes: the rows are [`Self::rows`]' order.
    pub map: DMatrix<f64>,
}

/// Where each response quantity's rows lie in [`RhaModel::map`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rows {
    pub n_dof: usize,
    pub storeys: bool,
}

impl Rows {
    /// Floor displacements u_j, m: rows 0..N.
    pub fn displacement(&self) -> std::ops::Range<usize> {
        0..self.n_dof
    }
    /// Storey drifts, m; storey shears, N; overturning moments, N·m (shear buildings).
    pub fn drift(&self) -> std::ops::Range<usize> {
        self.n_dof..2 * self.n_dof
    }
    pub fn shear(&self) -> std::ops::Range<usize> {
        2 * self.n_dof..3 * self.n_dof
    }
    pub fn moment(&self) -> std::ops::Range<usize> {
        3 * self.n_dof..4 * self.n_dof
    }
    /// The base shear rᵀ K u, N: the last row.
    pub fn base_shear(&self) -> usize {
        self.count() - 1
    }
    pub fn count(&self) -> usize {
        if self.storeys {
            4 * self.n_dof + 1
        } else {
            self.n_dof + 1
        }
    }
}

impl RhaModel {
    /// The model of `s` with `modes` (all of them, or the first few: superposition keeps
    /// the modes given) damped as `damping` says.
    pub fn new(s: &Structure, modes: &Modes, damping: &ModalDamping) -> Result<RhaModel, RhaError> {
        let ratios = damping.ratios(modes)?;
        let oscillators = modes
            .modes
            .iter()
            .zip(&ratios)
            .map(|(m, &xi)| Oscillator {
                period_s: m.period_s,
                damping: xi,
            })
            .collect();
        let storeys = s.storey_heights_m.is_some();
        let rows = Rows {
            n_dof: s.n_dof(),
            storeys,
        };
        let mut map = DMatrix::zeros(rows.count(), modes.modes.len());
        for (n, mode) in modes.modes.iter().enumerate() {
            // rn^st: the static response to Γn φn (per unit Dn).
            let u = &mode.phi * mode.participation_factor;
            let st = StaticResponse::of_displacements(s, &u);
            let mut col = map.column_mut(n);
            for (j, &x) in st.displacement_m.iter().enumerate() {
                col[rows.displacement().start + j] = x;
            }
            if let Some(sr) = &st.storeys {
                for j in 0..rows.n_dof {
                    col[rows.drift().start + j] = sr.drift_m[j];
                    col[rows.shear().start + j] = sr.shear_n[j];
                    col[rows.moment().start + j] = sr.overturning_moment_nm[j];
                }
            }
            col[rows.base_shear()] = st.base_shear_n;
        }
        Ok(RhaModel {
            oscillators,
            n_dof: s.n_dof(),
            storeys,
            storey_heights_m: s.storey_heights_m.clone().unwrap_or_default(),
            map,
        })
    }

    pub fn rows(&self) -> Rows {
        Rows {
            n_dof: self.n_dof,
            storeys: self.storeys,
        }
    }

    /// The response histories R = L D of one record's modal histories D (modes × samples):
    /// one row per response ([`Self::rows`]), one column per sample. For tests and for
    /// callers that want the histories; [`Self::peaks`] does not form R whole.
    pub fn histories(&self, d: &DMatrix<f64>) -> DMatrix<f64> {
        &self.map * d
    }

    /// The peaks over time |r|max of every response, from the modal histories D, block by
    /// block of samples.
    pub fn peaks(&self, d: &DMatrix<f64>) -> RhaPeaks {
        let n_rows = self.map.nrows();
        let n_samples = d.ncols();
        let mut peak = vec![0.0_f64; n_rows];
        let mut block = DMatrix::<f64>::zeros(n_rows, BLOCK_SAMPLES.min(n_samples.max(1)));
        let mut start = 0;
        while start < n_samples {
            let len = BLOCK_SAMPLES.min(n_samples - start);
            if block.ncols() != len {
                block = DMatrix::zeros(n_rows, len);
            }
            let d_block = d.columns(start, len);
            block.gemm(1.0, &self.map, &d_block, 0.0);
            // Column-major: a column is one sample's responses, contiguous.
            for col in block.as_slice().chunks_exact(n_rows) {
                for (p, &x) in peak.iter_mut().zip(col) {
                    *p = p.max(x.abs());
                }
            }
            start += len;
        }
        RhaPeaks::from_rows(self, &peak)
    }
}

/// The peaks over time of one record's response, SI, absolute values.
#[derive(Debug, Clone, PartialEq)]
pub struct RhaPeaks {
    /// max |u_j|, m, per floor (degree of freedom), base up.
    pub displacement_m: Vec<f64>,
    /// The storey quantities, for a shear building.
    pub storeys: Option<StoreyPeaks>,
    /// max |Vb|, N (Vb = rᵀ K u; the first storey's shear in a shear building).
    pub base_shear_n: f64,
}

/// Peaks of a shear building's storey quantities, one per storey from the base up.
#[derive(Debug, Clone, PartialEq)]
pub struct StoreyPeaks {
    pub drift_m: Vec<f64>,
    /// max |Δj| / hj.
    pub drift_ratio: Vec<f64>,
    pub shear_n: Vec<f64>,
    /// At the base of each storey, N·m.
    pub overturning_moment_nm: Vec<f64>,
}

impl RhaPeaks {
    fn from_rows(model: &RhaModel, peak: &[f64]) -> RhaPeaks {
        let rows = model.rows();
        let storeys = model.storeys.then(|| {
            let drift_m = peak[rows.drift()].to_vec();
            StoreyPeaks {
                drift_ratio: drift_m
                    .iter()
                    .zip(&model.storey_heights_m)
                    .map(|(d, h)| d / h)
                    .collect(),
                drift_m,
                shear_n: peak[rows.shear()].to_vec(),
                overturning_moment_nm: peak[rows.moment()].to_vec(),
            }
        });
        RhaPeaks {
            displacement_m: peak[rows.displacement()].to_vec(),
            storeys,
            base_shear_n: peak[rows.base_shear()],
        }
    }

    /// The roof's (last degree of freedom's) peak displacement, m.
    pub fn roof_displacement_m(&self) -> f64 {
        *self
            .displacement_m
            .last()
            .expect("a structure has a degree of freedom")
    }

    /// The peak overturning moment at the base, N·m, for a shear building.
    pub fn base_overturning_moment_nm(&self) -> Option<f64> {
        self.storeys.as_ref().map(|s| s.overturning_moment_nm[0])
    }
}

/// Integrates the modal histories of a batch of records: records × modes oscillators.
pub trait HistoryBackend: Sync {
    /// What it is, for the summary line.
    fn describe(&self) -> String;

    /// Dn at every sample of each record: one (modes × samples) matrix per record, in
    /// order, column k the state at sample k, from rest (column 0 is zero).
    fn histories(
        &self,
        records: &[Record],
        oscillators: &[Oscillator],
    ) -> Result<Vec<DMatrix<f64>>, RhaError>;
}

/// The CPU: one record a rayon task, its modes advanced together in the inner loop.
#[derive(Debug, Clone, Copy, Default)]
pub struct CpuHistories;

impl HistoryBackend for CpuHistories {
    fn describe(&self) -> String {
        format!(
            "cpu (f64, rayon, {} threads, one record a task)",
            rayon::current_num_threads()
        )
    }

    fn histories(
        &self,
        records: &[Record],
        oscillators: &[Oscillator],
    ) -> Result<Vec<DMatrix<f64>>, RhaError> {
        Ok(records
            .par_iter()
            .map(|r| modal_histories(&r.accel_mps2, r.dt_s, oscillators))
            .collect())
    }
}

/// The GPU: every (record, mode) one invocation of shaders/history.wgsl
/// ([`GpuBackend::displacement_histories`]), records × modes in batches within the
/// adapter's limits, f32 or f64 as the backend was built. f32 keeps each history to
/// ~1e-6 of its peak (the increment form, docs/NUMERICS.md).
impl HistoryBackend for GpuBackend {
    fn describe(&self) -> String {
        crate::response::Backend::describe(self)
    }

    fn histories(
        &self,
        records: &[Record],
        oscillators: &[Oscillator],
    ) -> Result<Vec<DMatrix<f64>>, RhaError> {
        let inputs: Vec<HistoryInput> = records
            .iter()
            .map(|r| HistoryInput {
                accel_mps2: &r.accel_mps2,
                dt_s: r.dt_s,
                oscillators,
            })
            .collect();
        let h = self
            .displacement_histories(&inputs)
            .map_err(|e| RhaError::Backend(e.to_string()))?;
        Ok(h.into_iter()
            .zip(records)
            .map(|(per_osc, r)| {
                DMatrix::from_fn(oscillators.len(), r.accel_mps2.len(), |i, k| per_osc[i][k])
            })
            .collect())
    }
}

/// The exact recurrence for every oscillator of `oscillators` under `accel_mps2` at step
/// `dt_s`, from rest: the (oscillators × samples) displacements. Each step is the
/// reference's own arithmetic ([`crate::response::reference`]: the same products summed in
/// the same order), so a one-mode history equals the reference's to the last bit.
pub fn modal_histories(accel_mps2: &[f64], dt_s: f64, oscillators: &[Oscillator]) -> DMatrix<f64> {
    let m = oscillators.len();
    let n = accel_mps2.len();
    let coeffs: Vec<_> = oscillators
        .iter()
        .map(|&o| coefficients::exact(o, dt_s))
        .collect();
    // Per mode [a11, a12, a21, a22, b0u, b0v, b1u, b1v]: one slice walked by iterators, no
    // bounds checks in the inner loop.
    let c: Vec<[f64; 8]> = coeffs
        .iter()
        .map(|c| {
            let a = c.a();
            [
                a[0][0], a[0][1], a[1][0], a[1][1], c.b0[0], c.b0[1], c.b1[0], c.b1[1],
            ]
        })
        .collect();
    let mut d = DMatrix::<f64>::zeros(m, n);
    if m == 0 {
        return d;
    }
    let mut x = vec![[0.0_f64; 2]; m];
    let data = d.as_mut_slice();
    for (w, out) in accel_mps2.windows(2).zip(data.chunks_exact_mut(m).skip(1)) {
        let (ak, ak1) = (w[0], w[1]);
        for ((c, x), o) in c.iter().zip(x.iter_mut()).zip(out.iter_mut()) {
            let (u, v) = (x[0], x[1]);
            let un = c[0] * u + c[1] * v + c[4] * ak + c[6] * ak1;
            let vn = c[2] * u + c[3] * v + c[5] * ak + c[7] * ak1;
            *x = [un, vn];
            *o = un;
        }
    }
    d
}

/// Seconds spent in each stage, wall time summed over batches.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RhaTimings {
    /// The modal histories (coefficients and the recurrence).
    pub integration_s: f64,
    /// R = L D and its peaks.
    pub superposition_s: f64,
}

/// The peaks of every record's response, in order, by `backend` in batches of `batch`
/// records (the histories of one batch are in memory at once).
pub fn analyse(
    model: &RhaModel,
    records: &[Record],
    backend: &dyn HistoryBackend,
    batch: usize,
) -> Result<(Vec<RhaPeaks>, RhaTimings), RhaError> {
    let mut out = Vec::with_capacity(records.len());
    let mut t = RhaTimings::default();
    for chunk in records.chunks(batch.max(1)) {
        let started = Instant::now();
        let d = backend.histories(chunk, &model.oscillators)?;
        let integrated = Instant::now();
        out.par_extend(d.par_iter().map(|d| model.peaks(d)));
        t.integration_s += (integrated - started).as_secs_f64();
        t.superposition_s += integrated.elapsed().as_secs_f64();
    }
    Ok((out, t))
}

/// One quantity's statistics over the records, per storey (floor) from the base up.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileStats {
    pub per_storey: Vec<Summary>,
}

/// Statistics over a suite of records of each peak quantity, per storey
/// ([`crate::stats::summarize`]: mean, geomean = exp(mean ln x), sample σ of ln x, and
/// Hyndman & Fan type-7 percentiles p16/p50/p84, min, max).
#[derive(Debug, Clone, PartialEq)]
pub struct RhaSuite {
    pub records: usize,
    pub displacement_m: ProfileStats,
    pub drift_m: Option<ProfileStats>,
    pub drift_ratio: Option<ProfileStats>,
    pub shear_n: Option<ProfileStats>,
    pub overturning_moment_nm: Option<ProfileStats>,
    pub base_shear_n: Summary,
}

impl RhaSuite {
    /// The statistics of `peaks` (at least one record, all of one structure).
    pub fn of(peaks: &[RhaPeaks]) -> Option<RhaSuite> {
        let first = peaks.first()?;
        let profile = |get: &dyn Fn(&RhaPeaks) -> &[f64]| ProfileStats {
            per_storey: (0..get(first).len())
                .map(|j| {
                    let v: Vec<f64> = peaks.iter().map(|p| get(p)[j]).collect();
                    stats::summarize(&v).expect("at least one record")
                })
                .collect(),
        };
        let storey = |get: &dyn Fn(&StoreyPeaks) -> &[f64]| {
            first
                .storeys
                .as_ref()
                .map(|_| profile(&|p: &RhaPeaks| get(p.storeys.as_ref().expect("one structure"))))
        };
        let base: Vec<f64> = peaks.iter().map(|p| p.base_shear_n).collect();
        Some(RhaSuite {
            records: peaks.len(),
            displacement_m: profile(&|p| &p.displacement_m),
            drift_m: storey(&|s| &s.drift_m),
            drift_ratio: storey(&|s| &s.drift_ratio),
            shear_n: storey(&|s| &s.shear_n),
            overturning_moment_nm: storey(&|s| &s.overturning_moment_nm),
            base_shear_n: stats::summarize(&base).expect("at least one record"),
        })
    }
}

/// The displacement history of every degree of freedom, u = Σ Γn φn Dn (N × samples), for
/// a record's modal histories: the superposition written the textbook's way, for the tests
/// and anyone who wants u(t) itself.
pub fn floor_displacements(modes: &Modes, d: &DMatrix<f64>) -> DMatrix<f64> {
    let gamma = DVector::from_iterator(
        modes.modes.len(),
        modes.modes.iter().map(|m| m.participation_factor),
    );
    let b = modes.shapes() * DMatrix::from_diagonal(&gamma);
    b * d
}

#[cfg(test)]
mod tests;
