//! Operational-space control. Built in later issues.
