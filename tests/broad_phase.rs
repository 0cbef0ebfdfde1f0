//! The broad phase finds every pair of overlapping grown boxes with a moving body and no
//! other: checked against all pairs tested one by one, on two bins side by side along y (a
//! trial's layout) with a settling pile of every shape in one and a few objects in the other,
//! awake and asleep.

mod common;

use common::*;
use mogbench::engine::collide::{is_active, may_collide, BroadPhase};
use mogbench::engine::model::ShapeKind;
use mogbench::engine::{step, Model, Quat, ShapeDef, State, Vec3, Workspace};

const MARGIN: f32 = 0.002;

/// Every pair (a < b) of bodies other than half-spaces whose boxes, grown by `MARGIN`,
/// overlap, with a moving body, that may collide: tested one by one.
fn pairs_one_by_one(model: &Model, state: &State) -> Vec<(u32, u32)> {
    let n = model.body_count();
    let boxed = |i: usize| !matches!(model.body_shape()[i].kind, ShapeKind::HalfSpace);
    let bounds = |i: usize| {
        let origin = state.body_position(model, i as u32);
        let half = model.body_shape()[i].world_half_extents(state.body_rotation[i]) + Vec3::splat(MARGIN);
        (origin - half, origin + half)
    };
    let mut pairs = Vec::new();
    for i in (0..n).filter(|&i| boxed(i)) {
        for j in (i + 1..n).filter(|&j| boxed(j)) {
            let ((lo_i, hi_i), (lo_j, hi_j)) = (bounds(i), bounds(j));
            let overlap = lo_i.cmple(hi_j).all() && lo_j.cmple(hi_i).all();
            if overlap && (is_active(model, state, i) || is_active(model, state, j)) && may_collide(model, i, j) {
                pairs.push((i as u32, j as u32));
            }
        }
    }
    pairs
}

#[test]
fn the_broad_phase_finds_the_pairs_that_testing_one_by_one_finds() {
    let mut b = builder(true);
    let m = material(&mut b, "m", 0.5, 0.0);
    let ground = ground(&mut b, m);
    bin(&mut b, m, 0.30, 0.20, 0.10);
    bin_at(&mut b, m, "target_wall", 0.45, 0.30, 0.20, 0.10);
    let shapes = [
        cube(0.0175),
        ShapeDef::Sphere { radius: 0.0175 },
        ShapeDef::Cylinder { radius: 0.0175, half_height: 0.0175 },
        ShapeDef::Capsule { radius: 0.01, half_height: 0.015 },
        ShapeDef::Ellipsoid { radii: Vec3::new(0.02, 0.015, 0.01) },
        ShapeDef::Box { half_extents: Vec3::new(0.02, 0.01, 0.02) },
    ];
    // 30 in the source bin, 6 in the other
    for k in 0..36 {
        let (x, y, z) = if k < 30 {
            (((k % 5) as f32 - 2.0) * 0.05, (((k / 5) % 3) as f32 - 1.0) * 0.05, 0.03 + 0.05 * (k / 15) as f32)
        } else {
            (((k % 3) as f32 - 1.0) * 0.06, 0.45 + 0.05 * ((k / 3) % 2) as f32, 0.03)
        };
        let rot = Quat::from_rotation_z(0.37 * k as f32) * Quat::from_rotation_x(0.14 * ((k % 3) as f32 - 1.0));
        dynamic(&mut b, &format!("o{k}"), shapes[k % shapes.len()].clone(), m, Vec3::new(x, y, z), rot);
    }
    let model = model(b);
    let mut state = State::new(&model);
    let mut ws = Workspace::new();
    let margins = vec![MARGIN; model.body_count()];
    let (mut checked, mut asleep_seen) = (0, false);
    for s in 0..=1500 {
        if s % 150 == 0 {
            let expected = pairs_one_by_one(&model, &state);
            assert!(s == 0 || expected.len() >= 20, "step {s}: the settled scene should have pairs, has {}", expected.len());
            let mut broad = BroadPhase::default();
            broad.update(&model, &state, &margins);
            let found: Vec<(u32, u32)> = broad.pairs.iter().copied().filter(|&(a, b)| a != ground && b != ground).collect();
            assert_eq!(found, expected, "step {s}");
            asleep_seen |= state.awake_count(&model) < 36;
            checked += 1;
        }
        step(&model, &mut state, &mut ws);
    }
    assert_eq!(checked, 11);
    assert!(asleep_seen, "some objects should have fallen asleep, so that pairs of resting bodies are left out");
}
