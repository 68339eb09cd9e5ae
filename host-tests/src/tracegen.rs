//! Synthetic ankle F/T traces for the paper's experiments (Sect. 4.2–4.3), a rectangular-foot
//! walk and a shoe-sole walk with a spin turn.
//!
//! The walks ([`walk_ground_wrench`]): four stances, the ZMP rolling from the heel to the toe
//! in each ([`Rollover`]), a double-hump normal force, braking then propulsion and a small free
//! moment; on the shoe sole (a convex hexagon, origin at the ankle) one stance adds a spin on
//! the ball of the foot ([`Spin`]) whose yaw moment exceeds the friction limit of `μ = 0.3`.
//!
//! The turning-around gait: an 18 kg robot stands on one circular foot (R = 0.12 m) and turns its
//! body 180° clockwise about it with a raised-cosine acceleration, a cruise and a mirrored
//! deceleration. The yaw moment the ground must put on the supporting foot is the rate of change of
//! the robot's angular momentum about the vertical through `o` (Eqs. 39–40):
//! `T = I_b θ̈1 + Js θ̈2`. The paper prints `T_b = M d θ̈1`, which is not a moment dimensionally;
//! we use the body's yaw inertia about `o`, `I_b = M d² + J_body` (kg·m²). Swing-foot
//! compensation (Eq. 41) counter-rotates the swing foot with `θ̈2 = -I_b θ̈1 / Js`, capped by the
//! joint's acceleration limit, which leaves a residual moment as on the paper's robot.
//! The ZMP follows the centre of mass (circling `o` at `d_c`) by the cart-table model
//! `p = r_cm - (h/g) a_cm`; tangential forces are `M a_cm`. Ground-reaction wrenches are turned into
//! sensor readings by [`Mounting::sensor_reading`]; Gaussian noise and a constant zero offset (bias)
//! are added in sensor axes. Everything is seeded and uses `libm`, so a trace is reproducible
//! byte for byte on any machine.

use crate::mounting_file::{Generator, format_mounting};
use crate::trace::TraceSample;
use soleguard::monitor::YawModel;
use soleguard::{Mounting, Sole, Wrench};
use std::f64::consts::PI;

/// Standard gravity (m/s²), as in the model.
pub const G: f64 = 9.80665;
/// The paper's robot mass (kg).
pub const ROBOT_MASS: f64 = 18.0;

/// A small deterministic PRNG (xorshift64*), with Gaussian draws by Box–Muller.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed (any value; 0 is remapped).
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03 | 1)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal.
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(2.0 * PI * u2)
    }
}

/// The bundled scenarios.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenario {
    /// Sect. 4.2: μ = 0.60, slow turn (6 s); no slip expected.
    TurnSlowMu060,
    /// Sect. 4.3: μ = 0.25, fast turn (3 s); the yaw moment exceeds the friction limit: slip.
    TurnFastMu025,
    /// Sect. 4.3 with swing-foot compensation (Eq. 41): no slip.
    TurnFastMu025Comp,
    /// Rectangular foot walking straight, ZMP heel to toe in every stance, μ = 0.60.
    WalkRect,
    /// Shoe-hexagon sole ([`crate::figures::shoe_hexagon`], origin at the ankle) walking on a
    /// slippery floor, μ = 0.30, ZMP heel to toe in every stance; in the third stance the robot
    /// spins on its forefoot: a yaw moment beyond the friction limit, a rotational slip.
    WalkShoeSpinMu030,
    /// The paper's foot with 15 mm chamfers ([`crate::figures::chamfered_rectangle`]) walking on
    /// a slippery floor, μ = 0.30, the ZMP heel to toe as on the rectangle walk with a wider
    /// sway, so that the ray through it sweeps the ends, the chamfers and a side edge; in the
    /// third stance a spin on the stance foot: a rotational slip.
    WalkChamferSpinMu030,
}

impl Scenario {
    /// All bundled scenarios.
    pub const ALL: [Scenario; 6] = [
        Scenario::TurnSlowMu060,
        Scenario::TurnFastMu025,
        Scenario::TurnFastMu025Comp,
        Scenario::WalkRect,
        Scenario::WalkShoeSpinMu030,
        Scenario::WalkChamferSpinMu030,
    ];

    /// File stem in `traces/`.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::TurnSlowMu060 => "turn-slow-mu060",
            Scenario::TurnFastMu025 => "turn-fast-mu025",
            Scenario::TurnFastMu025Comp => "turn-fast-mu025-comp",
            Scenario::WalkRect => "walk-rect",
            Scenario::WalkShoeSpinMu030 => "walk-shoe-spin-mu030",
            Scenario::WalkChamferSpinMu030 => "walk-chamfer-spin-mu030",
        }
    }

    /// Scenario from its file stem.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|x| x.name() == s)
    }

    /// The sole the trace is meant for.
    pub fn sole(self) -> Sole {
        match self {
            Scenario::WalkRect => Sole::Rectangle {
                l: 0.104,
                w: 0.0708,
            },
            Scenario::WalkShoeSpinMu030 => crate::figures::shoe_hexagon(),
            Scenario::WalkChamferSpinMu030 => crate::figures::chamfered_rectangle(),
            _ => Sole::Circle { r: 0.12 },
        }
    }

    /// The friction coefficient the trace is meant for.
    pub fn mu(self) -> f64 {
        match self {
            Scenario::TurnFastMu025 | Scenario::TurnFastMu025Comp => 0.25,
            Scenario::WalkShoeSpinMu030 | Scenario::WalkChamferSpinMu030 => 0.30,
            _ => 0.60,
        }
    }

    /// `true` iff the exact model should find slip somewhere in the trace.
    pub fn slip_expected(self) -> bool {
        matches!(
            self,
            Scenario::TurnFastMu025 | Scenario::WalkShoeSpinMu030 | Scenario::WalkChamferSpinMu030
        )
    }

    /// The sole as a `--sole` argument.
    pub fn sole_arg(self) -> String {
        soleguard_logs::sole::format_sole(&self.sole())
    }

    /// [`Scenario::sole_arg`] as a shell word: quoted when it holds a polygon's `;`.
    pub fn sole_arg_shell(self) -> String {
        let arg = self.sole_arg();
        if arg.contains(';') {
            format!("'{arg}'")
        } else {
            arg
        }
    }
}

/// The seed of the bundled traces.
pub const BUNDLED_SEED: u64 = 20130916;

/// The sensor mounting all bundled traces assume: sensor 65 mm above the sole, 5 mm forward,
/// rotated 90° in yaw and upside down (its z points into the foot), 0.35 kg below it.
pub fn bundled_mounting() -> Mounting {
    Mounting {
        // Sensor x = sole y, sensor y = sole x, sensor z = -sole z (det +1).
        rotation: [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
        offset: [0.005, 0.0, 0.065],
        mass_below: 0.35,
        mass_centre: [0.0, 0.0, 0.02],
    }
}

/// Sensor imperfections, in sensor axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Force noise standard deviation (N).
    pub force_sigma: f64,
    /// Moment noise standard deviation (N·m).
    pub moment_sigma: f64,
    /// Largest force zero offset, drawn uniformly in `±` this per channel (N).
    pub force_bias: f64,
    /// Largest moment zero offset (N·m).
    pub moment_bias: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            force_sigma: 0.15,
            moment_sigma: 0.004,
            force_bias: 0.3,
            moment_bias: 0.008,
        }
    }
}

/// Parameters of one turning-around trace (Sect. 4.2–4.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TurnParams {
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Trace length (s).
    pub duration: f64,
    /// Weight transfer from double to single support and back (s).
    pub transfer: f64,
    /// Start of the turn (s).
    pub turn_start: f64,
    /// Duration of the 180° turn (s).
    pub turn_time: f64,
    /// Duration of the acceleration phase, and of the deceleration phase (s).
    pub accel_time: f64,
    /// Body yaw inertia about `o`, `I_b = M d² + J_body` (kg·m²).
    pub yaw_inertia: f64,
    /// Distance of the centre of mass from `o` in single support (m).
    pub com_radius: f64,
    /// Centre-of-mass height for the cart-table ZMP (m).
    pub com_height: f64,
    /// Swing-foot yaw inertia `Js` (kg·m²) and its joint's acceleration limit (rad/s²), when the
    /// compensation of Eq. 41 is on.
    pub compensation: Option<(f64, f64)>,
    /// Amplitude of the ankle-joint vibration in yaw during the turn (N·m).
    pub vibration: f64,
    /// Sensor imperfections.
    pub noise: SensorNoise,
}

impl TurnParams {
    /// The parameters of a bundled turning scenario.
    pub fn for_scenario(s: Scenario) -> Option<Self> {
        let slow = TurnParams {
            rate_hz: 1000.0,
            duration: 10.0,
            transfer: 1.5,
            turn_start: 2.0,
            turn_time: 6.0,
            accel_time: 1.2,
            yaw_inertia: 0.9,
            com_radius: 0.02,
            com_height: 0.35,
            compensation: None,
            vibration: 0.2,
            noise: SensorNoise::default(),
        };
        let fast = TurnParams {
            duration: 6.0,
            transfer: 1.0,
            turn_start: 1.3,
            turn_time: 3.0,
            accel_time: 0.5,
            ..slow
        };
        match s {
            Scenario::TurnSlowMu060 => Some(slow),
            Scenario::TurnFastMu025 => Some(fast),
            Scenario::TurnFastMu025Comp => Some(TurnParams {
                compensation: Some((0.03, 110.0)),
                ..fast
            }),
            Scenario::WalkRect | Scenario::WalkShoeSpinMu030 | Scenario::WalkChamferSpinMu030 => {
                None
            }
        }
    }
}

/// A generated trace: sensor readings, the ground-reaction truth and what it assumed.
#[derive(Clone, Debug)]
pub struct GeneratedTrace {
    /// The scenario.
    pub scenario: Scenario,
    /// The seed.
    pub seed: u64,
    /// Sensor readings (sensor frame), with noise and zero offset.
    pub samples: Vec<TraceSample>,
    /// Ground-reaction wrench on the foot about `o` in the sole frame, noise-free.
    pub ground: Vec<TraceSample>,
    /// The mounting used to turn `ground` into `samples`.
    pub mounting: Mounting,
}

/// Magnitudes `(θ, ω, α)` of a rest-to-rest move of total angle `angle` (rad) in time `total` (s)
/// with raised-cosine acceleration and deceleration phases of `ta` (s), at time `tau` into it.
pub fn turn_profile(tau: f64, total: f64, ta: f64, angle: f64) -> (f64, f64, f64) {
    let wc = angle / (total - ta);
    let a = 2.0 * wc / ta;
    let acc = |t: f64| {
        let c = libm::cos(2.0 * PI * t / ta);
        let s = libm::sin(2.0 * PI * t / ta);
        (
            a * (t * t / 4.0 - ta * ta * (1.0 - c) / (8.0 * PI * PI)),
            a * (t / 2.0 - ta * s / (4.0 * PI)),
            a * (1.0 - c) / 2.0,
        )
    };
    if tau <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if tau < ta {
        acc(tau)
    } else if tau < total - ta {
        (wc * ta / 2.0 + wc * (tau - ta), wc, 0.0)
    } else if tau < total {
        let (th, w, al) = acc(total - tau);
        (angle - th, w, -al)
    } else {
        (angle, 0.0, 0.0)
    }
}

/// `10s³ - 15s⁴ + 6s⁵` clamped to `[0, 1]` (zero first and second derivatives at both ends, so
/// forces start and stop without a jump), with its first and second derivatives in `s`.
fn smoothstep(s: f64) -> (f64, f64, f64) {
    if s <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if s >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let (s2, s3) = (s * s, s * s * s);
        (
            10.0 * s3 - 15.0 * s2 * s2 + 6.0 * s3 * s2,
            30.0 * s2 - 60.0 * s3 + 30.0 * s2 * s2,
            60.0 * s - 180.0 * s2 + 120.0 * s3,
        )
    }
}

/// Ground-reaction wrench on the supporting foot about `o` (sole frame) at time `t`, noise-free.
pub fn turn_ground_wrench(p: &TurnParams, t: f64, phases: [f64; 2]) -> Wrench {
    let weight = ROBOT_MASS * G;
    // Double-support CoP of this foot before (inner side, +y) and after the turn (-y).
    let cop_in = [0.0, 0.04];
    let cop_out = [0.0, -0.04];
    let lateral = 0.14; // CoM offset from the foot in double support (m)
    let out_start = p.duration - 0.2 - p.transfer;

    let (theta, omega, alpha) = turn_profile(t - p.turn_start, p.turn_time, p.accel_time, PI);
    // Clockwise seen from above: θ1 = -θ.
    let (th1, w1, a1) = (-theta, -omega, -alpha);
    let phi = PI / 2.0 + th1;
    let rc = p.com_radius;
    // CoM circling o at radius d_c.
    let (c, s) = (libm::cos(phi), libm::sin(phi));
    let r_ss = [rc * c, rc * s];
    let a_ss = [rc * (-a1 * s - w1 * w1 * c), rc * (a1 * c - w1 * w1 * s)];

    // Weight transfer in (0..transfer) and out (out_start..out_start+transfer).
    let (share, cop, force) = if t < p.transfer || t >= out_start {
        let (sigma, dds, from, to, y0, y1) = if t < p.transfer {
            let (a, _, c2) = smoothstep(t / p.transfer);
            (a, c2, cop_in, [r_ss[0], r_ss[1]], lateral, rc)
        } else {
            let (a, _, c2) = smoothstep((t - out_start) / p.transfer);
            (1.0 - a, -c2, cop_out, [r_ss[0], r_ss[1]], -lateral, -rc)
        };
        let share = 0.5 + 0.5 * sigma;
        let cop = [
            from[0] + (to[0] - from[0]) * sigma,
            from[1] + (to[1] - from[1]) * sigma,
        ];
        // CoM y goes from y0 (double support) to y1 (over this foot): y = y0 + (y1-y0) σ.
        let ay = (y1 - y0) * dds / (p.transfer * p.transfer);
        (share, cop, [0.0, share * ROBOT_MASS * ay])
    } else {
        let zmp = [
            r_ss[0] - p.com_height / G * a_ss[0],
            r_ss[1] - p.com_height / G * a_ss[1],
        ];
        (1.0, zmp, [ROBOT_MASS * a_ss[0], ROBOT_MASS * a_ss[1]])
    };
    let fz = share * weight;

    // Yaw moment (Eqs. 39–41).
    // With compensation, the firmware's own helper (soleguard::monitor::YawModel, f32) picks
    // the capped swing-foot acceleration and gives the residual moment.
    let mut mz = match p.compensation {
        None => p.yaw_inertia * a1,
        Some((js, cap)) => YawModel::new(p.yaw_inertia as f32, js as f32, cap as f32)
            .map(|m| m.compensate(a1 as f32).residual_moment as f64)
            .unwrap_or(p.yaw_inertia * a1),
    };
    let tau = t - p.turn_start;
    if tau > 0.0 && tau < p.turn_time {
        let win = libm::sin(PI * (tau / 0.3).min(1.0) / 2.0)
            * libm::sin(PI * ((p.turn_time - tau) / 0.3).min(1.0) / 2.0);
        mz += p.vibration
            * win
            * (0.6 * libm::sin(2.0 * PI * 1.7 * t + phases[0])
                + 0.4 * libm::sin(2.0 * PI * 4.1 * t + phases[1]));
    }
    // The yaw moment above is about the vertical through the ZMP; about o add p × F.
    let mz_o = mz + cop[0] * force[1] - cop[1] * force[0];
    Wrench::new([force[0], force[1], fz], [cop[1] * fz, -cop[0] * fz, mz_o])
}

/// A yaw-moment episode in one stance of a walk: the robot spins on the stance foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spin {
    /// The stance it happens in (0-based).
    pub stance: u32,
    /// Start and end of the episode as fractions of the stance.
    pub window: [f64; 2],
    /// Peak yaw moment about the ZMP added to the free moment (N·m); the episode is
    /// `peak · sin²(π (u − start) / (end − start))` over the window.
    pub peak: f64,
}

/// How the ZMP moves along the sole's x axis in a stance (`u` from 0 at heel strike to 1 at
/// toe-off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rollover {
    /// `x = heel + travel · (u/2 + (3u² − 2u³)/2)`: steadily from the heel to the toe.
    Steady {
        /// ZMP x at heel strike (m).
        heel: f64,
        /// ZMP travel to toe-off (m).
        travel: f64,
    },
    /// Quickly off the heel, a dwell under the ball of the foot, then a roll onto the toe as the
    /// load comes off: `heel + (ball − heel)(1 − (1 − u/u_b)²)` up to `u_b`, then
    /// `ball + (toe − ball) s²` with `s = (u − u_b)/(1 − u_b)` (continuous slope, zero at `u_b`).
    /// It keeps the ankle moment `x Fz` within an ankle sensor's range on a sole that reaches far
    /// in front of the ankle.
    Forefoot {
        /// ZMP x at heel strike (m).
        heel: f64,
        /// ZMP x under the ball of the foot, reached at `ball_u` (m).
        ball: f64,
        /// Stance fraction at which the ZMP reaches the ball.
        ball_u: f64,
        /// ZMP x at toe-off (m).
        toe: f64,
    },
}

impl Rollover {
    /// ZMP x (m) at stance fraction `u`.
    pub fn x(&self, u: f64) -> f64 {
        match *self {
            Rollover::Steady { heel, travel } => {
                heel + travel * (0.5 * u + 0.5 * (3.0 * u * u - 2.0 * u * u * u))
            }
            Rollover::Forefoot {
                heel,
                ball,
                ball_u,
                toe,
            } => {
                if u < ball_u {
                    let s = 1.0 - u / ball_u;
                    heel + (ball - heel) * (1.0 - s * s)
                } else {
                    let s = (u - ball_u) / (1.0 - ball_u);
                    ball + (toe - ball) * s * s
                }
            }
        }
    }
}

/// Time before a walk's first stance (s).
pub const WALK_FIRST_SWING: f64 = 0.2;
/// Duration of a walk's stance (s).
pub const WALK_STANCE: f64 = 0.7;
/// Duration of a walk's swing between two stances (s).
pub const WALK_SWING: f64 = 0.5;
/// Stances in a walk.
pub const WALK_STANCES: u32 = 4;

/// Start and end (s) of stance `k` of a walk.
pub fn walk_stance_times(k: u32) -> [f64; 2] {
    let start = WALK_FIRST_SWING + f64::from(k) * (WALK_STANCE + WALK_SWING);
    [start, start + WALK_STANCE]
}

/// Parameters of a straight walk: [`WALK_STANCES`] stances of [`WALK_STANCE`] after a
/// [`WALK_FIRST_SWING`], [`WALK_SWING`] between them, 5 s in all; a double-hump normal force,
/// braking then propulsion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkParams {
    /// The ZMP's way from the heel to the toe.
    pub rollover: Rollover,
    /// Peak lateral ZMP sway (m, towards +y mid-stance).
    pub sway: f64,
    /// The spin episode, if any.
    pub spin: Option<Spin>,
}

impl WalkParams {
    /// The parameters of a bundled walking scenario.
    pub fn for_scenario(s: Scenario) -> Option<Self> {
        match s {
            // Rectangle l = 0.104: ZMP from 19 mm inside the heel edge to 14 mm inside the toe edge.
            Scenario::WalkRect => Some(WalkParams {
                rollover: Rollover::Steady {
                    heel: -0.085,
                    travel: 0.175,
                },
                sway: 0.012,
                spin: None,
            }),
            // Shoe hexagon, heel edge at x = -0.06, toe edge at x = 0.19 (origin at the ankle):
            // ZMP from 6 mm inside the heel at heel strike (16 mm once loaded above 20 N) to
            // 7 mm inside the toe at toe-off (13 mm at 10 N), the sensor's moments below 17.5 N·m
            // (the default full scale is 20); the third stance spins on the ball of the foot
            // (ZMP x ≈ 0.08 to 0.10 m).
            Scenario::WalkShoeSpinMu030 => Some(WalkParams {
                rollover: Rollover::Forefoot {
                    heel: -0.054,
                    ball: 0.10,
                    ball_u: 0.75,
                    toe: 0.183,
                },
                sway: 0.008,
                spin: Some(Spin {
                    stance: 2,
                    window: SPIN_WINDOW,
                    peak: SPIN_PEAK,
                }),
            }),
            // Chamfered rectangle (l = 0.104, w = 0.0708, 15 mm chamfers): the rectangle walk's
            // rollover and a 30 mm sway, so that the ray from the origin through the ZMP turns
            // from the heel edge over the chamfers and the side edge to the toe edge in every
            // stance (the table's whole chain); a spin on the stance foot in the third stance.
            Scenario::WalkChamferSpinMu030 => Some(WalkParams {
                rollover: Rollover::Steady {
                    heel: -0.085,
                    travel: 0.175,
                },
                sway: 0.03,
                spin: Some(Spin {
                    stance: 2,
                    window: SPIN_WINDOW,
                    peak: SPIN_PEAK,
                }),
            }),
            _ => None,
        }
    }
}

/// Peak spin moment of [`Scenario::WalkShoeSpinMu030`] (N·m).
pub const SPIN_PEAK: f64 = 4.0;
/// The stance fractions of [`Scenario::WalkShoeSpinMu030`]'s spin.
pub const SPIN_WINDOW: [f64; 2] = [0.45, 0.8];

/// Ground-reaction wrench on a foot walking straight at time `t` (sole frame, about o).
pub fn walk_ground_wrench(p: &WalkParams, t: f64) -> Wrench {
    let (first_swing, stance, swing) = (WALK_FIRST_SWING, WALK_STANCE, WALK_SWING);
    let cycle = stance + swing;
    let tt = t - first_swing;
    if tt < 0.0 {
        return Wrench::default();
    }
    let k = libm::floor(tt / cycle);
    let tau = tt - k * cycle;
    if tau >= stance || k >= f64::from(WALK_STANCES) {
        return Wrench::default();
    }
    let u = tau / stance;
    let weight = ROBOT_MASS * G;
    // Double-hump normal force; ZMP from the heel to the toe, small lateral sway.
    let fz = weight * (1.1 * libm::sin(PI * u) + 0.25 * libm::sin(3.0 * PI * u)).max(0.0);
    let px = p.rollover.x(u);
    let py = p.sway * libm::sin(PI * u);
    // Braking then propulsion, a little lateral force, a small free moment.
    let fx = -0.15 * fz * libm::cos(PI * u);
    let fy = -0.03 * fz * libm::sin(PI * u);
    let mut free = 0.3 * (fz / weight) * libm::sin(2.0 * PI * u);
    if let Some(s) = p.spin {
        let [a, b] = s.window;
        if k == f64::from(s.stance) && u > a && u < b {
            let w = libm::sin(PI * (u - a) / (b - a));
            free += s.peak * w * w;
        }
    }
    let mz_o = free + px * fy - py * fx;
    Wrench::new([fx, fy, fz], [py * fz, -px * fz, mz_o])
}

/// Generates a bundled scenario with the given seed.
pub fn generate(scenario: Scenario, seed: u64) -> GeneratedTrace {
    let mut rng = Rng::new(seed);
    let mounting = bundled_mounting();
    let noise = SensorNoise::default();
    let (rate, duration) = match TurnParams::for_scenario(scenario) {
        Some(p) => (p.rate_hz, p.duration),
        None => (1000.0, 5.0),
    };
    let phases = [2.0 * PI * rng.uniform(), 2.0 * PI * rng.uniform()];
    let mut bias = [0.0; 6];
    for (i, b) in bias.iter_mut().enumerate() {
        let scale = if i < 3 {
            noise.force_bias
        } else {
            noise.moment_bias
        };
        *b = scale * (2.0 * rng.uniform() - 1.0);
    }
    let n = libm::round(duration * rate) as usize;
    let mut samples = Vec::with_capacity(n);
    let mut ground = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 / rate;
        let g = match (
            TurnParams::for_scenario(scenario),
            WalkParams::for_scenario(scenario),
        ) {
            (Some(p), _) => turn_ground_wrench(&p, t, phases),
            (None, Some(p)) => walk_ground_wrench(&p, t),
            (None, None) => Wrench::default(),
        };
        let mut s = mounting.sensor_reading(&g);
        for (x, b) in s.force.iter_mut().zip(&bias[..3]) {
            *x += b + noise.force_sigma * rng.gaussian();
        }
        for (x, b) in s.moment.iter_mut().zip(&bias[3..]) {
            *x += b + noise.moment_sigma * rng.gaussian();
        }
        ground.push(TraceSample { t, wrench: g });
        samples.push(TraceSample { t, wrench: s });
    }
    GeneratedTrace {
        scenario,
        seed,
        samples,
        ground,
        mounting,
    }
}

impl GeneratedTrace {
    /// The CSV text of the sensor readings.
    pub fn csv(&self) -> String {
        let mut buf = Vec::new();
        crate::trace::write_trace(&mut buf, &[], &self.samples).expect("writing to memory");
        String::from_utf8(buf).expect("ASCII")
    }

    /// The mounting file text, with the generator settings in a `[generator]` table.
    pub fn mounting_toml(&self) -> String {
        let s = self.scenario;
        let header = format!(
            "Sensor mounting assumed by traces/{}.csv (soleguard-tracegen, seed {}).\n\
             Replay: soleguard-replay traces/{}.csv --sole {} --mu {} --mounting traces/{}.mounting.toml",
            s.name(),
            self.seed,
            s.name(),
            s.sole_arg_shell(),
            s.mu(),
            s.name()
        );
        let generator = Generator {
            scenario: s.name().into(),
            seed: self.seed,
            sole: s.sole(),
            mu: s.mu(),
            slip_expected: s.slip_expected(),
        };
        format_mounting(&self.mounting, &header, &generator.to_toml())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_turns_exactly_the_angle_and_is_continuous() {
        let (total, ta) = (3.0, 0.5);
        let (th, w, a) = turn_profile(total + 0.1, total, ta, PI);
        assert_eq!((th, w, a), (PI, 0.0, 0.0));
        // Numerical integration of α and ω reproduces ω and θ.
        let dt = 1e-4;
        let (mut w_int, mut th_int) = (0.0, 0.0);
        let mut t = 0.0;
        while t < total {
            let (_, w0, a0) = turn_profile(t, total, ta, PI);
            w_int += a0 * dt;
            th_int += w0 * dt;
            t += dt;
            let (th1, w1, _) = turn_profile(t, total, ta, PI);
            assert!((w_int - w1).abs() < 1e-2, "ω at {t}: {w_int} vs {w1}");
            assert!((th_int - th1).abs() < 1e-2, "θ at {t}");
        }
        // Peak acceleration 2 ω_c / ta at the middle of the acceleration phase.
        let (_, _, a_mid) = turn_profile(ta / 2.0, total, ta, PI);
        assert!((a_mid - 2.0 * PI / (total - ta) / ta).abs() < 1e-12);
    }

    #[test]
    fn rng_is_deterministic_and_roughly_normal() {
        let mut a = Rng::new(5);
        let mut b = Rng::new(5);
        let xs: Vec<f64> = (0..20000).map(|_| a.gaussian()).collect();
        assert!(
            xs.iter()
                .zip((0..).map(|_| b.gaussian()))
                .all(|(x, y)| *x == y)
        );
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    #[test]
    fn mounting_recovers_the_ground_truth() {
        let g = generate(Scenario::TurnFastMu025, 1);
        let m = g.mounting;
        for (s, truth) in g.samples.iter().zip(&g.ground).step_by(97) {
            let back = m.ground_reaction(&s.wrench);
            for k in 0..3 {
                assert!((back.force[k] - truth.wrench.force[k]).abs() < 1.5);
                assert!((back.moment[k] - truth.wrench.moment[k]).abs() < 0.15);
            }
        }
    }

    #[test]
    fn compensation_lowers_the_peak_yaw_moment() {
        let peak = |s: Scenario| {
            generate(s, 1)
                .ground
                .iter()
                .map(|x| x.wrench.moment[2].abs())
                .fold(0.0, f64::max)
        };
        let (raw, comp) = (
            peak(Scenario::TurnFastMu025),
            peak(Scenario::TurnFastMu025Comp),
        );
        assert!(raw > 4.0 && comp < 0.45 * raw, "{raw} {comp}");
        assert!(peak(Scenario::TurnSlowMu060) < 1.5);
    }
}
