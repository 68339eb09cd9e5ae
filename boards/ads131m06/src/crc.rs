//! The device's output CRC: CRC-16/CCITT-FALSE (polynomial `1021h`, seed `FFFFh`, MSB first,
//! no reflection, no final XOR).

/// CRC-16/CCITT-FALSE of `bytes`: polynomial `x¹⁶ + x¹² + x⁵ + 1`, seed `FFFFh`.
pub fn crc16_ccitt(bytes: &[u8]) -> u16 {
    bytes.iter().fold(0xFFFF, |crc, &b| {
        (0..8).fold(crc ^ ((b as u16) << 8), |c, _| {
            if c & 0x8000 != 0 {
                (c << 1) ^ 0x1021
            } else {
                c << 1
            }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::crc16_ccitt;

    #[test]
    fn check_value_of_the_catalogue() {
        // The standard check input of every CRC catalogue entry.
        assert_eq!(crc16_ccitt(b"123456789"), 0x29B1);
    }

    #[test]
    fn empty_input_is_the_seed() {
        assert_eq!(crc16_ccitt(&[]), 0xFFFF);
    }
}
