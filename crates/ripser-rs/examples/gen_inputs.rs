//! Writes the benchmark inputs as Ripser files (for comparisons with other tools):
//! `cargo run --release -p ripser-rs --example gen_inputs -- OUT_DIR`.
#![allow(clippy::print_stdout)]

#[path = "../benches/workloads.rs"]
#[allow(dead_code)]
mod workloads;

use std::io::Write;

fn write_lower(path: &str, n: usize, lower: &[f32]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut k = 0;
    for i in 0..n {
        let row: Vec<String> = lower[k..k + i].iter().map(|x| format!("{x:.9e}")).collect();
        k += i;
        writeln!(f, "{}", row.join(","))?;
    }
    Ok(())
}

fn write_cloud(path: &str, dim: usize, c: &[f64]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    for p in c.chunks(dim) {
        let row: Vec<String> = p.iter().map(|x| format!("{x:.9e}")).collect();
        writeln!(f, "{}", row.join(","))?;
    }
    Ok(())
}

fn main() -> std::io::Result<()> {
    let dir = std::env::args().nth(1).unwrap_or_else(|| ".".into());
    for n in [1000usize, 2500, 5000] {
        write_lower(
            &format!("{dir}/traj_{n}.ldm"),
            n,
            &workloads::trajectory_lower(n, 25, 1),
        )?;
    }
    for n in [1000usize, 2000, 4000] {
        write_cloud(
            &format!("{dir}/pc3_{n}.txt"),
            3,
            &workloads::random_cloud(n, 3, 2),
        )?;
        write_cloud(
            &format!("{dir}/pc12_{n}.txt"),
            12,
            &workloads::random_cloud(n, 12, 3),
        )?;
    }
    write_cloud(
        &format!("{dir}/sphere_400.txt"),
        3,
        &workloads::sphere(400, 4),
    )?;
    write_cloud(
        &format!("{dir}/torus_400.txt"),
        3,
        &workloads::torus(400, 5),
    )?;
    println!("written to {dir}");
    Ok(())
}
