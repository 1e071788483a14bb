//! The FMI 2.0 C types, from the library's one declaration of them.

pub use gsa::fmi2::*;
