//! placeholder
#![allow(missing_docs)]
pub enum Controller {
    Kuka,
}
pub fn export_frame() {}
