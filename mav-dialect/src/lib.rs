//! # mav-dialect
//!
//! The boat's MAVLink dialect and the one place where MAVLink units are converted.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod units;
