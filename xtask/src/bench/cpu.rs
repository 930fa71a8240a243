//! Wall and CPU time of a closure, best of N.

use std::time::Instant;

/// Wall and process CPU seconds of one run.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// Wall-clock seconds.
    pub wall: f64,
    /// User + system CPU seconds of the whole process (all threads), if readable.
    pub cpu: Option<f64>,
}

/// Run `f` `repeat` times; return the best wall time and the best CPU time (each minimised on
/// its own), and the last result.
pub fn best_of<T>(repeat: usize, mut f: impl FnMut() -> T) -> (Timing, T) {
    let (mut best, mut last) = timed(&mut f);
    for _ in 1..repeat {
        let (t, r) = timed(&mut f);
        best.wall = best.wall.min(t.wall);
        best.cpu = match (best.cpu, t.cpu) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        last = r;
    }
    (best, last)
}

/// One timed run.
fn timed<T>(f: &mut impl FnMut() -> T) -> (Timing, T) {
    let c0 = process_cpu_seconds();
    let t0 = Instant::now();
    let r = f();
    let wall = t0.elapsed().as_secs_f64();
    let cpu = c0.zip(process_cpu_seconds()).map(|(a, b)| b - a);
    (Timing { wall, cpu }, r)
}

/// Resolution of [`process_cpu_seconds`] (Linux clock ticks, `USER_HZ` = 100).
pub const CPU_RESOLUTION_SECONDS: f64 = 0.01;

/// User + system CPU time of this process from `/proc/self/stat` (Linux), in seconds.
pub fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) * CPU_RESOLUTION_SECONDS)
}

/// The widest x86 SIMD level this CPU offers, which faer's pulp kernels dispatch to at run time,
/// and the level `eigen`'s own kernels run at (capped by `MODAL_SIMD`, [`eigen::SIMD_VARIABLE`];
/// issue 20: the goals must hold on AVX2-only hosts too).
pub fn simd_level() -> String {
    let cpu = cpu_simd();
    let ours = eigen::simd_level().name();
    match std::env::var(eigen::SIMD_VARIABLE) {
        Ok(v) => format!("CPU {cpu}; eigen's kernels {ours} ({}={v})", eigen::SIMD_VARIABLE),
        Err(_) => format!("CPU {cpu}; eigen's kernels {ours}"),
    }
}

fn cpu_simd() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            "AVX-512 (x86-v4)"
        } else if std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
        {
            "AVX2 + FMA (x86-v3), no AVX-512"
        } else {
            "SSE only (below x86-v3)"
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        "not x86-64"
    }
}
