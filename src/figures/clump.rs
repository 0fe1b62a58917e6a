//! The clump figure (the paper's Figure 1): a grain's closed surface mesh and the clump of
//! spheres made from it, side by side, both seen along the grain's shortest principal axis S
//! (the L-I plane, as a pebble lies on a table), at the same scale.

use nalgebra::Vector3;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{CAPTION, FigureError, LABEL};
use crate::mesh::{MeshProperties, TriMesh, principal_frame};

/// Figure size [px]: two square panels.
const CLUMP_SIZE: (u32, u32) = (1000, 540);

type Panel<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A square panel of +/- `half` \[mm\] on both axes, L across and I up.
fn panel<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    half: f64,
    caption: String,
) -> Result<Panel<'a, 'b>, FigureError> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, LABEL)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(-half..half, -half..half)?;
    chart
        .configure_mesh()
        .x_desc("along L [mm]")
        .y_desc("along I [mm]")
        .label_style(LABEL)
        .draw()?;
    Ok(chart)
}

/// Mesh `title` (its properties `props`, `volume_error` its clump's) and its clump `spheres`
/// (`[x, y, z, r]` in the mesh's frame and unit, mm), side by side.
pub fn clump_svg(
    title: &str,
    mesh: &TriMesh,
    props: &MeshProperties,
    spheres: &[[f64; 4]],
    volume_error: f64,
) -> Result<String, FigureError> {
    if mesh.triangles.is_empty() || spheres.is_empty() {
        return Err(FigureError::NoData("no mesh or no spheres to draw".into()));
    }
    let (centroid, frame) = principal_frame(mesh, props);
    let local = |p: Vector3<f64>| frame * (p - centroid);
    let vertices: Vec<Vector3<f64>> = mesh.vertices.iter().map(|&v| local(v)).collect();
    // Triangles facing the viewer (on +S), far ones first, shaded by their slope.
    let mut faces: Vec<(f64, [Vector3<f64>; 3], f64)> = mesh
        .triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|i| vertices[i]);
            let n = (b - a).cross(&(c - a)).normalize();
            (n.z > 0.0).then(|| ((a.z + b.z + c.z) / 3.0, [a, b, c], 0.3 + 0.7 * n.z))
        })
        .collect();
    faces.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut balls: Vec<(Vector3<f64>, f64)> = spheres
        .iter()
        .map(|s| (local(Vector3::new(s[0], s[1], s[2])), s[3]))
        .collect();
    balls.sort_by(|x, y| x.0.z.total_cmp(&y.0.z));
    let half = 0.6 * props.dimensions[0];
    let (z_lo, z_hi) = balls
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| {
            (lo.min(b.0.z), hi.max(b.0.z))
        });
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, CLUMP_SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(title, CAPTION)?;
        let (left, right) = root.split_horizontally(CLUMP_SIZE.0 / 2);
        let mut chart = panel(
            &left,
            half,
            format!(
                "mesh: {} triangles, L x I x S = {:.1} x {:.1} x {:.1} mm",
                mesh.triangles.len(),
                props.dimensions[0],
                props.dimensions[1],
                props.dimensions[2]
            ),
        )?;
        chart.draw_series(faces.iter().map(|(_, [a, b, c], shade)| {
            let g = (255.0 * shade) as u8;
            Polygon::new(
                vec![(a.x, a.y), (b.x, b.y), (c.x, c.y)],
                RGBColor(g, g, (g as f64 * 0.9) as u8).filled(),
            )
        }))?;
        let mut chart = panel(
            &right,
            half,
            format!(
                "clump: {} spheres, volume {:+.1}% of the mesh's",
                spheres.len(),
                100.0 * volume_error
            ),
        )?;
        // Circles in data units: the panel's pixels per mm.
        let px_per_mm = (CLUMP_SIZE.0 as f64 / 2.0 - 72.0) / (2.0 * half);
        chart.draw_series(balls.iter().map(|(c, r)| {
            let depth = if z_hi > z_lo {
                (c.z - z_lo) / (z_hi - z_lo)
            } else {
                1.0
            };
            let g = (120.0 + 120.0 * depth) as u8;
            EmptyElement::at((c.x, c.y))
                + Circle::new((0, 0), (r * px_per_mm) as i32, RGBColor(g, g, 255).filled())
                + Circle::new((0, 0), (r * px_per_mm) as i32, BLACK.mix(0.6))
        }))?;
    }
    Ok(svg)
}
