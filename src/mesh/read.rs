//! Reading a triangle mesh from STL (ASCII or binary, `stl_io`), Wavefront OBJ (`tobj`,
//! polygons fanned into triangles) or PLY (ASCII or binary, `ply-rs-bw`: a `vertex` element
//! with `x`, `y`, `z` and a `face` element with `vertex_indices` or `vertex_index`). STL
//! repeats each triangle's corners; identical corners are merged into one vertex (bit for bit,
//! as the tools writing STL repeat them), so that the triangles share edges.

use std::collections::HashMap;
use std::io::Cursor;

use nalgebra::Vector3;

use super::{MeshError, TriMesh};

/// A mesh file's format.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum MeshFormat {
    /// STL, ASCII or binary.
    Stl,
    /// Wavefront OBJ.
    Obj,
    /// PLY (ASCII or binary).
    Ply,
}

impl MeshFormat {
    /// The format a file name's extension names, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        let ext = name.rsplit_once('.')?.1.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(Self::Stl),
            "obj" => Some(Self::Obj),
            "ply" => Some(Self::Ply),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Stl => "STL",
            Self::Obj => "OBJ",
            Self::Ply => "PLY",
        }
    }
}

/// The length unit a mesh's coordinates are in.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Millimetres.
    Mm,
    /// Metres.
    M,
}

impl LengthUnit {
    /// Metres per unit.
    pub fn metres(self) -> f64 {
        match self {
            Self::Mm => 1e-3,
            Self::M => 1.0,
        }
    }
}

/// The mesh in `bytes`, in the file's own units, with at most `max_triangles` triangles
/// (checked before anything else is built from them).
pub fn parse_mesh(
    bytes: &[u8],
    format: MeshFormat,
    max_triangles: usize,
) -> Result<TriMesh, MeshError> {
    let unreadable = |message: String| MeshError::Unreadable {
        format: format.name().into(),
        message,
    };
    let mesh = match format {
        MeshFormat::Stl => {
            let stl =
                stl_io::read_stl(&mut Cursor::new(bytes)).map_err(|e| unreadable(e.to_string()))?;
            budget(stl.faces.len(), max_triangles)?;
            let corners: Vec<Vector3<f64>> = stl
                .faces
                .iter()
                .flat_map(|f| f.vertices.map(|i| stl.vertices[i]))
                .map(|v| Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64))
                .collect();
            merged(&corners)
        }
        MeshFormat::Obj => {
            let options = tobj::LoadOptions {
                triangulate: true,
                ignore_points: true,
                ignore_lines: true,
                ..Default::default()
            };
            let (models, _) = tobj::load_obj_buf(&mut Cursor::new(bytes), &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .map_err(|e| unreadable(e.to_string()))?;
            let triangles: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
            budget(triangles, max_triangles)?;
            let mut mesh = TriMesh {
                vertices: Vec::new(),
                triangles: Vec::with_capacity(triangles),
            };
            for m in &models {
                let offset = mesh.vertices.len();
                mesh.vertices.extend(
                    m.mesh
                        .positions
                        .chunks_exact(3)
                        .map(|p| Vector3::new(p[0], p[1], p[2])),
                );
                mesh.triangles.extend(
                    m.mesh
                        .indices
                        .chunks_exact(3)
                        .map(|t| [0, 1, 2].map(|k| offset + t[k] as usize)),
                );
            }
            mesh
        }
        MeshFormat::Ply => ply(bytes, max_triangles).map_err(unreadable)??,
    };
    if let Some(bad) = mesh
        .triangles
        .iter()
        .flatten()
        .find(|&&i| i >= mesh.vertices.len())
    {
        return Err(unreadable(format!(
            "a triangle refers to vertex {bad} of {}",
            mesh.vertices.len()
        )));
    }
    if let Some(v) = mesh
        .vertices
        .iter()
        .find(|v| !v.iter().all(|x| x.is_finite()))
    {
        return Err(unreadable(format!("a vertex is not finite: {v:?}")));
    }
    Ok(mesh)
}

fn budget(triangles: usize, max: usize) -> Result<(), MeshError> {
    if triangles > max {
        return Err(MeshError::TooManyTriangles { triangles, max });
    }
    Ok(())
}

/// Triangles given by their corners, three by three, with identical corners merged.
fn merged(corners: &[Vector3<f64>]) -> TriMesh {
    let mut index: HashMap<[u64; 3], usize> = HashMap::new();
    let mut vertices = Vec::new();
    let ids: Vec<usize> = corners
        .iter()
        .map(|v| {
            *index.entry(v.map(f64::to_bits).into()).or_insert_with(|| {
                vertices.push(*v);
                vertices.len() - 1
            })
        })
        .collect();
    TriMesh {
        vertices,
        triangles: ids.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
    }
}

/// A PLY file's mesh; the outer error is the file's, the inner one the budget's.
fn ply(bytes: &[u8], max_triangles: usize) -> Result<Result<TriMesh, MeshError>, String> {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut Cursor::new(bytes))
        .map_err(|e| e.to_string())?;
    let scalar = |p: &Property| -> Option<f64> {
        Some(match *p {
            Property::Float(v) => v as f64,
            Property::Double(v) => v,
            Property::Char(v) => v as f64,
            Property::UChar(v) => v as f64,
            Property::Short(v) => v as f64,
            Property::UShort(v) => v as f64,
            Property::Int(v) => v as f64,
            Property::UInt(v) => v as f64,
            _ => return None,
        })
    };
    let list = |p: &Property| -> Option<Vec<usize>> {
        let ints: Vec<i64> = match p {
            Property::ListChar(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUChar(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListShort(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUShort(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListInt(v) => v.iter().map(|&x| x as i64).collect(),
            Property::ListUInt(v) => v.iter().map(|&x| x as i64).collect(),
            _ => return None,
        };
        ints.into_iter().map(|x| usize::try_from(x).ok()).collect()
    };
    let vertices = ply.payload.get("vertex").ok_or("no `vertex` element")?;
    let faces = ply.payload.get("face").ok_or("no `face` element")?;
    let mut mesh = TriMesh {
        vertices: Vec::with_capacity(vertices.len()),
        triangles: Vec::new(),
    };
    for (k, v) in vertices.iter().enumerate() {
        let coordinate = |name: &str| {
            v.get(name)
                .and_then(scalar)
                .ok_or_else(|| format!("vertex {k} has no number `{name}`"))
        };
        mesh.vertices.push(Vector3::new(
            coordinate("x")?,
            coordinate("y")?,
            coordinate("z")?,
        ));
    }
    let polygons: Vec<Vec<usize>> = faces
        .iter()
        .enumerate()
        .map(|(k, f)| {
            f.get("vertex_indices")
                .or_else(|| f.get("vertex_index"))
                .and_then(list)
                .ok_or_else(|| format!("face {k} has no list `vertex_indices` of vertex numbers"))
        })
        .collect::<Result<_, _>>()?;
    let triangles: usize = polygons.iter().map(|p| p.len().saturating_sub(2)).sum();
    if let Err(e) = budget(triangles, max_triangles) {
        return Ok(Err(e));
    }
    for (k, p) in polygons.iter().enumerate() {
        if p.len() < 3 {
            return Err(format!("face {k} has {} vertices", p.len()));
        }
        // A convex polygon as a fan of triangles.
        mesh.triangles
            .extend((1..p.len() - 1).map(|i| [p[0], p[i], p[i + 1]]));
    }
    Ok(Ok(mesh))
}
