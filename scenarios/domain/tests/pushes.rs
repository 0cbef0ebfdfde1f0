//! The SoftHand-2's pushes (SPEC 6: push the cluster together) on a floor wide enough for
//! them: the pushed cube ends beside the other, and the round records its pushes. Release
//! mode: `cargo test --release -p scenarios --test pushes`.

use engine::Workspace;
use glam::Vec2;
use scenarios::params::{SettingValue, TrialParams};
use scenarios::protocols::{observe_bin, opo_round, Counting, TrialContext, TrialModel, TrialWorld};
use scenarios::rng::Rng;
use scenarios::strategies::{envelope, ClusterDrag, Strategy};
use scenarios::trial::{scene_seed, CellKey, Protocol, Scenario, TrialSpec};

/// two cubes on a 0.6 x 0.4 m floor
fn spec(trial: u32) -> TrialSpec {
    let object = "cube_m_s".to_string();
    TrialSpec {
        trial_id: trial as u64,
        cell: CellKey { protocol: Protocol::Opo, hand: "softhand2".into(), object: object.clone(), scenario: Scenario::Surface, target: 2 },
        trial,
        seed: 77 + trial as u64,
        scene_seed: scene_seed(5, &object, Scenario::Surface, trial),
        params: TrialParams::of(&[SettingValue::NObjects(2), SettingValue::BinWidth(0.6), SettingValue::BinDepth(0.4)]),
        record: Default::default(),
    }
}

#[test]
fn two_cubes_apart_are_pushed_together_before_the_grasp() {
    let ctx = TrialContext::new();
    let hand = scenarios::hands::HandParams::builtin("softhand2").unwrap();
    let env = envelope(&hand);
    let mut pushed = 0;
    for trial in 0..8 {
        let spec = spec(trial);
        let settings = ctx.settings(&spec.params);
        let scene = ctx.scene(&spec, &settings).unwrap();
        assert_eq!(scene.spec.layout.source.inner, Vec2::new(0.6, 0.4));
        let model = TrialModel::build(&scene, &hand).unwrap();
        let mut ws = Workspace::new();
        let mut world = TrialWorld::new(&model, &scene, &mut ws, 60.0);
        let mut rng = Rng::new(spec.seed);
        let source = model.layout.source;
        let obs = observe_bin(&world, false, &settings, &mut rng);
        let plan = ClusterDrag.plan(&obs, &env, 2).unwrap();
        if plan.pushes.is_empty() {
            continue;
        }
        pushed += 1;
        let apart = |w: &TrialWorld| {
            let at: Vec<_> = w.objects().iter().map(|&b| w.state.body_position(w.model(), b)).collect();
            (at[0] - at[1]).truncate().length()
        };
        let before = apart(&world);
        let mut after = None;
        let mut relook = |w: &TrialWorld, _stopped: &[glam::Vec2], rng: &mut Rng| {
            after = Some(apart(w));
            ClusterDrag.plan(&observe_bin(w, false, &settings, rng), &env, 2)
        };
        let out = opo_round(&mut world, &env, &plan, 2, 0, source.wall_height, Counting::Supported, &mut rng, &mut relook).unwrap();
        let after = after.expect("the round looks again after pushing");
        // two 35 mm cubes side by side are 35 mm apart and the push leaves a 4 mm gap; the
        // curled fingers' fronts are not flat, and a cube pushed off its centre line turns
        // (measured: 44-60 mm after, 0.23-0.4 m before)
        assert!(before > 0.1 && after < 0.07, "trial {trial}: {before:.3} m apart before the push, {after:.3} m after");
        assert_eq!(out.record.pushes as usize, plan.pushes.len());
        assert!(!out.record.feasible, "the answer before acting: not as they lay");
        assert!(out.record.t_approach > 0.0 && (out.record.t_opo - out.record.t_approach - out.record.t_grasp - out.record.t_lift).abs() < 1e-9);
    }
    assert!(pushed >= 3, "only {pushed} of 8 scenes of two cubes on a wide floor were pushed");
}
