//! Lanes of f32 values for the wide solver kernels: four in an SSE2 register on x86_64 (part
//! of its baseline, so no target flags are needed), eight in an AVX register on x86_64
//! processors that have it (chosen at run time, `Kernels`), four in plain arrays elsewhere.
//!
//! Every operation is lane-wise and rounds exactly like its scalar counterpart (IEEE single
//! precision, no fused multiply-add; max and min pick the same operand on ties), so a wide
//! kernel that mirrors the expression order of its scalar twin gives bitwise the same
//! results, at any width.

use std::fmt::Debug;
use std::ops::{Add, Mul, Neg, Sub};

/// The larger of two values: `if a > b { a } else { b }`. SSE's `maxps` and the wide `max`
/// follow the same rule (the second operand on ties and NaN), so scalar and wide agree bitwise.
#[inline(always)]
pub fn max(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// The smaller of two values: `if a < b { a } else { b }`, as `minps`.
#[inline(always)]
pub fn min(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// `N` f32 values side by side, each operation lane by lane with the rounding of its scalar
/// counterpart.
pub trait Lanes<const N: usize>: Copy + Default + Debug + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self> {
    const ZERO: Self;
    fn splat(x: f32) -> Self;
    fn from_array(a: [f32; N]) -> Self;
    fn to_array(self) -> [f32; N];
    /// `if self > rhs { self } else { rhs }` lane by lane
    fn max(self, rhs: Self) -> Self;
    /// `if self < rhs { self } else { rhs }` lane by lane
    fn min(self, rhs: Self) -> Self;
    /// `if self > rhs { a } else { b }` lane by lane
    fn select_gt(self, rhs: Self, a: Self, b: Self) -> Self;
    fn sqrt(self) -> Self;
    fn div(self, rhs: Self) -> Self;
}

#[cfg(target_arch = "x86_64")]
pub use x86::F4;
// not public: its operations are AVX instructions, which only the kernels compiled for them
// may run, and only once the processor is known to have them
#[cfg(target_arch = "x86_64")]
pub(crate) use x86::F8;

#[cfg(target_arch = "x86_64")]
mod x86 {
    //! SSE2 (every x86_64 processor) and AVX (most since 2011) registers.
    //!
    //! SAFETY (every intrinsic in this module): SSE2 is part of the x86_64 baseline. The AVX
    //! instructions of `F8` exist only on processors that have AVX: `F8` is used only by the
    //! 8-lane kernels, which are compiled with AVX enabled and called only once
    //! `is_x86_feature_detected!("avx")` said yes (`solver::wide_contacts`).
    use super::Lanes;
    use core::arch::x86_64::*;
    use std::ops::{Add, Mul, Neg, Sub};

    #[inline(always)]
    unsafe fn cmpgt4(a: __m128, b: __m128) -> __m128 {
        _mm_cmpgt_ps(a, b)
    }

    /// the same predicate as `cmpltps` with swapped operands: greater, ordered, quiet
    #[inline(always)]
    unsafe fn cmpgt8(a: __m256, b: __m256) -> __m256 {
        _mm256_cmp_ps::<_CMP_GT_OQ>(a, b)
    }

    /// `impl $trait for $name` by the register intrinsic `$intrinsic`
    macro_rules! lane_operator {
        ($name:ident, $trait:ident, $f:ident, $intrinsic:ident) => {
            impl $trait for $name {
                type Output = $name;
                #[inline(always)]
                fn $f(self, rhs: $name) -> $name {
                    $name(unsafe { $intrinsic(self.0, rhs.0) })
                }
            }
        };
    }

    macro_rules! register_lanes {
        ($name:ident, $reg:ty, $n:literal, $set1:ident, $loadu:ident, $storeu:ident, $add:ident, $sub:ident, $mul:ident, $div:ident,
         $max:ident, $min:ident, $sqrt:ident, $and:ident, $andnot:ident, $or:ident, $xor:ident, $cmpgt:ident) => {
            #[derive(Copy, Clone)]
            #[repr(transparent)]
            pub struct $name($reg);

            impl std::fmt::Debug for $name {
                fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                    self.to_array().fmt(f)
                }
            }

            impl Default for $name {
                fn default() -> $name {
                    $name::ZERO
                }
            }

            impl PartialEq for $name {
                fn eq(&self, other: &$name) -> bool {
                    self.to_array() == other.to_array()
                }
            }

            lane_operator!($name, Add, add, $add);
            lane_operator!($name, Sub, sub, $sub);
            lane_operator!($name, Mul, mul, $mul);

            impl Neg for $name {
                type Output = $name;
                #[inline(always)]
                fn neg(self) -> $name {
                    $name(unsafe { $xor(self.0, $set1(-0.0)) })
                }
            }

            impl Lanes<$n> for $name {
                const ZERO: $name = $name(unsafe { std::mem::transmute::<[f32; $n], $reg>([0.0; $n]) });

                #[inline(always)]
                fn splat(x: f32) -> $name {
                    $name(unsafe { $set1(x) })
                }
                #[inline(always)]
                fn from_array(a: [f32; $n]) -> $name {
                    $name(unsafe { $loadu(a.as_ptr()) })
                }
                #[inline(always)]
                fn to_array(self) -> [f32; $n] {
                    let mut a = [0.0; $n];
                    unsafe { $storeu(a.as_mut_ptr(), self.0) };
                    a
                }
                #[inline(always)]
                fn max(self, rhs: $name) -> $name {
                    $name(unsafe { $max(self.0, rhs.0) })
                }
                #[inline(always)]
                fn min(self, rhs: $name) -> $name {
                    $name(unsafe { $min(self.0, rhs.0) })
                }
                #[inline(always)]
                fn select_gt(self, rhs: $name, a: $name, b: $name) -> $name {
                    unsafe {
                        let mask = $cmpgt(self.0, rhs.0);
                        $name($or($and(mask, a.0), $andnot(mask, b.0)))
                    }
                }
                #[inline(always)]
                fn sqrt(self) -> $name {
                    $name(unsafe { $sqrt(self.0) })
                }
                #[inline(always)]
                fn div(self, rhs: $name) -> $name {
                    $name(unsafe { $div(self.0, rhs.0) })
                }
            }
        };
    }

    register_lanes!(
        F4,
        __m128,
        4,
        _mm_set1_ps,
        _mm_loadu_ps,
        _mm_storeu_ps,
        _mm_add_ps,
        _mm_sub_ps,
        _mm_mul_ps,
        _mm_div_ps,
        _mm_max_ps,
        _mm_min_ps,
        _mm_sqrt_ps,
        _mm_and_ps,
        _mm_andnot_ps,
        _mm_or_ps,
        _mm_xor_ps,
        cmpgt4
    );
    register_lanes!(
        F8,
        __m256,
        8,
        _mm256_set1_ps,
        _mm256_loadu_ps,
        _mm256_storeu_ps,
        _mm256_add_ps,
        _mm256_sub_ps,
        _mm256_mul_ps,
        _mm256_div_ps,
        _mm256_max_ps,
        _mm256_min_ps,
        _mm256_sqrt_ps,
        _mm256_and_ps,
        _mm256_andnot_ps,
        _mm256_or_ps,
        _mm256_xor_ps,
        cmpgt8
    );
}

#[cfg(not(target_arch = "x86_64"))]
pub use plain::F4;

#[cfg(not(target_arch = "x86_64"))]
mod plain {
    //! Plain arrays; the compiler vectorises the lane loops where it can.
    use super::{max, min, Lanes};
    use std::ops::{Add, Mul, Neg, Sub};

    #[derive(Copy, Clone, Debug, Default, PartialEq)]
    #[repr(C, align(16))]
    pub struct F4([f32; 4]);

    macro_rules! binary {
        ($trait:ident, $f:ident, $op:tt) => {
            impl $trait for F4 {
                type Output = F4;
                #[inline(always)]
                fn $f(self, rhs: F4) -> F4 {
                    F4(std::array::from_fn(|l| self.0[l] $op rhs.0[l]))
                }
            }
        };
    }
    binary!(Add, add, +);
    binary!(Sub, sub, -);
    binary!(Mul, mul, *);

    impl Neg for F4 {
        type Output = F4;
        #[inline(always)]
        fn neg(self) -> F4 {
            F4(self.0.map(|x| -x))
        }
    }

    impl Lanes<4> for F4 {
        const ZERO: F4 = F4([0.0; 4]);
        #[inline(always)]
        fn splat(x: f32) -> F4 {
            F4([x; 4])
        }
        #[inline(always)]
        fn from_array(a: [f32; 4]) -> F4 {
            F4(a)
        }
        #[inline(always)]
        fn to_array(self) -> [f32; 4] {
            self.0
        }
        #[inline(always)]
        fn max(self, rhs: F4) -> F4 {
            F4(std::array::from_fn(|l| max(self.0[l], rhs.0[l])))
        }
        #[inline(always)]
        fn min(self, rhs: F4) -> F4 {
            F4(std::array::from_fn(|l| min(self.0[l], rhs.0[l])))
        }
        #[inline(always)]
        fn select_gt(self, rhs: F4, a: F4, b: F4) -> F4 {
            F4(std::array::from_fn(|l| if self.0[l] > rhs.0[l] { a.0[l] } else { b.0[l] }))
        }
        #[inline(always)]
        fn sqrt(self) -> F4 {
            F4(self.0.map(f32::sqrt))
        }
        #[inline(always)]
        fn div(self, rhs: F4) -> F4 {
            F4(std::array::from_fn(|l| self.0[l] / rhs.0[l]))
        }
    }
}

/// 3-vectors, one per lane, stored by component.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct V<F> {
    pub x: F,
    pub y: F,
    pub z: F,
}

impl<F: Copy + Add<Output = F> + Sub<Output = F> + Mul<Output = F>> V<F> {
    /// Transposes one vector per lane into lanes.
    #[inline(always)]
    pub fn from_vecs<const N: usize>(v: [glam::Vec3; N]) -> V<F>
    where
        F: Lanes<N>,
    {
        V { x: F::from_array(v.map(|v| v.x)), y: F::from_array(v.map(|v| v.y)), z: F::from_array(v.map(|v| v.z)) }
    }
    /// Transposes lanes back into one vector per lane.
    #[inline(always)]
    pub fn to_vecs<const N: usize>(self) -> [glam::Vec3; N]
    where
        F: Lanes<N>,
    {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        std::array::from_fn(|l| glam::Vec3::new(x[l], y[l], z[l]))
    }
    /// same order as glam's `Vec3::dot`: (x x') + (y y') + (z z')
    #[inline(always)]
    pub fn dot(self, o: V<F>) -> F {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn scale(self, s: F) -> V<F> {
        V { x: s * self.x, y: s * self.y, z: s * self.z }
    }
    /// same order as glam's `Vec3::cross`
    #[inline(always)]
    pub fn cross(self, o: V<F>) -> V<F> {
        V { x: self.y * o.z - o.y * self.z, y: self.z * o.x - o.z * self.x, z: self.x * o.y - o.x * self.y }
    }
}

impl<F: Add<Output = F>> Add for V<F> {
    type Output = V<F>;
    #[inline(always)]
    fn add(self, o: V<F>) -> V<F> {
        V { x: self.x + o.x, y: self.y + o.y, z: self.z + o.z }
    }
}

impl<F: Sub<Output = F>> Sub for V<F> {
    type Output = V<F>;
    #[inline(always)]
    fn sub(self, o: V<F>) -> V<F> {
        V { x: self.x - o.x, y: self.y - o.y, z: self.z - o.z }
    }
}

/// 3x3 matrices, one per lane, by columns.
#[derive(Copy, Clone, Debug, Default)]
pub struct M<F> {
    pub x_axis: V<F>,
    pub y_axis: V<F>,
    pub z_axis: V<F>,
}

impl<F: Copy + Add<Output = F> + Sub<Output = F> + Mul<Output = F>> M<F> {
    #[inline(always)]
    pub fn from_mats<const N: usize>(m: [glam::Mat3; N]) -> M<F>
    where
        F: Lanes<N>,
    {
        M { x_axis: V::from_vecs(m.map(|m| m.x_axis)), y_axis: V::from_vecs(m.map(|m| m.y_axis)), z_axis: V::from_vecs(m.map(|m| m.z_axis)) }
    }
    /// same order as glam's `Mat3::mul_vec3`: (x_axis v.x + y_axis v.y) + z_axis v.z
    #[inline(always)]
    pub fn mul(&self, v: V<F>) -> V<F> {
        self.x_axis.scale(v.x) + self.y_axis.scale(v.y) + self.z_axis.scale(v.z)
    }
}
