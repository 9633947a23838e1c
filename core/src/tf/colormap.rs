//! The library of named colour maps.
