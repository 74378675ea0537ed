//! being written by the session helper
