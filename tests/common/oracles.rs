//! Parsers of the published spectra in data/oracles (README.md there states units and
//! sources), shared by the single-component and the pair tests.

use super::data;

/// One period group of Boore's smc2psa_rot output for the CAT pair (gal = cm/s²).
pub struct BooreRow {
    pub period_s: f64,
    pub aa_gal: [f64; 2],
    pub psa_gal: [f64; 2],
    pub gmroti50_gal: f64,
    pub rotd00_gal: f64,
    pub rotd50_gal: f64,
    pub rotd100_gal: f64,
    pub rotd100_angle_deg: f64,
}

/// The pair-level columns of the CAT row (gal, cm/s, s, degrees).
pub struct BoorePair {
    pub tmax4penalty_s: f64,
    pub gmroti50_angle_deg: f64,
    pub pga_rot50_gal: f64,
    pub pga_rot100_gal: f64,
    pub pgv_rot50_cmps: f64,
    pub pgv_rot100_cmps: f64,
    pub rows: Vec<BooreRow>,
}

/// Parse the A-CAT090/A-CAT180 row of smc2psa_rot's output: pair-level columns named in
/// the header, then after the `damp` column groups of 14 columns per period (PERxx,
/// npts_subset, aa_1_ar, aa_2_ar, psa_1_ar, psa_2_ar, psa_gm_ar, psa_larger_ar, gmroti50,
/// rotd00, rotd50, rotd100, rotd00ang, rotd100ang). The period comes from the data row
/// (labels truncate it).
pub fn boore_cat() -> BoorePair {
    let text = std::fs::read_to_string(data("oracles/smc2psa_rot_gmrot_rot_osc_ts.damp0.050.out"))
        .unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let header = lines
        .iter()
        .find(|l| l.trim_start().starts_with("file1"))
        .unwrap();
    let names: Vec<&str> = header.split_whitespace().collect();
    let row = lines
        .iter()
        .find(|l| l.contains("A-CAT090.AT2.smc"))
        .unwrap();
    let vals: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(names.len(), vals.len(), "header and row align");
    assert_eq!(vals[0], "A-CAT090.AT2.smc");
    assert_eq!(vals[1], "A-CAT180.AT2.smc");
    let column = |name: &str| -> f64 {
        let i = names.iter().position(|n| *n == name).unwrap();
        vals[i].parse().unwrap()
    };
    let damp = names.iter().position(|n| *n == "damp").unwrap();
    assert_eq!(vals[damp].parse::<f64>().unwrap(), 0.05);
    let mut rows = Vec::new();
    let mut i = damp + 1;
    while i + 14 <= names.len() {
        assert!(
            names[i].starts_with("PER"),
            "group starts with PER at column {i}"
        );
        for (k, want) in [
            (2, "aa_1_ar"),
            (4, "psa_1_ar"),
            (8, "gmroti50"),
            (9, "rotd00"),
            (10, "rotd50"),
            (11, "rotd100"),
            (13, "rotd100ang"),
        ] {
            assert_eq!(names[i + k], want, "column {} of the group at {i}", k);
        }
        let f = |k: usize| vals[i + k].parse::<f64>().unwrap();
        rows.push(BooreRow {
            period_s: f(0),
            aa_gal: [f(2), f(3)],
            psa_gal: [f(4), f(5)],
            gmroti50_gal: f(8),
            rotd00_gal: f(9),
            rotd50_gal: f(10),
            rotd100_gal: f(11),
            rotd100_angle_deg: f(13),
        });
        i += 14;
    }
    BoorePair {
        tmax4penalty_s: column("tmax4penalty"),
        gmroti50_angle_deg: column("gmroti50angle"),
        pga_rot50_gal: column("pga_rot50"),
        pga_rot100_gal: column("pga_rot100"),
        pgv_rot50_cmps: column("pgv_rot50"),
        pgv_rot100_cmps: column("pgv_rot100"),
        rows,
    }
}

/// Whether smc2psa_rot printed the period exactly: periods with at most 3 decimals are;
/// others are rounded reciprocals (0.0667 for 1/15 s), off the period Boore used by up to
/// 0.05 %.
pub fn boore_period_exact(period_s: f64) -> bool {
    ((period_s * 1000.0).round() - period_s * 1000.0).abs() < 1e-9
}

/// RSN8883's entry of the PEER NGA-West2 flatfile extract: file names [h1, h2], the 111
/// periods, and per damping the spectra keyed by name (h1, h2, rotd50), PSA in g.
pub struct PeerEntry {
    pub fnames: [String; 2],
    pub periods_s: Vec<f64>,
    /// (damping, key, PSA g per period).
    pub spectra: Vec<(f64, String, Vec<f64>)>,
}

impl PeerEntry {
    pub fn spectrum(&self, damping: f64, key: &str) -> &[f64] {
        &self
            .spectra
            .iter()
            .find(|(d, k, _)| *d == damping && k == key)
            .unwrap_or_else(|| panic!("no {key} at damping {damping}"))
            .2
    }
}

pub fn peer_rsn8883() -> PeerEntry {
    let text =
        std::fs::read_to_string(data("oracles/peer_nga_west2_RSN8883_RSN8884.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let entry = json
        .as_array()
        .unwrap()
        .iter()
        .find(|e| {
            e["rsn"].as_u64() == Some(8883)
                || e["fnames"][0].as_str().unwrap().starts_with("RSN8883")
        })
        .expect("RSN8883 entry");
    let floats = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|p| p.as_f64().unwrap())
            .collect()
    };
    let periods_s = floats(&entry["period"]);
    let mut spectra = Vec::new();
    for s in entry["spectra"].as_array().unwrap() {
        let damping = s["damping"].as_f64().unwrap();
        for (k, v) in s.as_object().unwrap() {
            if k != "damping" {
                let values = floats(v);
                assert_eq!(values.len(), periods_s.len(), "{k}: a PSA per period");
                spectra.push((damping, k.clone(), values));
            }
        }
    }
    PeerEntry {
        fnames: [0, 1].map(|i| entry["fnames"][i].as_str().unwrap().to_string()),
        periods_s,
        spectra,
    }
}
