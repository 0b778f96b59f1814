//! The planning half of wbc, in pure Rust with no MuJoCo dependency.
//!
//! So far it holds the balance primitives that the planner, the player and the balance
//! analysis share: convex support polygons ([`balance::polygon`]) and the ZMP of a set of
//! contact wrenches ([`balance::zmp`]).

pub mod balance;
