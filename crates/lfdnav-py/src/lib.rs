//! Python bindings for lfdnav (placeholder until its issue fills it).
