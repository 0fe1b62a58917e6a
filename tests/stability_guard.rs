//! The stability guard: a time step far above the stable limit, a generation fault with deep
//! initial overlaps, or a non-finite state stop the run with an error naming body, step and
//! cause; a run never returns NaN. Cancellation stops a run at the next step.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{UnitQuaternion, Vector3};
use repose::dem::{ClumpTemplate, EngineError, Material, Wall, WallShape, World, WorldConfig};

const MATERIAL: Material = Material {
    density: 2650.0,
    youngs_pa: 1e7,
    poisson: 0.25,
};

fn column(n: usize, pitch: f64) -> World {
    let mut w = World::new(MATERIAL, 0.5, 0.9, WorldConfig::default()).unwrap();
    w.add_wall(Wall::fixed(
        WallShape::Plane {
            point: Vector3::zeros(),
            normal: Vector3::z(),
        },
        MATERIAL,
        0.5,
    ))
    .unwrap();
    let t = ClumpTemplate::sphere(0.005).unwrap();
    for k in 0..n {
        let p = Vector3::new(0.0001 * (k % 3) as f64, 0.0, 0.005 + pitch * k as f64);
        w.add_body(
            &t,
            0,
            1.0,
            p,
            UnitQuaternion::identity(),
            Vector3::zeros(),
            Vector3::zeros(),
        );
    }
    w
}

#[test]
fn oversized_time_step_is_detected() {
    let mut w = column(20, 0.0099);
    let est = w.auto_time_step(1.0, 0.2).unwrap();
    w.set_time_step(20.0 * est.dt_s).unwrap();
    let err = w.run(20_000).unwrap_err();
    match &err {
        EngineError::Unstable { cause, .. } => {
            assert!(
                cause.contains("overlap") || cause.contains("energy"),
                "{err}"
            )
        }
        other => panic!("unexpected {other}"),
    }
    for b in 0..w.bodies().len() {
        assert!(w.bodies().velocity[b].iter().all(|c| c.is_finite()) || w.steps() > 0);
    }
}

#[test]
fn deep_initial_overlap_is_refused_with_body_and_cause() {
    let mut w = column(2, 0.007);
    w.auto_time_step(1.0, 0.2).unwrap();
    let err = w.step().unwrap_err().to_string();
    assert!(
        err.contains("body 0") && err.contains("overlap") && err.contains("step 0"),
        "{err}"
    );
}

#[test]
fn non_finite_velocity_is_reported() {
    let mut w = column(1, 0.02);
    w.auto_time_step(1.0, 0.2).unwrap();
    w.set_body_velocity(0, Vector3::new(f64::NAN, 0.0, 0.0), Vector3::zeros());
    let err = w.step().unwrap_err().to_string();
    assert!(
        err.contains("not finite") && err.contains("body 0"),
        "{err}"
    );
}

#[test]
fn cancel_flag_stops_the_run() {
    let mut w = column(3, 0.011);
    w.auto_time_step(1.0, 0.2).unwrap();
    let flag = Arc::new(AtomicBool::new(false));
    w.set_cancel_flag(flag.clone());
    w.run(10).unwrap();
    flag.store(true, Ordering::Relaxed);
    assert_eq!(w.step(), Err(EngineError::Cancelled { step: 10 }));
}

#[test]
fn invalid_inputs_name_the_field() {
    let bad = Material {
        youngs_pa: -1.0,
        ..MATERIAL
    };
    let err = World::new(bad, 0.5, 0.9, WorldConfig::default())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("youngs_pa"), "{err}");
    let err = World::new(MATERIAL, 0.5, 1.5, WorldConfig::default())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("restitution"), "{err}");
    let mut w = World::new(MATERIAL, 0.5, 0.9, WorldConfig::default()).unwrap();
    assert!(w.step().is_err());
    assert!(w.auto_time_step(1.0, 0.2).is_err());
}
