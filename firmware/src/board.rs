//! Binding the firmware to a board: which pin does what, and how to cross-compile.
//!
//! This module holds no code on the host; it documents the glue a board crate writes. The
//! cross-compilation targets below **cannot be installed on the development machine** (no
//! network for `rustup target add`), so only the host build is checked here; the host build is
//! `#![no_std]` with no `std` in its dependency tree, which is what a target build needs.
//!
//! ## Arduino Mega 2560 (the thesis boat, Table 2.1)
//!
//! | pin | thesis use | firmware binding |
//! |---|---|---|
//! | 3, 5, 6 | angle servo 1, 2, 3 (PWM out) | `PulseChannel` over timer 3 (pin 5, 3) and timer 4 (pin 6), 50 Hz, `ServoRange` |
//! | 9, 10, 11 | motor 1, 2, 3 ESC (PWM out) | `PulseChannel` over timer 2 (9, 10) / timer 1 (11), 50 Hz, `EscCurve` |
//! | D50, D51, D52, D53 | trigger, acoustic sensor 1-4 (digital out) | `Ranger` trigger pins |
//! | 7, 8, 12, 13 | acoustic sensor 1-4 | `Ranger` echo pins (**inputs**: Table 2.1 lists them as "PWM (Output)", but they carry the HC-SR04 echo pulse into the board) |
//! | A0 | battery divider (not in Table 2.1; the thesis' batteries had no balance tap, sec. 2.1.4.7) | `AdcChannel` |
//! | USB serial (USART0) | ROS serial node → boat link, 115 200 8N1 | bytes into `Boat::receive`, out of `Boat::transmit` |
//!
//! Sensor order in the firmware: 0 bow, 1 starboard, 2 stern, 3 port
//! (`autopilot::sensors::UltrasonicPosition`), thruster 0 = thruster 1 at the bow.
//!
//! With `avr-hal` (`arduino-hal`): pins are `.into_output().downgrade()` /
//! `.into_floating_input().downgrade()` so the four triggers (and the four echoes) share one
//! type; the 8-bit timers give 50 Hz only with a prescaler of 1024 (≈ 64 µs per count — too
//! coarse for a servo), so use the 16-bit timers 1, 3, 4, 5 in fast-PWM mode with ICR = 40 000
//! at prescaler 8 (0.5 µs per count, 20 ms frame) and wrap each compare channel in a small
//! `SetDutyCycle` impl (`max_duty_cycle` = 40 000). Pin 9/10 sit on timer 2 (8-bit) on the Mega:
//! rewire the ESCs to pins 44-46 (timer 5) or accept 64 µs steps. The time source is timer 0's
//! `micros()` extended to 64 bits in its overflow interrupt. The echo width resolution is the
//! main-loop period; put the echo pins on pin-change interrupts and call `Boat::poll` from the
//! loop when the ISR flags an edge for µs resolution.
//!
//! ```text
//! # on a machine with network access (not possible here):
//! rustup toolchain install nightly --component rust-src   # AVR needs build-std
//! cargo +nightly build -p <board crate> --release \
//!     -Z build-std=core --target avr-none -C target-cpu=atmega2560   # avr-hal's target json on older toolchains
//! ravedude mega2560 target/avr-none/release/<board crate>.elf
//! ```
//!
//! ## Raspberry Pi Pico (RP2040)
//!
//! Six PWM slices at 50 Hz (`rp2040-hal::pwm`, divider 125 → 1 µs per count, TOP = 20 000)
//! implement `SetDutyCycle` directly (`embedded-hal` 1.0); GPIO for the triggers, GPIO inputs
//! with edge interrupts timestamped by the 64-bit `TIMER` (a ready `TimeSource`), ADC0 for the
//! battery (3.3 V reference: scale the divider), and the USB CDC serial or UART0 for the link.
//! Note the HC-SR04 echo is 5 V: level-shift it (a 1 k / 2 k divider) for the 3.3 V RP2040.
//!
//! ```text
//! rustup target add thumbv6m-none-eabi          # not installable here
//! cargo build -p <board crate> --release --target thumbv6m-none-eabi
//! elf2uf2-rs -d target/thumbv6m-none-eabi/release/<board crate>
//! ```
