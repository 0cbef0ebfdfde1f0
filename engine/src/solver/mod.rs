//! Constraint solvers: contacts in a scalar kernel and its wide twin (four or eight lanes), the
//! colouring that lets lanes run side by side, and the softness every soft constraint shares.

pub mod colour;
pub mod contact;
pub mod contact_wide;
pub mod joint;
pub mod lanes;
pub mod rolling;
mod softness;
pub mod wide_contacts;

pub use colour::{Colouring, MAX_COLOURS};
pub use contact::{ContactConstraint, ContactStep};
pub use contact_wide::WideContact;
pub use softness::Softness;
pub use wide_contacts::{Kernels, WideContacts};

use crate::state::BodyState;

/// Two distinct bodies of the state array, mutably.
#[inline(always)]
pub(crate) fn pair_mut(bodies: &mut [BodyState], a: usize, b: usize) -> (&mut BodyState, &mut BodyState) {
    debug_assert_ne!(a, b);
    if a < b {
        let (lo, hi) = bodies.split_at_mut(b);
        (&mut lo[a], &mut hi[0])
    } else {
        let (lo, hi) = bodies.split_at_mut(a);
        (&mut hi[0], &mut lo[b])
    }
}
