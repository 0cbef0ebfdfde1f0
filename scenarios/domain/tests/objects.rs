//! The object catalogue against SPEC section 4: every public name, sizes as published,
//! volumes and masses by hand, nearest-name suggestions, overrides, the file format's errors.

use std::f32::consts::PI;

use engine::{ShapeDef, Vec3};
use scenarios::objects::{Catalogue, ObjectParams, ObjectSet};
use scenarios::params::ObjectOverrides;

/// SPEC section 4's table, row by row: name and size as published.
const SPEC_TABLE: [(&str, &str); 31] = [
    ("cube_s_s", "30"),
    ("cube_m_s", "35"),
    ("cube_l_s", "40"),
    ("cube_l_r", "55"),
    ("cube_s_r", "25"),
    ("sphere_s_s", "D30"),
    ("sphere_m_s", "D35"),
    ("sphere_l_s", "D40"),
    ("sphere_l_r", "D52"),
    ("sphere_s_r", "D40"),
    ("cylin_s_s", "D30 H30"),
    ("cylin_m_s", "D35 H35"),
    ("cylin_l_s", "D40 H40"),
    ("cylin_l_r", "D26 H63"),
    ("cylin_s_r", "D36 H30"),
    ("cuboid_s_s", "30x10x30"),
    ("cuboid_m_s", "40x20x40"),
    ("cuboid_l_s", "50x30x50"),
    ("cuboid_l_r", "107x37x29"),
    ("cuboid_s_r", "71x16x44"),
    ("cone_s_s", "D10 H30"),
    ("cone_m_s", "D15 H35"),
    ("cone_l_s", "D20 H40"),
    ("cone_l_r", "D8 H17"),
    ("cone_s_r", "D40 H56"),
    ("ellip_s_s", "L30 S20"),
    ("ellip_m_s", "L35 S25"),
    ("ellip_l_s", "L40 S30"),
    ("ellip_l_r", "L60 S45"),
    ("ellip_s_r", "L33 S21"),
    ("irreg", "L40 D16"),
];

fn close(a: f32, b: f32, rel: f32) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn all_31_names_with_their_published_sizes() {
    let c = Catalogue::builtin();
    assert_eq!(c.len(), 31);
    let names: Vec<&str> = SPEC_TABLE.iter().map(|r| r.0).collect();
    assert_eq!(c.names(), names, "names in SPEC order");
    for (name, size) in SPEC_TABLE {
        let o = c.get(name).unwrap();
        assert_eq!(o.size_mm, size, "{name}");
        assert_eq!(o.density, 1000.0);
        assert_eq!(o.friction, 0.5);
        assert_eq!(o.restitution, 0.0);
        // each shape builds in the engine
        assert!(o.volume() > 0.0);
    }
}

#[test]
fn sets_follow_the_name_suffix() {
    let c = Catalogue::builtin();
    for o in c.objects() {
        let expected = if o.name.ends_with("_s") {
            ObjectSet::Sim
        } else if o.name.ends_with("_r") {
            ObjectSet::Real
        } else {
            ObjectSet::Irregular
        };
        assert_eq!(o.set, expected, "{}", o.name);
    }
    assert_eq!(c.in_set(ObjectSet::Sim).count(), 18);
    assert_eq!(c.in_set(ObjectSet::Real).count(), 12);
    assert_eq!(c.in_set(ObjectSet::Irregular).map(|o| o.name.as_str()).collect::<Vec<_>>(), ["irreg"]);
}

#[test]
fn engine_shapes_follow_the_documented_mapping() {
    let c = Catalogue::builtin();
    let shape = |n: &str| c.get(n).unwrap().shape.clone();
    assert_eq!(shape("cube_m_s"), ShapeDef::Box { half_extents: Vec3::splat(0.0175) });
    assert_eq!(shape("sphere_l_r"), ShapeDef::Sphere { radius: 0.026 });
    assert_eq!(shape("cylin_l_r"), ShapeDef::Cylinder { radius: 0.013, half_height: 0.0315 });
    assert_eq!(shape("cuboid_l_r"), ShapeDef::Box { half_extents: Vec3::new(0.0535, 0.0185, 0.0145) });
    assert_eq!(shape("cone_s_r"), ShapeDef::Cone { radius: 0.02, half_height: 0.028 });
    // spheroid: the long axis is local z
    assert_eq!(shape("ellip_l_r"), ShapeDef::Ellipsoid { radii: Vec3::new(0.0225, 0.0225, 0.03) });
    assert_eq!(shape("irreg"), ShapeDef::Capsule { radius: 0.008, half_height: 0.012 });
}

#[test]
fn published_oddities_are_kept() {
    let c = Catalogue::builtin();
    // the real "large" cone is smaller than the real "small" one, as published
    assert!(c.get("cone_l_r").unwrap().volume() < c.get("cone_s_r").unwrap().volume());
    // sphere_s_r (D40) is the same size as sphere_l_s
    assert_eq!(c.get("sphere_s_r").unwrap().shape, c.get("sphere_l_s").unwrap().shape);
}

#[test]
fn volumes_and_masses_by_hand() {
    let c = Catalogue::builtin();
    let mass_g = |n: &str| {
        let o = c.get(n).unwrap();
        o.mass(&o.params()) * 1000.0
    };
    // cube 35 mm: 35^3 mm^3 = 42.875 cm^3 -> 42.875 g at 1 g/cm^3
    assert!(close(mass_g("cube_m_s"), 42.875, 1e-4), "{}", mass_g("cube_m_s"));
    // sphere D52: 4/3 pi 26^3 = 73.62 cm^3
    assert!(close(mass_g("sphere_l_r"), 4.0 / 3.0 * PI * 26f32.powi(3) / 1000.0, 1e-4));
    assert!(close(mass_g("sphere_l_r"), 73.62, 1e-3));
    // cylinder D26 H63: pi 13^2 63 = 33.45 cm^3
    assert!(close(mass_g("cylin_l_r"), 33.45, 1e-3));
    // cuboid 107 x 37 x 29 = 114.81 cm^3
    assert!(close(mass_g("cuboid_l_r"), 114.811, 1e-4));
    // cone D40 H56: pi 20^2 56 / 3 = 23.46 cm^3
    assert!(close(mass_g("cone_s_r"), 23.457, 1e-3));
    // spheroid L60 S45: 4/3 pi 22.5 22.5 30 = 63.62 cm^3
    assert!(close(mass_g("ellip_l_r"), 63.617, 1e-3));
    // capsule L40 D16: pi 8^2 24 + 4/3 pi 8^3 = 4.825 + 2.145 = 6.970 cm^3
    assert!(close(mass_g("irreg"), 6.970, 1e-3));
    // a density override doubles the mass; the catalogue is untouched
    let o = c.get("cube_m_s").unwrap();
    let heavy = o.params().with_overrides(&ObjectOverrides { density: Some(2000.0), ..ObjectOverrides::default() }).unwrap();
    assert!(close(o.mass(&heavy) * 1000.0, 85.75, 1e-4));
    assert_eq!(c.get("cube_m_s").unwrap().density, 1000.0);
}

#[test]
fn unknown_names_suggest_the_nearest() {
    let c = Catalogue::builtin();
    let e = c.get("cube_m").unwrap_err();
    assert_eq!(e.to_string(), "unknown object 'cube_m'; did you mean 'cube_m_s'?");
    assert_eq!(c.get("sphere").unwrap_err().suggestion.as_deref(), Some("sphere_s_s"));
    assert_eq!(c.get("cylinder_m_s").unwrap_err().suggestion.as_deref(), Some("cylin_m_s"));
    assert_eq!(c.get("Cube_L_R").unwrap_err().suggestion.as_deref(), Some("cube_l_r"));
    assert_eq!(c.get("elip_s_r").unwrap_err().suggestion.as_deref(), Some("ellip_s_r"));
    assert_eq!(c.get("irregular").unwrap_err().suggestion.as_deref(), Some("irreg"));
    let far = c.get("banana-split-sundae").unwrap_err();
    assert_eq!(far.suggestion, None);
    assert!(far.to_string().starts_with("unknown object 'banana-split-sundae'; known objects: cube_s_s, cube_m_s,"), "{far}");
}

#[test]
fn overrides_are_checked_and_named() {
    let p = Catalogue::builtin().get("cube_m_s").unwrap().params();
    let set = |friction, density, restitution| p.with_overrides(&ObjectOverrides { friction, density, restitution });
    assert_eq!(set(Some(0.8), None, Some(0.2)), Ok(ObjectParams { density: 1000.0, friction: 0.8, restitution: 0.2 }));
    assert_eq!(set(None, None, None), Ok(p));
    let e = set(None, Some(-1.0), None).unwrap_err();
    assert!(e.starts_with("object.density: must be positive"), "{e}");
    assert!(set(None, None, Some(1.5)).unwrap_err().starts_with("object.restitution: must be in [0, 1]"));
}

#[test]
fn catalogue_files_report_where_they_are_wrong() {
    let defaults = "[defaults]\ndensity = 1000.0\nfriction = 0.5\nrestitution = 0.0\n";
    let ok = format!("{defaults}[[object]]\nname = \"puck\"\nset = \"sim\"\nshape = {{ type = \"cylinder\", diameter = 60, height = 20 }}\nfriction = 0.9\n");
    let c = Catalogue::from_toml_str(&ok, "mine.toml").unwrap();
    assert_eq!(c.get("puck").unwrap().friction, 0.9);
    assert_eq!(c.get("puck").unwrap().size_mm, "D60 H20");

    let unknown_key = format!("{defaults}[[object]]\nname = \"puck\"\nset = \"sim\"\ncolour = \"red\"\nshape = {{ type = \"cube\", edge = 30 }}\n");
    let e = Catalogue::from_toml_str(&unknown_key, "mine.toml").unwrap_err().to_string();
    assert!(e.starts_with("mine.toml:") && e.contains("unknown field `colour`"), "{e}");

    let bad_shape_key = format!("{defaults}[[object]]\nname = \"puck\"\nset = \"sim\"\nshape = {{ type = \"cube\", side = 30 }}\n");
    let e = Catalogue::from_toml_str(&bad_shape_key, "mine.toml").unwrap_err().to_string();
    assert!(e.contains("side"), "{e}");

    let negative = format!("{defaults}[[object]]\nname = \"puck\"\nset = \"sim\"\nshape = {{ type = \"sphere\", diameter = -3 }}\n");
    let e = Catalogue::from_toml_str(&negative, "mine.toml").unwrap_err().to_string();
    assert_eq!(e, "mine.toml:5:1: object 'puck' (#0): shape: diameter: must be a positive length in millimetres, got -3");

    let twice = format!("{defaults}[[object]]\nname = \"a\"\nset = \"sim\"\nshape = {{ type = \"cube\", edge = 30 }}\n[[object]]\nname = \"a\"\nset = \"real\"\nshape = {{ type = \"cube\", edge = 30 }}\n");
    let e = Catalogue::from_toml_str(&twice, "mine.toml").unwrap_err().to_string();
    assert!(e.contains("object 'a' (#1): name: object #0 already has this name"), "{e}");
}
