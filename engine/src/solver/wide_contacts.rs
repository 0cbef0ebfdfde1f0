//! The wide contact constraints of one step, at the width the processor runs best: eight lanes
//! where it has AVX (checked at run time, once per step, from the standard library's cached
//! answer), four otherwise. Every width gives bitwise the same results as the scalar kernels,
//! so the choice never reaches a result: a sweep gives the same tables on any x86_64 machine.
//!
//! The kernels of `contact_wide.rs` are generic and `#[inline(always)]`: each width's entry
//! points here are where they are compiled, the eight-lane ones with AVX enabled.

use glam::Mat3;

use super::colour::{Colouring, MAX_COLOURS};
use super::contact::ContactStep;
use super::contact_wide::{self, Slots, WideContact};
use super::lanes::F4;
use crate::collide::Manifold;
use crate::state::BodyState;

/// Which contact kernels a step runs (`Workspace::kernels`).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Kernels {
    /// the widest this processor has: eight lanes with AVX, else four
    #[default]
    Widest,
    /// four lanes, whatever the processor
    Four,
    /// every constraint in the scalar kernels, for checking that the wide ones agree
    Scalar,
}

impl Kernels {
    /// Constraints solved side by side: 1 for the scalar kernels.
    pub fn lanes(self) -> usize {
        match self {
            Kernels::Scalar => 1,
            Kernels::Four => 4,
            Kernels::Widest => match widest() {
                Width::None | Width::Four => 4,
                #[cfg(target_arch = "x86_64")]
                Width::Eight => 8,
            },
        }
    }
}

/// The width a step's wide constraints were built at.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
enum Width {
    #[default]
    None,
    Four,
    #[cfg(target_arch = "x86_64")]
    Eight,
}

#[cfg(target_arch = "x86_64")]
type F8 = super::lanes::F8;

/// The wide constraints of a step, at one width.
#[derive(Default)]
pub struct WideContacts {
    width: Width,
    four: Slots<F4, 4>,
    #[cfg(target_arch = "x86_64")]
    eight: Slots<F8, 8>,
}

impl WideContacts {
    /// Builds the constraints of every colour of `colouring` (whose `order` holds manifold
    /// indices) at the width `kernels` asks for. Returns where in `colouring.order` the
    /// constraints left to the scalar kernels start: the overflow run, or all of them.
    pub fn prepare(
        &mut self,
        kernels: Kernels,
        step: &ContactStep,
        manifolds: &[Manifold],
        colouring: &Colouring,
        bodies: &[BodyState],
        inv_inertia: &[Mat3],
    ) -> usize {
        self.four.clear();
        #[cfg(target_arch = "x86_64")]
        self.eight.clear();
        self.width = match kernels {
            Kernels::Scalar => Width::None,
            Kernels::Four => Width::Four,
            Kernels::Widest => widest(),
        };
        match self.width {
            Width::None => return 0,
            Width::Four => contact_wide::prepare(step, manifolds, colouring, bodies, inv_inertia, &mut self.four),
            // SAFETY: `widest` chose eight lanes because the processor has AVX
            #[cfg(target_arch = "x86_64")]
            Width::Eight => unsafe { avx::prepare(step, manifolds, colouring, bodies, inv_inertia, &mut self.eight) },
        }
        colouring.runs[MAX_COLOURS]
    }

    pub fn warm_start(&self, bodies: &mut [BodyState]) {
        match self.width {
            Width::None => {}
            Width::Four => contact_wide::warm_start(self.four.used(), bodies),
            // SAFETY (here and below): eight lanes only where the processor has AVX
            #[cfg(target_arch = "x86_64")]
            Width::Eight => unsafe { avx::warm_start(self.eight.used(), bodies) },
        }
    }

    pub fn solve<const USE_BIAS: bool>(&mut self, step: &ContactStep, bodies: &mut [BodyState]) {
        match self.width {
            Width::None => {}
            Width::Four => contact_wide::solve::<4, F4, USE_BIAS>(step, self.four.used_mut(), bodies),
            #[cfg(target_arch = "x86_64")]
            Width::Eight => unsafe { avx::solve::<USE_BIAS>(step, self.eight.used_mut(), bodies) },
        }
    }

    pub fn apply_restitution(&mut self, step: &ContactStep, bodies: &mut [BodyState]) {
        match self.width {
            Width::None => {}
            Width::Four => contact_wide::apply_restitution(step, self.four.used_mut(), bodies),
            #[cfg(target_arch = "x86_64")]
            Width::Eight => unsafe { avx::apply_restitution(step, self.eight.used_mut(), bodies) },
        }
    }

    /// Writes the accumulated impulses back into the manifolds for next step's warm start.
    pub fn store_impulses(&self, manifolds: &mut [Manifold]) {
        match self.width {
            Width::None => {}
            Width::Four => contact_wide::store_impulses(self.four.used(), manifolds),
            #[cfg(target_arch = "x86_64")]
            Width::Eight => unsafe { avx::store_impulses(self.eight.used(), manifolds) },
        }
    }
}

/// The widest lanes this processor has.
fn widest() -> Width {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        return Width::Eight;
    }
    Width::Four
}

/// The eight-lane kernels, compiled with AVX: call them only where the processor has it.
#[cfg(target_arch = "x86_64")]
mod avx {
    use super::*;

    #[target_feature(enable = "avx")]
    pub fn prepare(step: &ContactStep, manifolds: &[Manifold], colouring: &Colouring, bodies: &[BodyState], inv_inertia: &[Mat3], out: &mut Slots<F8, 8>) {
        contact_wide::prepare(step, manifolds, colouring, bodies, inv_inertia, out)
    }

    #[target_feature(enable = "avx")]
    pub fn warm_start(wide: &[WideContact<F8, 8>], bodies: &mut [BodyState]) {
        contact_wide::warm_start(wide, bodies)
    }

    #[target_feature(enable = "avx")]
    pub fn solve<const USE_BIAS: bool>(step: &ContactStep, wide: &mut [WideContact<F8, 8>], bodies: &mut [BodyState]) {
        contact_wide::solve::<8, F8, USE_BIAS>(step, wide, bodies)
    }

    #[target_feature(enable = "avx")]
    pub fn apply_restitution(step: &ContactStep, wide: &mut [WideContact<F8, 8>], bodies: &mut [BodyState]) {
        contact_wide::apply_restitution(step, wide, bodies)
    }

    #[target_feature(enable = "avx")]
    pub fn store_impulses(wide: &[WideContact<F8, 8>], manifolds: &mut [Manifold]) {
        contact_wide::store_impulses(wide, manifolds)
    }
}
