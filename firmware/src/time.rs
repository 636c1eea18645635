//! Time as a value: the firmware's cores take `now_us` as an argument; only the board loop
//! reads a [`TimeSource`].

/// A monotonic microsecond clock (a hardware timer on the board, a mock or the simulator's
/// clock on the host).
///
/// Boards whose timer is 32 bits wide (71 min at 1 µs) extend it to 64 bits in their
/// overflow interrupt; the firmware never sees a wrap.
pub trait TimeSource {
    /// Microseconds since an arbitrary epoch (power-up); never decreases.
    fn now_us(&self) -> u64;
}

impl<T: TimeSource + ?Sized> TimeSource for &T {
    fn now_us(&self) -> u64 {
        (**self).now_us()
    }
}

/// Control period of the thruster outputs: ESCs and servos take a 50 Hz frame (thesis sec. 2.1.4.2).
pub const CONTROL_PERIOD_US: u64 = 20_000;
