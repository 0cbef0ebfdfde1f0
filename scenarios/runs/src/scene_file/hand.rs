//! `[[hand]]` tables: which model, where its TCP starts, and its timed commands, checked
//! against the model's ranges when the file is read (so a bad force is an input error before
//! anything runs).

use std::path::Path;

use engine::{Quat, Vec3};
use toml::Spanned;

use super::error::{at_span, SceneError};
use super::format::{CommandToml, HandToml, OpenToml};
use scenarios::hands::{HandCommand, HandParams, HandScript, Opening, TimedCommand};

/// One hand of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneHand {
    /// the prefix of its bodies and joints in the outputs: `hand`, then `hand1`, `hand2`, ...
    pub name: String,
    pub params: HandParams,
    /// the TCP's starting pose
    pub position: Vec3,
    pub rotation: Quat,
    pub script: HandScript,
}

/// The name of the `i`-th hand's bodies and joints.
pub fn hand_prefix(i: usize) -> String {
    if i == 0 {
        "hand".to_string()
    } else {
        format!("hand{i}")
    }
}

/// Reads every `[[hand]]`; `dir` is where relative `params` paths start.
pub(super) fn read_hands(hands: &[Spanned<HandToml>], source: &str, text: &str, dir: &Path) -> Result<Vec<SceneHand>, SceneError> {
    let here = |span: std::ops::Range<usize>, what: String| SceneError::input(format!("{}{what}", at_span(source, text, span)));
    let mut out = Vec::with_capacity(hands.len());
    for (i, spanned) in hands.iter().enumerate() {
        let h = spanned.get_ref();
        let model = h.model.get_ref();
        let header = format!("hand #{i} ({model})");

        // the model's parameters: shipped, or from a file of the same form
        let params = match &h.params {
            None => HandParams::builtin(model).map_err(|e| here(h.model.span(), format!("hand #{i}: model: {e}")))?,
            Some(path) => {
                let file = dir.join(path.get_ref());
                let p = HandParams::from_file(&file).map_err(|e| here(path.span(), format!("{header}: params: {e}")))?;
                if p.name() != model {
                    return Err(here(path.span(), format!("{header}: params: the file describes '{}', not '{model}'", p.name())));
                }
                p
            }
        };

        // the TCP pose
        let position = Vec3::from_array(h.position.unwrap_or([0.0; 3]));
        if !position.is_finite() {
            return Err(here(spanned.span(), format!("{header}: position: must be finite")));
        }
        let rotation = match &h.rotation {
            None => Quat::IDENTITY,
            Some(r) => {
                let q = Quat::from_array(*r.get_ref());
                if !(q.is_finite() && (q.length() - 1.0).abs() < 1e-3) {
                    return Err(here(
                        r.span(),
                        format!("{header}: rotation: must be a unit quaternion [x, y, z, w], got {:?} (length {})", r.get_ref(), q.length()),
                    ));
                }
                q.normalize()
            }
        };

        // the commands, each checked alone, then all together against the model
        let mut commands = Vec::new();
        for (k, c) in h.commands.iter().enumerate() {
            let parsed = command(c.get_ref()).map_err(|e| here(c.span(), format!("{header}: commands[{k}]: {e}")))?;
            commands.extend(parsed.into_iter().map(|command| (k, TimedCommand { at: c.get_ref().at, command })));
        }
        let order: Vec<usize> = {
            let mut idx: Vec<usize> = (0..commands.len()).collect();
            idx.sort_by(|&a, &b| commands[a].1.at.total_cmp(&commands[b].1.at));
            idx
        };
        let script = HandScript::new(commands.iter().map(|(_, c)| *c).collect());
        if let Err((j, e)) = script.check(&params) {
            let k = commands[order[j]].0;
            return Err(here(h.commands[k].span(), format!("{header}: commands[{k}]: {e}")));
        }
        out.push(SceneHand { name: hand_prefix(i), params, position, rotation, script });
    }
    Ok(out)
}

/// One command table as hand commands (two for `open` with `spread`).
fn command(c: &CommandToml) -> Result<Vec<HandCommand>, String> {
    if !(c.at.is_finite() && c.at >= 0.0) {
        return Err(format!("at: must be a time in seconds, zero or more, got {}", c.at));
    }
    let actions: Vec<&str> = [("open", c.open.is_some()), ("close", c.close.is_some()), ("move_to", c.move_to.is_some()), ("release", c.release.is_some())]
        .iter()
        .filter(|(_, given)| *given)
        .map(|(name, _)| *name)
        .collect();
    let only = |allowed: &[&str]| -> Result<(), String> {
        for (key, given) in
            [("force", c.force.is_some()), ("speed", c.speed.is_some()), ("acceleration", c.acceleration.is_some()), ("rotation", c.rotation.is_some())]
        {
            if given && !allowed.contains(&key) {
                return Err(format!(
                    "{key}: not an option of this command (its options: {})",
                    if allowed.is_empty() { "none".to_string() } else { allowed.join(", ") }
                ));
            }
        }
        Ok(())
    };
    let spread = c.spread.map(HandCommand::Spread);
    match actions.as_slice() {
        [] => match spread {
            Some(s) => only(&[]).map(|_| vec![s]),
            None => Err("needs one of open, close, move_to, spread, release".into()),
        },
        ["open"] => {
            only(&[])?;
            let opening = match c.open.expect("given") {
                OpenToml::Aperture(a) => Opening::Aperture(a),
                OpenToml::Synergies([close, preshape]) => Opening::Synergies { close, preshape },
            };
            Ok(spread.into_iter().chain([HandCommand::Open(opening)]).collect())
        }
        [one] if spread.is_some() => Err(format!("spread: goes alone or with open, not with {one}")),
        ["close"] => {
            only(&["force", "speed"])?;
            if c.close != Some(true) {
                return Err("close: must be true (open or release to let go)".into());
            }
            Ok(vec![HandCommand::Close { force: c.force, speed: c.speed }])
        }
        ["release"] => {
            only(&[])?;
            if c.release != Some(true) {
                return Err("release: must be true".into());
            }
            Ok(vec![HandCommand::Release])
        }
        ["move_to"] => {
            only(&["speed", "acceleration", "rotation"])?;
            let rotation = c.rotation.map(Quat::from_array);
            Ok(vec![HandCommand::MoveTo { position: Vec3::from_array(c.move_to.expect("given")), rotation, speed: c.speed, acceleration: c.acceleration }])
        }
        many => Err(format!("one action per command, got {}", many.join(" and "))),
    }
}
