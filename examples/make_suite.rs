//! Writes a synthetic suite of PEER AT2 files (NGA-West2 header layout, values in g), for
//! end-to-end timing of `quakespec compute` on suites of thousands of records:
//!
//! cargo run --release --example make_suite -- DIR COUNT NPTS
//!
//! The records are the benchmark workload's (src/bench.rs), so content is deterministic.

use std::io::Write;

use quakespec::bench::Workload;
use quakespec::units::G_MPS2;

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: make_suite DIR COUNT NPTS");
        std::process::exit(2);
    }
    let dir = std::path::PathBuf::from(&args[1]);
    let count: usize = args[2].parse().expect("COUNT is a whole number");
    let npts: usize = args[3].parse().expect("NPTS is a whole number");
    std::fs::create_dir_all(&dir)?;
    // Generate in slices of 100 so memory stays small for large suites.
    let mut written = 0;
    while written < count {
        let n = (count - written).min(100);
        let w = Workload {
            records: n,
            samples: npts,
            dt_s: 0.01,
        };
        for (i, r) in w.records().iter().enumerate() {
            let path = dir.join(format!("SYN{:06}.AT2", written + i));
            let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
            writeln!(f, "PEER NGA STRONG MOTION DATABASE RECORD")?;
            writeln!(
                f,
                "Synthetic, quakespec make_suite, record {}, 0",
                written + i
            )?;
            writeln!(f, "ACCELERATION TIME SERIES IN UNITS OF G")?;
            writeln!(f, "NPTS= {npts:6}, DT= {:8.4} SEC", w.dt_s)?;
            for chunk in r.accel_mps2.chunks(5) {
                for a in chunk {
                    write!(f, "{:15.7E}", a / G_MPS2)?;
                }
                writeln!(f)?;
            }
        }
        written += n;
    }
    eprintln!(
        "wrote {count} records of {npts} samples to {}",
        dir.display()
    );
    Ok(())
}
