//! From six strain-gauge bridge voltages to the sensor-frame wrench (the input of Eqs. 1–2):
//! per-channel offsets, the 6×6 calibration matrix, and a tare taken while the foot is in the air.

use crate::model::wrench::Wrench;

/// A 6-axis F/T sensor's calibration: `wrench = C · (v − offset)`.
///
/// Rows of `matrix` give `Fx, Fy, Fz` (N per V) and `Mx, My, Mz` (N·m per V); `offsets` are the
/// bridge voltages (V) of the unloaded sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Calibration {
    /// The 6×6 calibration matrix, row-major (N/V for the force rows, N·m/V for the moments).
    pub matrix: [[f32; 6]; 6],
    /// Per-channel zero offsets (V).
    pub offsets: [f32; 6],
}

/// Why a calibration cannot be used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum CalibrationError {
    /// A matrix entry or offset is NaN or ±inf.
    NonFinite,
    /// A row of the matrix is all zero: that axis would never read anything.
    ZeroRow(usize),
}

impl core::fmt::Display for CalibrationError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            CalibrationError::NonFinite => {
                f.write_str("calibration: a matrix entry or offset is NaN or infinite")
            }
            CalibrationError::ZeroRow(i) => write!(
                f,
                "calibration: matrix row {i} is all zero, so output channel {i} (Fx, Fy, Fz, Mx, \
                 My, Mz order) would always read 0"
            ),
        }
    }
}

impl core::error::Error for CalibrationError {}

impl Calibration {
    /// A calibration after checking every entry is finite and no row is zero.
    pub fn new(matrix: [[f32; 6]; 6], offsets: [f32; 6]) -> Result<Self, CalibrationError> {
        if !matrix
            .iter()
            .flatten()
            .chain(&offsets)
            .all(|x| x.is_finite())
        {
            return Err(CalibrationError::NonFinite);
        }
        if let Some(i) = matrix.iter().position(|r| r.iter().all(|&x| x == 0.0)) {
            return Err(CalibrationError::ZeroRow(i));
        }
        Ok(Self { matrix, offsets })
    }

    /// The sensor-frame wrench (N, N·m) for six bridge voltages (V): `C · (v − offset)`.
    pub fn wrench(&self, volts: &[f32; 6]) -> Wrench<f32> {
        let d: [f32; 6] = core::array::from_fn(|i| volts[i] - self.offsets[i]);
        let w: [f32; 6] = core::array::from_fn(|r| (0..6).map(|c| self.matrix[r][c] * d[c]).sum());
        Wrench::new([w[0], w[1], w[2]], [w[3], w[4], w[5]])
    }
}

/// Tare: the mean sensor-frame wrench over `samples` consecutive readings with the foot in the
/// air, minus what the sensor should read then (`expected`: the weight of the parts below it, e.g.
/// `Mounting::sensor_reading` of a zero ground wrench), becomes the bias subtracted from every
/// reading. Readings are accumulated again for as long as the foot stays in the air, so the bias
/// follows slow drift; a reading with the foot down discards the unfinished block.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Tare {
    samples: u32,
    expected: Wrench<f32>,
    sum: [f32; 6],
    count: u32,
    bias: Option<Wrench<f32>>,
}

impl Tare {
    /// A tare that averages `samples` readings (at least 1) and targets `expected` (N, N·m).
    pub fn new(samples: u32, expected: Wrench<f32>) -> Self {
        Self {
            samples: samples.max(1),
            expected,
            sum: [0.0; 6],
            count: 0,
            bias: None,
        }
    }

    /// Feeds one sensor-frame reading; `in_air` says whether the foot is out of contact.
    /// Returns `true` when this reading completed a block and updated the bias.
    /// Non-finite readings are ignored.
    pub fn update(&mut self, reading: &Wrench<f32>, in_air: bool) -> bool {
        if !in_air {
            self.restart();
            return false;
        }
        if !reading.is_finite() {
            return false;
        }
        let r = components(reading);
        for (s, x) in self.sum.iter_mut().zip(r) {
            *s += x;
        }
        self.count += 1;
        if self.count < self.samples {
            return false;
        }
        let e = components(&self.expected);
        let n = self.count as f32;
        let b: [f32; 6] = core::array::from_fn(|i| self.sum[i] / n - e[i]);
        self.bias = Some(Wrench::new([b[0], b[1], b[2]], [b[3], b[4], b[5]]));
        self.restart();
        true
    }

    /// Discards the unfinished block (the bias stays).
    pub fn restart(&mut self) {
        self.sum = [0.0; 6];
        self.count = 0;
    }

    /// The bias in effect (N, N·m), if a block has completed.
    pub fn bias(&self) -> Option<Wrench<f32>> {
        self.bias
    }

    /// `reading − bias` (unchanged before the first completed block).
    pub fn apply(&self, reading: &Wrench<f32>) -> Wrench<f32> {
        match self.bias {
            None => *reading,
            Some(b) => {
                let (r, b) = (components(reading), components(&b));
                let d: [f32; 6] = core::array::from_fn(|i| r[i] - b[i]);
                Wrench::new([d[0], d[1], d[2]], [d[3], d[4], d[5]])
            }
        }
    }
}

fn components(w: &Wrench<f32>) -> [f32; 6] {
    [
        w.force[0],
        w.force[1],
        w.force[2],
        w.moment[0],
        w.moment[1],
        w.moment[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn diag(k: f32) -> [[f32; 6]; 6] {
        core::array::from_fn(|r| core::array::from_fn(|c| if r == c { k } else { 0.0 }))
    }

    #[test]
    fn offsets_then_matrix() {
        let mut m = diag(100.0);
        m[0][1] = 10.0; // cross-talk of channel 1 into Fx
        let cal = Calibration::new(m, [0.1; 6]).unwrap();
        let w = cal.wrench(&[0.2, 0.3, 0.1, 0.1, 0.1, 0.6]);
        // Fx = 100·0.1 + 10·0.2 = 12; Fy = 100·0.2 = 20; Mz = 100·0.5 = 50.
        assert!((w.force[0] - 12.0).abs() < 1e-4);
        assert!((w.force[1] - 20.0).abs() < 1e-4);
        assert!(w.force[2].abs() < 1e-4);
        assert!((w.moment[2] - 50.0).abs() < 1e-4);
    }

    #[test]
    fn bad_calibrations_are_rejected() {
        let mut m = diag(1.0);
        m[3] = [0.0; 6];
        assert_eq!(
            Calibration::new(m, [0.0; 6]),
            Err(CalibrationError::ZeroRow(3))
        );
        assert_eq!(
            Calibration::new(diag(1.0), [0.0, f32::NAN, 0.0, 0.0, 0.0, 0.0]),
            Err(CalibrationError::NonFinite)
        );
    }

    #[test]
    fn tare_removes_the_in_air_bias_but_keeps_the_expected_weight() {
        let expected = Wrench::new([0.0, 0.0, 5.0], [0.0; 3]);
        let mut tare = Tare::new(4, expected);
        let air = Wrench::new([1.0, -2.0, 8.0], [0.1, 0.2, 0.3]);
        for _ in 0..3 {
            assert!(!tare.update(&air, true));
        }
        assert_eq!(tare.bias(), None);
        assert_eq!(tare.apply(&air), air);
        assert!(tare.update(&air, true));
        let t = tare.apply(&air);
        assert_eq!(t, expected);
        // Contact: the bias stays and the unfinished block is dropped.
        tare.update(&air, true);
        tare.update(&Wrench::new([0.0, 0.0, 500.0], [0.0; 3]), false);
        for _ in 0..3 {
            assert!(!tare.update(&air, true));
        }
        assert!(tare.update(&air, true));
        assert_eq!(tare.apply(&air), expected);
    }

    #[test]
    fn tare_ignores_non_finite_readings() {
        let mut tare = Tare::new(1, Wrench::default());
        assert!(!tare.update(&Wrench::new([f32::NAN, 0.0, 0.0], [0.0; 3]), true));
        assert_eq!(tare.bias(), None);
    }
}
