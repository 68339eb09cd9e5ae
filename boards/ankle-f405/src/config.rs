//! This board's constants: the F/T sensor's calibration, the foot, the ADC set-up, the links.
//! Replace the calibration with the numbers of your sensor's calibration certificate.

use ads131m06::{Gain, Osr};

/// HSE crystal (Hz).
pub const HSE_HZ: u32 = 8_000_000;
/// Core clock (Hz).
pub const SYSCLK_HZ: u32 = 168_000_000;
/// SPI1 clock to the ADS131M06 (Hz; the device accepts up to 25 MHz).
pub const SPI_HZ: u32 = 8_000_000;
/// ADS131M06 master clock on CLKIN, from the board's oscillator (Hz).
pub const ADC_CLKIN_HZ: f32 = 8_192_000.0;
/// USART2 baud rate to the main controller; a 34-byte status frame takes 0.37 ms.
pub const UART_BAUD: u32 = 921_600;

/// PGA gain of all six bridges: ±9.375 mV full scale suits 2 mV/V bridges at 3.3 V.
pub const GAIN: Gain = Gain::G128;
/// Oversampling ratio: 4096 gives 1 kSPS with an 8.192 MHz CLKIN.
pub const OSR: Osr = Osr::Osr4096;
/// Consecutive ADC errors after which the ADC is reset and configured again.
pub const ADC_REINIT_AFTER: u32 = 10;

/// Calibration matrix `wrench = C (v − offset)` (rows Fx, Fy, Fz in N/V; Mx, My, Mz in N·m/V).
/// Placeholder: a decoupled sensor of ±500 N (x, y), ±1500 N (z), ±30 N·m full scale at 6.6 mV.
pub const CALIBRATION_MATRIX: [[f32; 6]; 6] = [
    [75_757.6, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 75_757.6, 0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 227_272.7, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 4_545.5, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 4_545.5, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 4_545.5],
];
/// Bridge voltages of the unloaded sensor (V).
pub const CHANNEL_OFFSETS_V: [f32; 6] = [0.0; 6];

/// Tare the sensor while the foot is in the air.
pub const TARE_ENABLED: bool = true;
/// Samples averaged per tare (0.5 s at 1 kSPS).
pub const TARE_SAMPLES: u32 = 500;

/// Sole half-length `l` (m) — the paper's rectangular foot, whose aspect ratio has a shipped
/// friction-limit table (`soleguard::tables::RECT_PAPER`); another ratio needs its own table.
pub const SOLE_HALF_LENGTH_M: f32 = 0.104;
/// Sole half-width `w` (m).
pub const SOLE_HALF_WIDTH_M: f32 = 0.0708;
/// Friction coefficient of sole and floor (the paper's rubber on aluminium).
pub const MU: f32 = 0.6;
/// Height of the sensor origin above the sole centre (m); sensor axes aligned with the sole's.
pub const SENSOR_HEIGHT_M: f32 = 0.045;
/// Mass of the foot below the sensor (kg).
pub const MASS_BELOW_KG: f32 = 0.35;
/// Contact starts when the ground-reaction `Fz` exceeds this (N).
pub const FZ_ENTER_N: f32 = 20.0;
/// Contact ends when `Fz` drops below this (N).
pub const FZ_LEAVE_N: f32 = 10.0;
/// `Fz` below minus this is a pulling fault (N).
pub const FZ_PULL_N: f32 = 50.0;
/// Sensor full scale in x, y, z (N), matching the placeholder calibration.
pub const FORCE_FULL_SCALE_N: [f32; 3] = [500.0, 500.0, 1500.0];
/// Sensor full scale about x, y, z (N·m).
pub const MOMENT_FULL_SCALE_NM: [f32; 3] = [30.0, 30.0, 30.0];
/// Longest gap between samples before the monitor restarts its history (µs).
pub const MAX_SAMPLE_GAP_US: u32 = 20_000;
