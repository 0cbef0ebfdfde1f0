//! The run-time effort caps of `MotorCommand::VelocityLimited` and `PositionLimited`, which
//! the hands use for settable grip forces: the command's cap applies, never above the joint's
//! `motor_max_effort`.

mod common;

use common::*;
use mogbench::engine::MotorCommand;

#[test]
fn a_limited_velocity_motor_pushes_with_the_command_cap_never_above_the_joint_cap() {
    for (command_cap, expected) in [(20.0f32, 20.0f32), (5.0, 5.0), (500.0, 40.0)] {
        let (mut w, j, pusher, block) = piston(40.0, 0.1, 0.05);
        let model = w.model.clone();
        w.state.set_joint_motor(&model, j, MotorCommand::VelocityLimited { speed: 0.05, max_effort: command_cap });
        w.run_for(0.2);
        assert!((w.state.joint_velocity[j as usize] - 0.05).abs() < 2e-3, "free travel at the commanded speed");
        w.run_for(3.0);
        let force = w.state.pair_normal_force(&model, pusher, block);
        assert!((force - expected).abs() < 0.05 * expected, "cap {command_cap}: contact force {force} N, expected {expected} N");
        assert!((w.state.joint_motor_effort[j as usize] - expected).abs() < 0.02 * expected);
    }
}

#[test]
fn a_limited_position_motor_holds_up_to_its_cap() {
    // a position hold short of the wall holds the block off; a load above the cap pushes it back
    let (mut w, j, pusher, block) = piston(100.0, 0.1, 0.05);
    let model = w.model.clone();
    w.state.set_joint_motor(&model, j, MotorCommand::PositionLimited { target: 0.14, max_speed: 0.05, max_effort: 10.0 });
    w.run_for(1.5);
    assert!((w.state.joint_position[j as usize] - 0.14).abs() < 1e-3, "at the target: {}", w.state.joint_position[j as usize]);
    assert_eq!(w.state.pair_normal_force(&model, pusher, block), 0.0, "the block is not reached");
    // a target beyond the wall: the motor presses with its cap
    w.state.set_joint_motor(&model, j, MotorCommand::PositionLimited { target: 0.2, max_speed: 0.05, max_effort: 10.0 });
    w.run_for(2.0);
    let force = w.state.pair_normal_force(&model, pusher, block);
    assert!((force - 10.0).abs() < 0.5, "pressing with {force} N, cap 10 N");
}
