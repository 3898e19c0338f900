//! Equilibrium-point planner.
