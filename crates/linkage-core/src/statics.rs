//! Joint statics (placeholder).
