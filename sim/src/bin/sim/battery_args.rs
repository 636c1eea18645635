//! `--battery` / `--battery-drain` of `sim sitl` and `sim serve`: the simulated pack's voltage,
//! to try the daemon's battery failsafes (BATT_LOW_VOLT, BATT_CRT_VOLT) in SITL.

use anyhow::bail;
use sim::boatlink::Electrics;

/// The simulated battery.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct BatteryArgs {
    /// Battery voltage at the start [V] (the 3S pack's nominal 11.1 V, 12.2 V charged).
    #[arg(long, value_name = "V", default_value_t = 12.2)]
    battery: f64,
    /// The voltage sags by this much per simulated minute [V/min] (0: steady).
    #[arg(long, value_name = "V_PER_MIN", default_value_t = 0.0)]
    battery_drain: f64,
}

impl BatteryArgs {
    /// The electrics these flags describe.
    ///
    /// # Errors
    /// A voltage outside 0-30 V or a sag outside 0-60 V/min, or not a number.
    pub fn electrics(&self) -> anyhow::Result<Electrics> {
        if !(self.battery.is_finite() && (0.0..=30.0).contains(&self.battery)) {
            bail!("--battery {}: must be between 0 and 30 V", self.battery);
        }
        if !(self.battery_drain.is_finite() && (0.0..=60.0).contains(&self.battery_drain)) {
            bail!(
                "--battery-drain {}: must be between 0 and 60 V/min",
                self.battery_drain
            );
        }
        Ok(Electrics {
            battery_v: self.battery,
            battery_drain_v_per_s: self.battery_drain / 60.0,
            ..Electrics::default()
        })
    }
}
