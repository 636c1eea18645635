//! Seeded random driving in the harbour at absurd speeds: after every step the hull circle
//! never overlaps a blocking cell (no tunnelling), and stops are counted as contacts.
#![allow(clippy::unwrap_used)]

use autopilot::frames::ForceBody;
use autopilot::vessel::VesselParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{Boat, StepOutcome, World};

#[test]
fn random_forces_never_push_the_hull_into_an_obstacle() {
    let (world, info) = World::bundled("harbour").unwrap();
    let vessel = VesselParams::default();
    let r = vessel.hull_radius_m;
    for seed in 0..4u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut boat = Boat::new(world.clone(), vessel, info.start).unwrap();
        let mut stops = 0;
        for _ in 0..60 {
            // Up to 500 N for 0.5 s: up to ~8 m/s, close to a cell per step.
            let f = 500.0 * rng.random::<f64>();
            let a = std::f64::consts::TAU * rng.random::<f64>();
            let tau = ForceBody::new(f * a.cos(), f * a.sin(), rng.random_range(-2.0..2.0));
            for _ in 0..50 {
                if let StepOutcome::Stopped { .. } = boat.step_force(tau) {
                    stops += 1;
                }
                let p = boat.pose();
                // Overlap would mean clearance < r; allow 1e-9 m of rounding.
                let clear = world.clearance_m(p.x_m, p.y_m, r).unwrap_or(f64::INFINITY);
                assert!(
                    clear >= r - 1e-9,
                    "seed {seed}: hull overlaps at {p:?} ({clear} m)"
                );
            }
        }
        assert!(stops > 0, "seed {seed}: never hit anything");
        assert!(
            boat.contacts() >= 1 && boat.contacts() <= stops,
            "seed {seed}"
        );
    }
}
