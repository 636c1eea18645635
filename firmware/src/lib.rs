//! # firmware
//!
//! The boat-side microcontroller logic, `#![no_std]` without an allocator.
#![cfg_attr(not(any(test, feature = "std")), no_std)]
