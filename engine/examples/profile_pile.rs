//! P100 for 400 steps, for instruction-count profiling (callgrind).
use engine::*;
use std::sync::Arc;
fn main() {
    let steps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(400);
    let substeps: u32 = std::env::args().nth(2).and_then(|s| s.parse().ok()).unwrap_or(4);
    let half = 0.0175;
    let mut b = ModelBuilder::new(Settings { sleeping: false, substeps, ..Settings::default() });
    let m = b.add_material(MaterialDef::new("m", 0.5, 0.0));
    b.add_body(BodyDef::new("ground", BodyKind::Static, ShapeDef::HalfSpace).with_material(m));
    let (w, d, height, t) = (0.30f32, 0.25f32, 0.15f32, 0.005f32);
    let hz = 0.5 * height;
    for (k, (p, h)) in [
        (Vec3::new(0.5 * w + t, 0.0, hz), Vec3::new(t, 0.5 * d + 2.0 * t, hz)),
        (Vec3::new(-0.5 * w - t, 0.0, hz), Vec3::new(t, 0.5 * d + 2.0 * t, hz)),
        (Vec3::new(0.0, 0.5 * d + t, hz), Vec3::new(0.5 * w, t, hz)),
        (Vec3::new(0.0, -0.5 * d - t, hz), Vec3::new(0.5 * w, t, hz)),
    ]
    .into_iter()
    .enumerate()
    {
        b.add_body(BodyDef::new(format!("wall_{k}"), BodyKind::Static, ShapeDef::Box { half_extents: h }).with_material(m).at(p, Quat::IDENTITY));
    }
    let mut k = 0;
    for layer in 0..5 {
        for iy in 0..4 {
            for ix in 0..5 {
                let p = Vec3::new((ix as f32 - 2.0) * 0.056, (iy as f32 - 1.5) * 0.056, 0.03 + 0.05 * layer as f32);
                let rot = Quat::from_rotation_z((37.0 * k as f32).to_radians()) * Quat::from_rotation_x((8.0 * ((k % 3) as f32 - 1.0)).to_radians());
                b.add_body(BodyDef::new(format!("c{k}"), BodyKind::Dynamic, ShapeDef::Box { half_extents: Vec3::splat(half) }).with_material(m).at(p, rot));
                k += 1;
            }
        }
    }
    let mut world = World::new(Arc::new(b.build().unwrap()));
    world.workspace.timing = true;
    let t0 = std::time::Instant::now();
    for _ in 0..steps {
        world.step();
    }
    let t = world.workspace.times();
    println!(
        "{steps} steps in {:.1} ms: collide {:.1} prepare {:.1} solve {:.1} finish {:.1}; pen {:.3} mm",
        t0.elapsed().as_secs_f64() * 1e3,
        t.collide * 1e3,
        t.prepare * 1e3,
        t.solve * 1e3,
        t.finish * 1e3,
        world.state.max_penetration() * 1e3
    );
}
