//! Bad model input gets one clear error naming the body, the field and the value.

use mogbench::engine::{BodyDef, BodyKind, MassDef, MaterialDef, ModelBuilder, Quat, Settings, ShapeDef, Vec3};

fn build_one(def: BodyDef) -> String {
    let mut b = ModelBuilder::new(Settings::default());
    b.add_material(MaterialDef::new("m", 0.5, 0.0));
    b.add_body(def);
    match b.build() {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

#[test]
fn errors_name_the_body_the_field_and_the_value() {
    let e = build_one(BodyDef::new("ball", BodyKind::Dynamic, ShapeDef::Sphere { radius: -0.01 }));
    assert!(e.contains("body 'ball'") && e.contains("shape.radius") && e.contains("-0.01"), "{e}");
    let e = build_one(BodyDef::new("cube", BodyKind::Dynamic, ShapeDef::Box { half_extents: Vec3::new(0.1, 0.1, 0.1) }).with_mass(MassDef::Density(0.0)));
    assert!(e.contains("body 'cube'") && e.contains("density") && e.contains('0'), "{e}");
    let e = build_one(BodyDef::new("tilted", BodyKind::Dynamic, ShapeDef::Sphere { radius: 0.01 }).at(Vec3::ZERO, Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)));
    assert!(e.contains("rotation") && e.contains("unit quaternion"), "{e}");
    let e = build_one(BodyDef::new("floor", BodyKind::Dynamic, ShapeDef::HalfSpace));
    assert!(e.contains("halfspace must be static"), "{e}");
    let e = build_one(BodyDef::new("hull", BodyKind::Dynamic, ShapeDef::Convex { points: vec![Vec3::ZERO, Vec3::X, Vec3::Y, 2.0 * Vec3::X] }));
    assert!(e.contains("points") && e.contains("no volume"), "{e}");
    let e = build_one(BodyDef::new("ok", BodyKind::Dynamic, ShapeDef::Sphere { radius: 0.01 }).with_material(3));
    assert!(e.contains("material"), "{e}");
}

#[test]
fn settings_errors_name_the_field() {
    let b = ModelBuilder::new(Settings { dt: -0.002, ..Settings::default() });
    let e = b.build().err().unwrap().to_string();
    assert!(e.contains("dt") && e.contains("-0.002"), "{e}");
    let b = ModelBuilder::new(Settings { substeps: 0, ..Settings::default() });
    let e = b.build().err().unwrap().to_string();
    assert!(e.contains("substeps"), "{e}");
}

#[test]
fn material_errors_name_the_material_the_field_and_the_value() {
    let mut b = ModelBuilder::new(Settings::default());
    b.add_material(MaterialDef { rolling: -0.001, ..MaterialDef::new("pad", 1.0, 0.0) });
    let e = b.build().err().unwrap().to_string();
    assert_eq!(e, "material 'pad': rolling must be zero or positive [m], got -0.001");
}

#[test]
fn a_negative_stiffness_is_an_error_naming_the_material() {
    let mut b = ModelBuilder::new(Settings::default());
    b.add_material(MaterialDef { stiffness: -5.0, ..MaterialDef::new("pad", 1.0, 0.0) });
    let e = b.build().err().unwrap().to_string();
    assert_eq!(e, "material 'pad': stiffness must be zero or positive [N/m], got -5");
}

#[test]
fn two_stiff_surfaces_combine_in_series_and_one_alone_keeps_its_own() {
    let mut b = ModelBuilder::new(Settings::default());
    let soft = b.add_material(MaterialDef::new("soft", 0.5, 0.0));
    let pad = b.add_material(MaterialDef { stiffness: 3e5, ..MaterialDef::new("pad", 0.5, 0.0) });
    let hard = b.add_material(MaterialDef { stiffness: 6e5, ..MaterialDef::new("hard", 0.5, 0.0) });
    let model = b.build().unwrap();
    assert_eq!(model.combine_materials(soft, soft).stiffness, 0.0);
    assert_eq!(model.combine_materials(soft, pad).stiffness, 3e5);
    assert!((model.combine_materials(pad, hard).stiffness - 2e5).abs() < 1e-2);
}
