//! The configuration functions: the library defaults, and the check of a configuration without
//! a monitor (the same check `soleguard_monitor_init` runs, through [`read_config`]).

use core::ptr::NonNull;

use soleguard::Config;

use crate::limit::{self, Limit};
use crate::result::{SoleguardResult, code};
use crate::storage::{aligned, optional};
use crate::types::{SoleguardConfig, SoleguardConfigError};

/// Reads the configuration and checks it, with the slip limit it selects.
///
/// # Safety
/// `config` is non-null and aligned (checked by the caller of this function), readable, and not
/// written during the call.
pub(crate) unsafe fn read_config(
    config: NonNull<SoleguardConfig>,
) -> Result<Config<Limit>, SoleguardConfigError> {
    // SAFETY: `config` is non-null, aligned and readable, and nothing writes it during the call
    // (this function's contract); every bit pattern is a valid `SoleguardConfig` (integers and
    // floats only). Read in place: no copy of it on the set-up's stack.
    let c = unsafe { config.as_ref() };
    let sole = c.sole()?;
    // Every field first, so a bad sole size is named as such rather than as "no table".
    c.config_with((), sole).validate()?;
    let limit = limit::for_sole(&sole)?;
    Ok(c.config_with(limit, sole))
}

/// Fills `config` with the library defaults: contact 20 N / 10 N (pull fault below −50 N), tip
/// risk below 20 % margin (left at 25 %), slip risk from `u = 0.8`, slipping from `u = 1`,
/// debounce 3 ms in / 5 ms out with a 20 ms hold, the ATI Mini45's full scale, 100 ms maximum
/// gap, sensor axes equal to sole axes at the sole centre. The sole (`NONE`) and `mu` (NaN) are
/// left for the caller.
///
/// # Safety
/// `config` is null or points to writable memory for one `SoleguardConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_config_default(config: *mut SoleguardConfig) -> SoleguardResult {
    code((|| {
        let p = aligned(config.cast_const())?;
        // SAFETY: non-null, aligned, writable (contract).
        unsafe { p.as_ptr().write(SoleguardConfig::library_default()) };
        Ok(())
    })())
}

/// Checks `config` without creating a monitor. Returns `SOLEGUARD_RESULT_INVALID_CONFIG` when it
/// is rejected; `reason` (may be null) receives why, or `SOLEGUARD_CONFIG_ERROR_NONE`.
///
/// # Safety
/// `config` is null or readable and not written during the call; `reason` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_config_check(
    config: *const SoleguardConfig,
    reason: *mut SoleguardConfigError,
) -> SoleguardResult {
    code((|| {
        let c = aligned(config)?;
        let reason = optional(reason)?;
        // SAFETY: `c` is checked non-null and aligned, and readable (contract).
        let verdict = unsafe { read_config(c) };
        let why = verdict
            .as_ref()
            .err()
            .copied()
            .unwrap_or(SoleguardConfigError::None);
        if let Some(r) = reason {
            // SAFETY: non-null, aligned, writable (contract).
            unsafe { r.as_ptr().write(why) };
        }
        verdict
            .map(|_| ())
            .map_err(|_| SoleguardResult::InvalidConfig)
    })())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{SHOE, circle_config, polygon_config};

    #[test]
    fn implausible_mu_and_debounce_are_refused() {
        let check = |c: &SoleguardConfig| {
            let mut why = SoleguardConfigError::None;
            // SAFETY: pointers to live locals.
            let r = unsafe { soleguard_config_check(c, &mut why) };
            (r, why)
        };
        let invalid = SoleguardResult::InvalidConfig;
        for mu in [10.5, 1.0e30, f32::MAX, f32::INFINITY, f32::NAN, 0.0] {
            let mut c = circle_config();
            c.mu = mu;
            assert_eq!(check(&c), (invalid, SoleguardConfigError::Mu), "{mu}");
        }
        let mut c = circle_config();
        c.mu = 10.0;
        assert_eq!(check(&c), (SoleguardResult::Ok, SoleguardConfigError::None));
        for bad in [0, 1_000_001, u32::MAX] {
            for field in 0..3 {
                let mut c = circle_config();
                let d = &mut c.debounce;
                *[&mut d.enter_us, &mut d.leave_us, &mut d.hold_us][field] = bad;
                assert_eq!(check(&c), (invalid, SoleguardConfigError::Debounce));
            }
        }
        // The defaults are the library's, in µs.
        let d = SoleguardConfig::library_default().debounce;
        let lib = soleguard::monitor::Debounce::default();
        assert_eq!(
            (d.enter_us, d.leave_us, d.hold_us),
            (lib.enter_us, lib.leave_us, lib.hold_us)
        );
    }

    #[test]
    fn polygon_soles_are_read_and_refused_by_name() {
        let check = |c: &SoleguardConfig| {
            let mut why = SoleguardConfigError::None;
            // SAFETY: pointers to live locals.
            let r = unsafe { soleguard_config_check(c, &mut why) };
            (r, why)
        };
        let invalid = SoleguardResult::InvalidConfig;
        let c = polygon_config(&SHOE, 6);
        assert_eq!(c.sole().unwrap(), soleguard::Sole::polygon(&SHOE).unwrap());
        // The shipped hexagon table serves it, and its twice-as-large copy.
        assert_eq!(check(&c), (SoleguardResult::Ok, SoleguardConfigError::None));
        assert_eq!(
            check(&polygon_config(&SHOE.map(|p| [2.0 * p[0], 2.0 * p[1]]), 6)),
            (SoleguardResult::Ok, SoleguardConfigError::None)
        );
        // Valid, but no table ships for the hexagon about another origin.
        let moved = SHOE.map(|p| [p[0] - 0.02, p[1]]);
        assert_eq!(
            check(&polygon_config(&moved, 6)),
            (invalid, SoleguardConfigError::NoTable)
        );
        let mut cw = SHOE;
        cw.reverse();
        assert_eq!(
            check(&polygon_config(&cw, 6)),
            (invalid, SoleguardConfigError::PolygonClockwise)
        );
        for n in [0, 2, 17, u32::MAX] {
            let e = check(&polygon_config(&SHOE, n));
            assert_eq!(
                e,
                (invalid, SoleguardConfigError::PolygonVertexCount),
                "{n}"
            );
        }
        let dent = [
            [-0.1, -0.1],
            [0.1, -0.1],
            [0.0, -0.05],
            [0.1, 0.1],
            [-0.1, 0.1],
        ];
        assert_eq!(
            check(&polygon_config(&dent, 5)),
            (invalid, SoleguardConfigError::PolygonNotConvex)
        );
        let off = SHOE.map(|[x, y]| [x + 0.1, y]);
        let e = check(&polygon_config(&off, 6));
        assert_eq!(e, (invalid, SoleguardConfigError::PolygonOriginOutside));
        let mut nan = SHOE;
        nan[2][1] = f32::NAN;
        assert_eq!(
            check(&polygon_config(&nan, 6)),
            (invalid, SoleguardConfigError::SoleNonFinite)
        );
    }
}
