//! `repose clump` on mesh files the test writes: the JSON answer (spheres in the mesh's unit,
//! the mesh's exact volume against the box's closed form, the accuracy report), a mesh turned
//! inside out mended and noted, and refusals (an open mesh, a missing target) naming the
//! problem with exit code 2.

#[path = "common/meshes.rs"]
mod meshes;

use std::process::Command;

use repose::mesh::TriMesh;

fn obj(m: &TriMesh) -> String {
    let mut s: String = m
        .vertices
        .iter()
        .map(|v| format!("v {} {} {}\n", v.x, v.y, v.z))
        .collect();
    for t in &m.triangles {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    s
}

fn clump(file: &std::path::Path, extra: &[&str]) -> (Option<i32>, serde_json::Value) {
    let o = Command::new(env!("CARGO_BIN_EXE_repose"))
        .args(["clump", "--mesh"])
        .arg(file)
        .args(["--resolution", "40"])
        .args(extra)
        .output()
        .expect("repose clump runs");
    (
        o.status.code(),
        serde_json::from_slice(&o.stdout).unwrap_or_default(),
    )
}

#[test]
fn clump_prints_spheres_and_the_report_or_names_the_problem() {
    let dir = std::env::temp_dir().join(format!("repose-cli-clump-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 30 x 20 x 10 mm box, in mm.
    let cube = meshes::cuboid(30.0, 20.0, 10.0);
    let file = dir.join("box.obj");
    std::fs::write(&file, obj(&cube)).unwrap();
    let (code, answer) = clump(&file, &["--spheres", "8"]);
    assert_eq!(code, Some(0), "{answer}");
    let spheres = answer["spheres"].as_array().expect("spheres");
    assert_eq!(spheres.len(), 8);
    for s in spheres {
        let r = s[3].as_f64().unwrap();
        assert!(
            r > 0.0 && r <= 5.0 + 0.75,
            "a radius in mm, at most half the box's 10 mm: {r}"
        );
    }
    let report = &answer["report"];
    assert_eq!(report["settings"]["units"], "mm");
    assert!((report["mesh"]["volume"].as_f64().unwrap() - 6000.0).abs() < 1e-9);
    assert_eq!(report["accuracy"]["spheres"], 8);
    let error = report["accuracy"]["volume_error"].as_f64().unwrap();
    assert!(error < 0.0 && error > -1.0, "{error}");
    assert!(report["notes"].as_array().unwrap().is_empty());

    // Inside out: mended, and said.
    let mut inverted = cube.clone();
    for t in &mut inverted.triangles {
        t.swap(1, 2);
    }
    let file = dir.join("inverted.obj");
    std::fs::write(&file, obj(&inverted)).unwrap();
    let (code, answer) = clump(&file, &["--volume-error", "0.5"]);
    assert_eq!(code, Some(0), "{answer}");
    assert!(
        answer["report"]["notes"][0]
            .as_str()
            .unwrap()
            .contains("inside out")
    );

    let mut open = cube.clone();
    open.triangles.pop();
    let file = dir.join("open.obj");
    std::fs::write(&file, obj(&open)).unwrap();
    for (extra, problem) in [
        (
            &["--spheres", "4"][..],
            "--mesh: the mesh is not closed: 3 boundary edges",
        ),
        (&[][..], "give --spheres N or --volume-error E"),
        (&["--spheres", "0"][..], "--spheres: must be 1..="),
    ] {
        let (code, answer) = clump(&file, extra);
        assert_eq!(code, Some(2), "{answer}");
        let e = answer["error"].as_str().unwrap();
        assert!(e.starts_with(problem), "{e}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
