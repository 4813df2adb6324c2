//! Identification of athletes: jersey numbers (team and role are written on main).

pub mod jersey;
