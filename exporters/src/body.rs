//! Body mesh (being written)
