//! Plots are written as SVG and PNG (with the bundled font) and contain what they should.

use homology_cluster::{plot_barcode, plot_persistence_diagram, plot_trajectories};
use traj_distance::Trajectories;

fn out_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "homology-cluster-plots-{}-{name}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const H0: &[(f64, f64)] = &[(0.0, 0.05), (0.0, 0.1), (0.0, f64::INFINITY)];
const H1: &[(f64, f64)] = &[(0.05, 1.2), (0.1, 0.13), (0.2, 0.22), (0.3, f64::INFINITY)];

#[test]
fn svg_plots() {
    let dir = out_dir("svg");
    let p = dir.join("diagram.svg");
    plot_persistence_diagram(&p, H0, H1, Some(0.6), "persistence").unwrap();
    let svg = std::fs::read_to_string(&p).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("birth") && svg.contains("half-life cut"));
    // 3 H0 and 4 H1 markers (2 essential as triangles), plus legend markers.
    assert!(svg.matches("<circle").count() >= 5);
    assert!(svg.contains("<polygon"), "essential bars are triangles");

    let p = dir.join("barcode.svg");
    plot_barcode(&p, H0, H1, "barcode").unwrap();
    let svg = std::fs::read_to_string(&p).unwrap();
    assert!(svg.contains("filtration value"));
    assert!(svg.matches("<polyline").count() >= H0.len() + H1.len());

    let data: Vec<f64> = (0..4)
        .flat_map(|i| (0..5).flat_map(move |k| [k as f64, i as f64, -(k as f64)]))
        .collect();
    let t = Trajectories::new(&data, 4, 5, 3).unwrap();
    let p = dir.join("trajectories.svg");
    plot_trajectories(&p, &t, &[0, 0, 1, 1], (0, 2), "clusters").unwrap();
    let svg = std::fs::read_to_string(&p).unwrap();
    assert!(svg.contains("cluster 0") && svg.contains("cluster 1") && svg.contains("dim 2"));
    assert!(plot_trajectories(&p, &t, &[0, 0, 1], (0, 2), "x").is_err());
    assert!(plot_trajectories(&p, &t, &[0, 0, 1, 1], (0, 3), "x").is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn png_plots_with_text() {
    let dir = out_dir("png");
    let p = dir.join("diagram.png");
    plot_persistence_diagram(&p, H0, H1, Some(0.6), "persistence").unwrap();
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let p = dir.join("barcode.png");
    plot_barcode(&p, H0, H1, "barcode").unwrap();
    assert!(std::fs::metadata(&p).unwrap().len() > 1000);
    assert!(plot_barcode(&dir.join("x.jpg"), H0, H1, "x").is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}
