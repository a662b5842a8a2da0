//! `apply` on a 1,000,000-pose CSV path, file I/O included (read, correct, write, sync,
//! rename), and the same in memory (parse, correct, print) to show what the I/O costs.
//!
//! `cargo bench --bench apply -- --warm-up-time 1 --measurement-time 3`

use std::fmt::Write as _;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use teach_station::apply::{Convention, Correction, Format, PoseFrame, apply_file};
use teach_station::pose;

const POSES: usize = 1_000_000;

/// A CSV path of `POSES` rows, `x,y,z[,w,p,r],speed`, 3 decimals, as a CAM post writes it.
fn write_path(path: &Path, orientation: bool) {
    let mut text = String::with_capacity(POSES * 64);
    text.push_str(if orientation {
        "x,y,z,w,p,r,speed\n"
    } else {
        "x,y,z,speed\n"
    });
    for i in 0..POSES {
        let t = i as f64 * 1e-4;
        let (x, y, z) = (
            1200.0 + 300.0 * t.cos(),
            -150.0 + 300.0 * t.sin(),
            640.0 + 0.01 * (i % 1000) as f64,
        );
        let _ = write!(text, "{x:.3},{y:.3},{z:.3}");
        if orientation {
            let _ = write!(
                text,
                ",{:.3},{:.3},{:.3}",
                -165.0 + (t * 7.0).sin(),
                2.5 * t.cos(),
                90.0 + t % 30.0
            );
        }
        let _ = writeln!(text, ",{}", 10 + i % 5);
    }
    std::fs::write(path, text).expect("write the benchmark path");
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temporary directory");
    let correction = Correction {
        frame: PoseFrame::Base,
        delta: pose::from_fanuc([3.894, -0.055, 1.2, 0.3, -0.4, 1.2]),
    };
    let mut group = c.benchmark_group("apply_csv_1M");
    group.throughput(Throughput::Elements(POSES as u64));
    group.sample_size(10);
    for (name, orientation) in [("xyz", false), ("xyzwpr", true)] {
        let input = dir.path().join(format!("{name}.csv"));
        let output = dir.path().join(format!("{name}_out.csv"));
        write_path(&input, orientation);
        let bytes = std::fs::read(&input).expect("read the benchmark path");
        group.bench_function(format!("{name}_in_memory"), |b| {
            b.iter(|| {
                let applied = Format::Csv
                    .apply(&bytes, &correction)
                    .expect("apply in memory");
                assert_eq!(applied.poses, POSES);
            })
        });
        group.bench_function(name, |b| {
            b.iter(|| {
                let report = apply_file(Some(Format::Csv), &correction, &input, &output)
                    .expect("apply to the benchmark path");
                assert_eq!(report.poses, POSES);
            })
        });
    }
    group.finish();
}

/// The pose arithmetic alone, per pose: what the text handling is measured against.
fn bench_pose(c: &mut Criterion) {
    let delta = pose::from_fanuc([3.894, -0.055, 1.2, 0.3, -0.4, 1.2]);
    let mut group = c.benchmark_group("apply_one_pose");
    for (name, convention, values) in [
        (
            "point",
            Convention::Point,
            [1200.0, -150.0, 640.0, 0.0, 0.0, 0.0, 0.0],
        ),
        (
            "fanuc",
            Convention::Fanuc,
            [1200.0, -150.0, 640.0, -165.0, 2.5, 90.0, 0.0],
        ),
        (
            "abb",
            Convention::Abb,
            [1200.0, -150.0, 640.0, 0.0493, 0.7054, 0.7054, -0.0493],
        ),
    ] {
        let n = convention.count();
        group.bench_function(name, |b| {
            b.iter(|| convention.corrected(std::hint::black_box(&values[..n]), &delta))
        });
    }
    group.finish();
}

criterion_group!(benches, bench, bench_pose);
criterion_main!(benches);
