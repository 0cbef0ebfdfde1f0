//! Why a round missed: the hand's grip at each stage of the round, reduced to one
//! `RoundFailure`. The stages are the close up to its first stall (`at_contact`: every object
//! a link pressed on in any step of it), the end of the close and any re-grasp (`at_close`:
//! the objects the links press on then), the end of the
//! lift (`after_lift`) and the end of the hold (`after_hold`, the round's count, both by the
//! trial's counting rule), and whether the hand came down on the objects in the descent.
//!
//! The first stage that falls short names the failure: a round whose hand came down on the
//! objects failed in the approach (the fingers then close from on top of what stopped them,
//! or, driven on by a direct descent, press on whatever they crushed, which says nothing of a
//! grasp); one that gripped fewer than p at the end of the
//! close failed in the close (closed on nothing, squeezed objects out, or reached too few);
//! one that gripped enough lost them in the lift or the hold.

use crate::trial::RoundFailure;

/// What the hand held at each stage of one round (object indices or ids; only counts and
/// membership matter).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RoundStages {
    pub p: u32,
    /// the hand came down on the objects: they stopped the descent above the grasp depth
    /// (force-limited or guarded), or pushed a direct one back up with more than the arm's
    /// guard force
    pub landed: bool,
    pub at_contact: Vec<u32>,
    pub at_close: Vec<u32>,
    pub after_lift: Vec<u32>,
    pub after_hold: Vec<u32>,
}

impl RoundStages {
    pub fn failure(&self) -> RoundFailure {
        let (p, q) = (self.p as usize, self.after_hold.len());
        if q == p {
            return RoundFailure::None;
        }
        if q > p {
            return RoundFailure::ExtraObjects;
        }
        // a hand that came down on the objects failed there, whatever its fingers pressed on
        // afterwards: driven on into the pile, the pads grip what they crushed under them
        if self.landed {
            return RoundFailure::ApproachBlocked;
        }
        if self.at_close.len() < p {
            if self.at_close.is_empty() && self.at_contact.is_empty() {
                RoundFailure::ClosedOnNothing
            } else if self.at_contact.iter().any(|o| !self.at_close.contains(o)) {
                RoundFailure::SqueezedOut
            } else {
                RoundFailure::TooFew
            }
        } else if self.after_lift.len() < p {
            RoundFailure::DroppedInLift
        } else {
            RoundFailure::DroppedInHold
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stages(p: u32, landed: bool, at_contact: &[u32], at_close: &[u32], after_lift: &[u32], after_hold: &[u32]) -> RoundStages {
        RoundStages { p, landed, at_contact: at_contact.into(), at_close: at_close.into(), after_lift: after_lift.into(), after_hold: after_hold.into() }
    }

    #[test]
    fn the_first_stage_that_falls_short_names_the_failure() {
        use RoundFailure::*;
        let cases = [
            (stages(2, false, &[1, 2], &[1, 2], &[1, 2], &[1, 2]), None),
            (stages(1, false, &[1, 2], &[1, 2], &[1, 2], &[1, 2]), ExtraObjects),
            (stages(2, true, &[1], &[1], &[1], &[1]), ApproachBlocked),
            (stages(2, false, &[], &[], &[], &[]), ClosedOnNothing),
            (stages(2, false, &[1, 2], &[1], &[1], &[1]), SqueezedOut),
            (stages(2, false, &[1], &[1], &[1], &[1]), TooFew),
            (stages(2, false, &[1, 2], &[1, 2], &[1], &[1]), DroppedInLift),
            (stages(2, false, &[1, 2], &[1, 2], &[1, 2], &[2]), DroppedInHold),
            // a landing is the reason even when the fingers then pressed on enough
            (stages(2, true, &[1, 2], &[1, 2], &[1], &[1]), ApproachBlocked),
            (stages(2, false, &[1, 2], &[1, 2], &[1], &[1]), DroppedInLift),
            // and not when the round held p all the same
            (stages(2, true, &[1, 2], &[1, 2], &[1, 2], &[1, 2]), None),
        ];
        for (s, expected) in cases {
            assert_eq!(s.failure(), expected, "{s:?}");
        }
    }
}
