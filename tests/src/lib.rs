//! End-to-end test support: a test ground station that speaks like QGroundControl.
