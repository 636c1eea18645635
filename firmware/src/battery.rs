//! Battery voltage from an ADC channel behind a resistor divider.
//!
//! embedded-hal 1.0 dropped the ADC trait of 0.2 (there is no agreed one-shot ADC interface),
//! so [`AdcChannel`] is ours: one blocking raw read, which every HAL can provide in a few lines.

/// One ADC input.
pub trait AdcChannel {
    /// The HAL's error.
    type Error: core::fmt::Debug;
    /// One conversion, in counts (0 ..= full scale).
    ///
    /// # Errors
    /// The HAL's error.
    fn read_raw(&mut self) -> Result<u16, Self::Error>;
}

/// The divider and ADC scaling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BatteryParams {
    /// Counts at the reference voltage (10-bit AVR: 1023).
    pub full_scale: u16,
    /// ADC reference [V] (Arduino Mega: 5.0).
    pub vref_v: f32,
    /// Resistor from the battery to the ADC pin [Ω].
    pub r_top_ohm: f32,
    /// Resistor from the ADC pin to ground [Ω].
    pub r_bottom_ohm: f32,
}

impl Default for BatteryParams {
    /// 10 kΩ / 3.3 kΩ: a full 3S LiPo (12.6 V, thesis sec. 2.1.4.7) reads 3.13 V at the pin.
    fn default() -> Self {
        Self {
            full_scale: 1023,
            vref_v: 5.0,
            r_top_ohm: 10_000.0,
            r_bottom_ohm: 3_300.0,
        }
    }
}

impl BatteryParams {
    /// Battery voltage [V] for a raw reading.
    #[must_use]
    pub fn voltage_v(&self, raw: u16) -> f32 {
        let fs = f32::from(self.full_scale.max(1));
        let pin_v = f32::from(raw.min(self.full_scale)) / fs * self.vref_v;
        pin_v * (self.r_top_ohm + self.r_bottom_ohm) / self.r_bottom_ohm
    }

    /// Raw reading for a battery voltage (the simulator's ADC).
    #[must_use]
    pub fn raw_of_voltage(&self, voltage_v: f32) -> u16 {
        let pin_v = voltage_v * self.r_bottom_ohm / (self.r_top_ohm + self.r_bottom_ohm);
        let raw = pin_v / self.vref_v * f32::from(self.full_scale) + 0.5;
        (raw as u16).min(self.full_scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn divider_scaling() {
        let p = BatteryParams::default();
        // Full scale = 5 V at the pin = 5 * 13.3 / 3.3 = 20.15 V at the battery (±1 mV).
        assert!((p.voltage_v(1023) - 20.1515).abs() < 1e-3);
        // Round trip within one count (≈ 20 mV).
        let raw = p.raw_of_voltage(12.5);
        assert!((p.voltage_v(raw) - 12.5).abs() < 0.02);
        assert_eq!(p.voltage_v(0), 0.0);
    }
}
