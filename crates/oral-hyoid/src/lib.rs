//! oral-hyoid mechanisms (in progress).
