//! soleguard on the ankle board: an STM32F405RG reads the six strain-gauge bridges of the ankle
//! F/T sensor through an ADS131M06 on every DRDY, turns them into the sensor-frame wrench
//! (calibration matrix, offsets, tare in the air), runs soleguard's monitor on it, and streams one
//! status frame per sample over USART2 to the main controller. Logs go out over RTT (defmt).
//!
//! Wiring: SPI1 PA5 SCK, PA6 MISO (DOUT), PA7 MOSI (DIN), PA4 CS; PB0 DRDY (active low);
//! PB1 SYNC/RESET (held high); USART2 PA2 TX, PA3 RX (unused); CLKIN from an 8.192 MHz oscillator.
#![no_std]
#![no_main]

mod config;

use ads131m06::{Ads131m06, Channel, Error, Frame};
use cortex_m_rt::entry;
use defmt_rtt as _;
use embedded_hal::delay::DelayNs;
use embedded_hal::digital::InputPin;
use embedded_hal::spi::SpiDevice;
use embedded_hal_bus::spi::ExclusiveDevice;
use embedded_io::Write;
use panic_probe as _;
use soleguard::monitor::{ContactThresholds, SensorRange};
use soleguard::status_frame::{Flags, STATUS_FRAME_LEN, StatusFrame, encode, state_code};
use soleguard::{
    Calibration, Config as MonitorConfig, LimitTable, Monitor, Mounting, Sample, Sole, State, Tare,
    Wrench,
};
use stm32f4xx_hal::{
    gpio::PinState,
    pac,
    prelude::*,
    rcc::Config,
    spi::{Mode, Phase, Polarity},
};

use config::*;

#[entry]
fn main() -> ! {
    let Some(dp) = pac::Peripherals::take() else {
        panic!("device peripherals taken twice")
    };
    let mut rcc = dp.RCC.freeze(
        Config::hse(HSE_HZ.Hz())
            .sysclk(SYSCLK_HZ.Hz())
            .pclk1(42.MHz()),
    );
    let gpioa = dp.GPIOA.split(&mut rcc);
    let gpiob = dp.GPIOB.split(&mut rcc);

    // The ADS131M06 samples on the falling SCLK edge: SPI mode 1.
    let mode = Mode {
        polarity: Polarity::IdleLow,
        phase: Phase::CaptureOnSecondTransition,
    };
    let bus = dp.SPI1.spi(
        (Some(gpioa.pa5), Some(gpioa.pa6), Some(gpioa.pa7)),
        mode,
        SPI_HZ.Hz(),
        &mut rcc,
    );
    let cs = gpioa.pa4.into_push_pull_output_in_state(PinState::High);
    let Ok(spi) = ExclusiveDevice::new_no_delay(bus, cs);
    let drdy = gpiob.pb0.into_pull_up_input();
    let _sync_reset = gpiob.pb1.into_push_pull_output_in_state(PinState::High);
    let delay = dp.TIM5.delay_us(&mut rcc);
    let mut adc = Ads131m06::new(spi, drdy, delay);

    let Ok(mut uart) = dp.USART2.tx(gpioa.pa2, UART_BAUD.bps(), &mut rcc) else {
        panic!("USART2 configuration")
    };
    // Sample times: TIM2 is a 32-bit counter, free-running at 1 MHz.
    let mut clock = dp.TIM2.counter_us(&mut rcc);
    if clock.start(u32::MAX.micros()).is_err() {
        panic!("TIM2 start");
    }

    let Ok(calibration) = Calibration::new(CALIBRATION_MATRIX, CHANNEL_OFFSETS_V) else {
        panic!("invalid calibration constants")
    };
    let Ok(sole) = Sole::rectangle(SOLE_HALF_LENGTH_M, SOLE_HALF_WIDTH_M) else {
        panic!("invalid sole constants")
    };
    let mut mounting = Mounting::aligned(SENSOR_HEIGHT_M);
    mounting.mass_below = MASS_BELOW_KG;
    // The friction-limit table shipped for the paper's rectangle aspect ratio (certified against
    // the exact model at build time, tables/REPORT.md); naming it keeps the other tables out of flash.
    let Ok(limit) = LimitTable::for_sole(&soleguard::tables::RECT_PAPER, sole) else {
        panic!("the sole does not fit the RECT_PAPER friction-limit table")
    };
    let mut monitor_config = MonitorConfig::new(limit, sole, MU, mounting);
    monitor_config.contact = ContactThresholds {
        fz_enter: FZ_ENTER_N,
        fz_leave: FZ_LEAVE_N,
        fz_pull: FZ_PULL_N,
    };
    monitor_config.sensor = SensorRange {
        force_max: FORCE_FULL_SCALE_N,
        moment_max: MOMENT_FULL_SCALE_NM,
        max_gap_us: MAX_SAMPLE_GAP_US,
    };
    let mut monitor = match Monitor::<_, 8>::new(monitor_config) {
        Ok(m) => m,
        Err(e) => defmt::panic!("invalid monitor constants: {}", e),
    };
    // In the air the sensor still carries the foot below it: the tare keeps that reading.
    let in_air = mounting.sensor_reading(&Wrench::default());
    let mut tare = Tare::new(TARE_SAMPLES, in_air);

    while let Err(e) = configure(&mut adc) {
        defmt::error!("ADS131M06 set-up failed: {}", describe(&e));
        cortex_m::asm::delay(SYSCLK_HZ / 10);
    }
    defmt::info!(
        "ankle-f405: {} SPS, gain {}, streaming {}-byte frames at {} Bd",
        OSR.data_rate_hz(ADC_CLKIN_HZ),
        GAIN.factor(),
        STATUS_FRAME_LEN,
        UART_BAUD
    );

    let mut errors = 0u32;
    let mut out = [0u8; STATUS_FRAME_LEN];
    loop {
        let result = adc.read_frame();
        let time_us = clock.now().ticks();
        let frame = match result {
            Ok(adc_frame) => {
                errors = 0;
                let saturated = is_saturated(&adc_frame);
                let volts = adc_frame.volts(&adc.gains());
                let raw = calibration.wrench(&volts);
                let status = monitor.update(Sample {
                    t: time_us,
                    wrench: tare.apply(&raw),
                    saturated,
                });
                let in_air = status.state == State::NoContact;
                if TARE_ENABLED && !saturated && tare.update(&raw, in_air) {
                    defmt::debug!("tare updated");
                }
                for event in monitor.drain_events() {
                    defmt::info!("{}", event);
                }
                let mut f = StatusFrame::from(&status);
                if tare.bias().is_some() {
                    f.flags |= Flags::TARED;
                }
                f
            }
            Err(e) => {
                errors += 1;
                defmt::warn!("ADC read failed ({}): {}", errors, describe(&e));
                if errors >= ADC_REINIT_AFTER {
                    errors = 0;
                    if let Err(e) = configure(&mut adc) {
                        defmt::error!("ADS131M06 re-init failed: {}", describe(&e));
                    }
                }
                StatusFrame {
                    time_us,
                    state: state_code::FAULT_SENSOR,
                    flags: Flags::SENSOR_FAULT,
                    ..StatusFrame::default()
                }
            }
        };
        let n = encode(&frame, &mut out);
        if uart.write_all(&out[..n]).is_err() {
            defmt::warn!("UART write failed");
        }
    }
}

/// Resets the ADC, checks it is an ADS131M06 and sets the data rate and gains.
fn configure<S: SpiDevice, P: InputPin, D: DelayNs>(
    adc: &mut Ads131m06<S, P, D>,
) -> Result<(), Error<S::Error>> {
    adc.reset()?;
    let id = adc.read_id()?;
    adc.set_osr(OSR)?;
    for ch in Channel::ALL {
        adc.set_gain(ch, GAIN)?;
    }
    defmt::info!("ADS131M06 ID {=u16:#06x} configured", id);
    Ok(())
}

/// A channel at either end of the 24-bit range.
fn is_saturated(frame: &Frame) -> bool {
    frame
        .counts
        .iter()
        .any(|&c| c >= 0x7F_FFFF || c <= -0x80_0000)
}

/// A short name for a driver error (the bus error types have no defmt formatting).
fn describe<E>(e: &Error<E>) -> &'static str {
    match e {
        Error::Spi(_) => "SPI bus",
        Error::Drdy => "DRDY pin",
        Error::Crc { .. } => "CRC",
        Error::Framing { .. } => "framing",
        Error::WrongId(_) => "wrong ID",
        Error::Timeout => "DRDY timeout",
    }
}
