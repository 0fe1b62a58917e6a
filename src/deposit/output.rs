//! Output files of a test: final clumps and spheres (CSV), a VTK PolyData of the spheres with
//! their radius as a point attribute (opens in ParaView), and the 8 profiles (CSV); reading
//! the spheres back.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use nalgebra::Vector3;

use super::scene::TestResult;

/// Writes `clumps.csv`, `spheres.csv`, `spheres.vtk` and `profiles.csv` into `dir`.
pub fn write_state(result: &TestResult, dir: &Path) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let mut clumps = csv::Writer::from_path(dir.join("clumps.csv"))?;
    clumps.write_record([
        "id", "template", "scale_m", "x", "y", "z", "qw", "qx", "qy", "qz",
    ])?;
    for (id, c) in result.state.clumps.iter().enumerate() {
        let q = c.orientation.quaternion();
        clumps.write_record([
            id.to_string(),
            c.template.to_string(),
            c.scale.to_string(),
            c.position.x.to_string(),
            c.position.y.to_string(),
            c.position.z.to_string(),
            q.w.to_string(),
            q.i.to_string(),
            q.j.to_string(),
            q.k.to_string(),
        ])?;
    }
    clumps.flush()?;
    let mut spheres = csv::Writer::from_path(dir.join("spheres.csv"))?;
    spheres.write_record(["x", "y", "z", "r"])?;
    for (p, r) in &result.state.spheres {
        spheres.write_record([
            p.x.to_string(),
            p.y.to_string(),
            p.z.to_string(),
            r.to_string(),
        ])?;
    }
    spheres.flush()?;
    let mut vtk = BufWriter::new(File::create(dir.join("spheres.vtk"))?);
    let n = result.state.spheres.len();
    writeln!(
        vtk,
        "# vtk DataFile Version 3.0\nrepose deposit spheres\nASCII\nDATASET POLYDATA"
    )?;
    writeln!(vtk, "POINTS {n} double")?;
    for (p, _) in &result.state.spheres {
        writeln!(vtk, "{} {} {}", p.x, p.y, p.z)?;
    }
    writeln!(vtk, "VERTICES {n} {}", 2 * n)?;
    for k in 0..n {
        writeln!(vtk, "1 {k}")?;
    }
    writeln!(
        vtk,
        "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default"
    )?;
    for (_, r) in &result.state.spheres {
        writeln!(vtk, "{r}")?;
    }
    vtk.flush()?;
    let mut profiles = csv::Writer::from_path(dir.join("profiles.csv"))?;
    profiles.write_record(["direction_deg", "s_m", "h_m"])?;
    for p in &result.profiles {
        for (s, h) in p.s_m.iter().zip(&p.h_m) {
            profiles.write_record([p.direction_deg.to_string(), s.to_string(), h.to_string()])?;
        }
    }
    profiles.flush()?;
    Ok(())
}

/// The spheres (centre, radius) \[m\] of a `spheres.csv` (header `x,y,z,r`, metres; blanks
/// around the fields allowed, as the LAMMPS export's dump writes them).
pub fn read_spheres(path: &Path) -> Result<Vec<(Vector3<f64>, f64)>, csv::Error> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)?
        .deserialize::<(f64, f64, f64, f64)>()
        .map(|row| row.map(|(x, y, z, r)| (Vector3::new(x, y, z), r)))
        .collect()
}
