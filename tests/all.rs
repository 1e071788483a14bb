//! The one integration-test binary, laid out like src/.
mod common;
mod absorber;
mod dem;
