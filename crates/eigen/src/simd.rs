//! The SIMD level of `eigen`'s own kernels (the Gram–Schmidt sweeps of `tall_skinny` and the
//! supernodal triangular solves), and the switch that forces a lower one.
//!
//! By default the kernels run at the widest level the CPU offers, as pulp's
//! [`pulp::Arch::new`] detects it: AVX-512 (`x86-v4`) where it exists, else AVX2 + FMA
//! (`x86-v3`), else scalar. The environment variable [`SIMD_VARIABLE`] (`MODAL_SIMD`), read once
//! per process, caps it: `v3` (AVX2 + FMA even on an AVX-512 CPU), `scalar`, or `auto` (the
//! default). This is how the AVX2 path is measured on an AVX-512 host (`cargo xtask bench`
//! reports the level in its rows' notes). The kernels compute the same bits at every level (the
//! per-entry arithmetic is the same; tested), so the switch changes speed only.
//!
//! faer's own kernels (sparse Cholesky and LDLᵀ, dense products and eigensolvers) are not
//! covered: they dispatch through pulp themselves, at the widest level.

use std::sync::OnceLock;

/// The environment variable that caps the SIMD level: `auto`, `v3` or `scalar`.
pub const SIMD_VARIABLE: &str = "MODAL_SIMD";

/// The level the kernels run at (x86; on other targets the kernels run pulp's own levels and
/// this reports [`SimdLevel::Scalar`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimdLevel {
    /// No vector instructions.
    Scalar,
    /// AVX2 + FMA (pulp's `x86-v3`: 256-bit vectors, 16 registers).
    V3,
    /// AVX-512 (pulp's `x86-v4`: 512-bit vectors, 32 registers).
    V4,
}

impl SimdLevel {
    /// A short name for reports: `scalar`, `avx2` or `avx512`.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::Scalar => "scalar",
            SimdLevel::V3 => "avx2",
            SimdLevel::V4 => "avx512",
        }
    }
}

/// What [`SIMD_VARIABLE`] asks for: `None` for `auto` or unset, or the cap. An unknown value is
/// treated as `auto` (a typo must not make a run slower without saying so: `cargo xtask bench`
/// prints the level it got).
fn requested() -> Option<SimdLevel> {
    match std::env::var(SIMD_VARIABLE).ok()?.trim().to_ascii_lowercase().as_str() {
        "scalar" => Some(SimdLevel::Scalar),
        "v3" | "avx2" => Some(SimdLevel::V3),
        _ => None,
    }
}

/// The pulp dispatcher of the kernels: detected once, capped by [`SIMD_VARIABLE`].
pub(crate) fn arch() -> pulp::Arch {
    static ARCH: OnceLock<pulp::Arch> = OnceLock::new();
    *ARCH.get_or_init(|| capped(pulp::Arch::new(), requested()))
}

fn capped(detected: pulp::Arch, cap: Option<SimdLevel>) -> pulp::Arch {
    match (cap, detected) {
        (Some(SimdLevel::Scalar), _) => pulp::Arch::Scalar,
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        (Some(SimdLevel::V3), pulp::Arch::V4(_)) => {
            pulp::x86::V3::try_new().map_or(pulp::Arch::Scalar, pulp::Arch::V3)
        }
        _ => detected,
    }
}

fn level_of(arch: pulp::Arch) -> SimdLevel {
    match arch {
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        pulp::Arch::V4(_) => SimdLevel::V4,
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        pulp::Arch::V3(_) => SimdLevel::V3,
        _ => SimdLevel::Scalar,
    }
}

/// The level `eigen`'s kernels run at in this process.
pub fn simd_level() -> SimdLevel {
    level_of(arch())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_never_raises_the_level() {
        let detected = pulp::Arch::new();
        assert_eq!(level_of(capped(detected, Some(SimdLevel::Scalar))), SimdLevel::Scalar);
        let v3 = level_of(capped(detected, Some(SimdLevel::V3)));
        assert!(v3 != SimdLevel::V4);
        // A CPU with AVX2 + FMA keeps it under the v3 cap (also when it has AVX-512).
        #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
        if pulp::x86::V3::try_new().is_some() {
            assert_eq!(v3, SimdLevel::V3);
        }
        assert_eq!(level_of(capped(detected, None)), level_of(detected));
    }
}
