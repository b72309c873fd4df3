//! pharyngeal mechanisms (in progress).
