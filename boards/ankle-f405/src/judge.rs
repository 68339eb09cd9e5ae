//! Interim judgement until soleguard's monitor lands on main: contact from `Fz_min`, the ZMP
//! (Eq. 4) and its tip margin (Eq. 5), and the translational utilization `|F|/(μFz)` as a lower
//! bound of the coupled `u` (the frame's COUPLED flag stays clear). No debounce, no hysteresis.

use soleguard::status_frame::{Flags, StatusFrame, state_code};
use soleguard::{Sole, Wrench};

use crate::config::{FZ_MIN_N, MU, SLIP_RISK_UTILIZATION, TIP_RISK_MARGIN_M};

/// The status frame for one ground-reaction wrench (sole frame, about the sole centre).
pub fn judge(time_us: u32, ground: &Wrench<f32>, sole: &Sole<f32>, saturated: bool) -> StatusFrame {
    let mut f = StatusFrame {
        time_us,
        ..StatusFrame::default()
    };
    if saturated {
        f.state = state_code::FAULT_SATURATED;
        f.flags = Flags::SATURATED;
        return f;
    }
    if !ground.is_finite() {
        f.state = state_code::FAULT_NON_FINITE;
        return f;
    }
    let fz = ground.force[2];
    let zmp = match ground.zmp() {
        Some(p) if fz > FZ_MIN_N => p,
        _ => {
            f.state = state_code::NO_CONTACT;
            return f;
        }
    };
    let u = libm::sqrtf(ground.force[0] * ground.force[0] + ground.force[1] * ground.force[1])
        / (MU * fz);
    f.flags = Flags::CONTACT;
    f.zmp = zmp;
    f.tip_margin = sole.tip_margin(zmp);
    f.utilization = u;
    f.mu_required = u * MU;
    f.state = if f.tip_margin < 0.0 {
        state_code::TIPPING
    } else if u >= 1.0 {
        state_code::SLIPPING_TRANSLATIONAL
    } else if f.tip_margin < TIP_RISK_MARGIN_M {
        state_code::TIP_RISK
    } else if u >= SLIP_RISK_UTILIZATION {
        state_code::SLIP_RISK
    } else {
        state_code::STABLE
    };
    f
}
