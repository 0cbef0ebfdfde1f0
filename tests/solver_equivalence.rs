//! Equivalences: the wide contact kernels, at four lanes and at the widest the processor has
//! (eight with AVX), against their scalar twins, bitwise.

mod common;

use common::*;
use mogbench::engine::{Kernels, Quat, ShapeDef, State, Vec3, Workspace};

#[test]
fn wide_contact_kernels_match_the_scalar_twins_bitwise() {
    // a mixed pile: many colours, partly filled lanes, manifolds of one to four points
    let mut b = builder(false);
    let m = material(&mut b, "m", 0.5, 0.3);
    ground(&mut b, m);
    bin(&mut b, m, 0.20, 0.20, 0.12);
    let shapes = [
        cube(0.0175),
        ShapeDef::Sphere { radius: 0.0175 },
        ShapeDef::Cylinder { radius: 0.0175, half_height: 0.0175 },
        ShapeDef::Capsule { radius: 0.008, half_height: 0.012 },
        ShapeDef::Ellipsoid { radii: Vec3::new(0.02, 0.015, 0.012) },
    ];
    for k in 0..40 {
        let p = Vec3::new(((k % 4) as f32 - 1.5) * 0.045, (((k / 4) % 4) as f32 - 1.5) * 0.045, 0.03 + 0.045 * (k / 16) as f32);
        let rot = Quat::from_rotation_z(0.6 * k as f32) * Quat::from_rotation_x(0.1 * ((k % 3) as f32 - 1.0));
        dynamic(&mut b, &format!("o{k}"), shapes[k % shapes.len()].clone(), m, p, rot);
    }
    let model = model(b);
    let run = |kernels: Kernels| {
        let mut state = State::new(&model);
        let mut ws = Workspace::new();
        ws.kernels = kernels;
        for _ in 0..400 {
            mogbench::engine::step(&model, &mut state, &mut ws);
        }
        state
    };
    let scalar = run(Kernels::Scalar);
    assert!(scalar.contact_count() > 40, "the scene should be in contact, has {} points", scalar.contact_count());
    for kernels in [Kernels::Four, Kernels::Widest] {
        let wide = run(kernels);
        for i in 0..model.body_count() {
            assert_eq!(wide.body_center[i].to_array().map(f32::to_bits), scalar.body_center[i].to_array().map(f32::to_bits), "{kernels:?}: body {i} position");
            assert_eq!(
                wide.body_velocity[i].to_array().map(f32::to_bits),
                scalar.body_velocity[i].to_array().map(f32::to_bits),
                "{kernels:?}: body {i} velocity"
            );
            assert_eq!(
                wide.body_rotation[i].to_array().map(f32::to_bits),
                scalar.body_rotation[i].to_array().map(f32::to_bits),
                "{kernels:?}: body {i} rotation"
            );
        }
    }
}
