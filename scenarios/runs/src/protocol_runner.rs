//! The protocol runners as the sweep layer's `TrialRunner`: what `mog run` uses.

use engine::Workspace;

use crate::sweep::{check_sweep, SkippedCell, Sweep, SweepError, TrialRunner};
use scenarios::hands::HandParams;
use scenarios::protocols::TrialContext;
use scenarios::strategies::{envelope, HandEnvelope};
use std::collections::BTreeMap;

/// Runs trials through the OPO, APT and PTA protocols with the built-in strategies, or with
/// a user's planner (`ProtocolRunner { context: TrialContext::new().with_planner(..) }`).
#[derive(Default)]
pub struct ProtocolRunner {
    pub context: TrialContext,
}

impl ProtocolRunner {
    pub fn new() -> ProtocolRunner {
        ProtocolRunner::default()
    }
}

impl TrialRunner for ProtocolRunner {
    type Worker = Workspace;

    fn worker(&self) -> Workspace {
        Workspace::new()
    }

    fn run(&self, spec: &scenarios::trial::TrialSpec, worker: &mut Workspace) -> scenarios::trial::TrialRecord {
        self.context.run(spec, worker)
    }

    /// The sweep's own checks, then the cells whose hand has no strategy for them.
    fn validate(&self, sweep: &Sweep) -> Result<Vec<SkippedCell>, SweepError> {
        let mut skipped = check_sweep(sweep)?;
        // each hand's envelope once, not once per cell: the Barrett's takes its fingers'
        // kinematics at 17 openings (about 0.4 ms)
        let cells = sweep.cells();
        let mut envelopes: BTreeMap<&str, HandEnvelope> = BTreeMap::new();
        for cell in &cells {
            let hand = cell.key.hand.as_str();
            if !envelopes.contains_key(hand) {
                let Ok(params) = HandParams::builtin(hand) else { continue };
                envelopes.insert(hand, envelope(&params));
            }
            let env = envelopes[hand];
            let settings = self.context.settings(&cell.params);
            let strategy = settings.strategy_for(&env, cell.key.target.max(1));
            if let Some(reason) = strategy.unsuitable(&env, cell.key.scenario) {
                if !skipped.iter().any(|s: &SkippedCell| s.cell == cell.key && s.variant.is_none_or(|v| v == cell.variant)) {
                    skipped.push(SkippedCell { cell: cell.key.clone(), reason, variant: Some(cell.variant) });
                }
            }
        }
        Ok(skipped)
    }

    fn name(&self) -> &str {
        "protocols"
    }
}
