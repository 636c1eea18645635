//! # mission
//!
//! Mission items, the MAVLink mission protocol (upload, download, clear for mission, fence and rally)
//! as sans-IO state machines, validation, persistence and QGC `.plan` / `QGC WPL 110` import/export.
//! No sockets and no clock reads: the caller passes messages and time in.
