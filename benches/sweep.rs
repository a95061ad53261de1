//! Speed of sweeps and batch runs, writing included: a 1e6-point sweep to
//! CSV (formatting to a sink, and the whole CLI to a file), and batch
//! cases per second from a file to a file.

use std::io::Write;

use clap::Parser;
use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use glider_plan::cli::{Cli, run};
use glider_plan::io::rows::{RowFormat, write_sweep_header, write_sweep_row};
use glider_plan::model::{Ecm, Vehicle};
use glider_plan::sweep::{AxisKind, Grid, SpeedMode, blocks_per_chunk, sweep};

const SPEED: &str = "0.2:0.695:0.005";
const GAMMA: &str = "15.5:45.2:0.3";
const DEPTH: &str = "10:1000:10";

fn bench(c: &mut Criterion) {
    let ecm = Ecm::new(&Vehicle::petrel_ii()).unwrap();
    let axes = [
        (AxisKind::Depth, DEPTH),
        (AxisKind::Gamma, GAMMA),
        (AxisKind::Speed, SPEED),
    ];
    let grid = Grid::parse(&axes, SpeedMode::Water, "petrel-ii").unwrap();
    assert_eq!(grid.len(), 1_000_000);
    let dir = tempfile::tempdir().unwrap();

    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.throughput(Throughput::Elements(grid.len()));
    g.bench_function("csv_1e6_to_sink", |b| {
        b.iter(|| {
            let mut sink = std::io::sink();
            let mut head = Vec::new();
            write_sweep_header(RowFormat::Csv, &mut head);
            sink.write_all(&head).unwrap();
            let mut bufs = vec![Vec::new(); blocks_per_chunk()];
            sweep(
                &grid,
                std::slice::from_ref(&ecm),
                0..grid.len(),
                &mut bufs,
                |row, buf| write_sweep_row(RowFormat::Csv, row, buf),
                |buf| {
                    sink.write_all(buf)?;
                    buf.clear();
                    Ok::<_, std::io::Error>(())
                },
                &mut |_, _| {},
            )
            .unwrap();
        })
    });
    let out = dir.path().join("sweep.csv");
    let args = [
        "glider-plan",
        "sweep",
        "--depth",
        DEPTH,
        "--gamma",
        GAMMA,
        "--speed",
        SPEED,
        "--quiet",
        "--output",
        out.to_str().unwrap(),
    ];
    g.bench_function("csv_1e6_cli_to_file", |b| {
        // A new file each time, as a real run writes: removing the last
        // run's output (the kernel freeing its pages) is not timed.
        b.iter_batched(
            || {
                let _ = std::fs::remove_file(&out);
            },
            |_| run(Cli::parse_from(args)).unwrap(),
            BatchSize::PerIteration,
        )
    });
    g.finish();

    // Batch: a mix of feasible and infeasible cases, some with ids.
    let n = 200_000u64;
    let input = dir.path().join("cases.jsonl");
    let mut text = String::new();
    for i in 0..n {
        let v = 0.2 + (i % 50) as f64 * 0.01;
        let gamma = 16 + i % 30;
        let z = 100 + (i % 10) * 100;
        if i % 2 == 0 {
            text += &format!(
                "{{\"id\":{i},\"speed_mps\":{v},\"gamma_deg\":{gamma},\"depth_m\":{z}}}\n"
            );
        } else {
            text += &format!(
                "{{\"speed_mps\":{v},\"gamma_deg\":{gamma},\"depth_m\":{z},\"t_add_s\":600}}\n"
            );
        }
    }
    std::fs::write(&input, text).unwrap();
    let out = dir.path().join("out.jsonl");
    let args = [
        "glider-plan",
        "batch",
        input.to_str().unwrap(),
        "--quiet",
        "--output",
        out.to_str().unwrap(),
    ];
    let mut g = c.benchmark_group("batch");
    g.sample_size(10);
    g.throughput(Throughput::Elements(n));
    g.bench_function("file_to_file_200k", |b| {
        b.iter_batched(
            || {
                let _ = std::fs::remove_file(&out);
            },
            |_| run(Cli::parse_from(args)).unwrap(),
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // Criterion's own charts need system fonts; the numbers are what count.
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
